"""The CPU Sinkhorn kernel: the iterates of :func:`rot.ot.torch_sinkhorn.sinkhorn`, 3-10x faster on
a CPU.

One ``(n, m)`` problem at a time, on numpy arrays, so the kernel stays in the core's cache over
all iterations and a small problem is not dominated by per-operation overhead
(``benchmarks/perf/ot_rewarder.py``). Four things make it fast and keep it exact:

1. **One exponential for iteration 1** (:func:`first_iteration`): each column of ``-C/eps`` is
   shifted by its maximum, so nothing overflows; where an entry would underflow it declines and
   iteration 1 runs in the log domain (:func:`rot.ot.torch_sinkhorn.sinkhorn_potentials`).
2. **A stabilized kernel**: the potentials ``f, g`` are absorbed into
   ``K~ = exp(f_i + g_j - C_ij/eps)`` (entries <= 1/n), and later iterations are matrix-vector
   products on ``K~`` with scalings ``u, v`` near 1, in ``kernel_dtype`` (float32 halves the
   memory traffic; rewards stay within ~1e-7 of float64).
3. **Subnormals flushed to 0** (:func:`flushed`): they carry < 1e-38 of mass but make every later
   product several times slower on x86 CPUs.
4. **Absorption** (Schmitzer 2019): every ``check_every`` iterations, scalings outside
   ``[1/absorb_threshold, absorb_threshold]`` move into the potentials and the kernel is
   rebuilt. Should a block of iterations still under/overflow, the plan is recomputed with a
   check after every iteration.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from rot.ot.torch_sinkhorn import check_sinkhorn_args, sinkhorn_potentials


@torch.no_grad()
def sinkhorn_cpu(
    cost: torch.Tensor,
    epsilon: float = 0.01,
    num_iters: int = 100,
    tol: float = 0.0,
    check_every: int = 10,
    absorb_threshold: float | None = None,
    kernel_dtype: torch.dtype | None = None,
) -> torch.Tensor:
    """:func:`rot.ot.sinkhorn`'s plan, computed as the module docstring says.

    Args:
        cost: ``(..., n, m)`` CPU cost matrices; a batch is solved one problem at a time.
        epsilon, num_iters, tol, check_every: :func:`rot.ot.sinkhorn`'s.
        absorb_threshold: bound on the scalings before they are absorbed; default 1e10 for a
            float32 kernel and 1e50 for float64 (both leave room for ``check_every`` iterations).
        kernel_dtype: dtype of the iterations; default ``cost.dtype``. The costs, potentials and
            the plan stay in ``cost.dtype``.
    Returns:
        plan: ``(..., n, m)`` in ``cost.dtype``, rows summing to ``1/n``.
    """
    check_sinkhorn_args(epsilon, num_iters, check_every)
    kernel_dtype = cost.dtype if kernel_dtype is None else kernel_dtype
    if absorb_threshold is None:
        absorb_threshold = default_threshold(kernel_dtype)
    n, m = cost.shape[-2], cost.shape[-1]
    plans = torch.empty(cost.shape, dtype=cost.dtype)
    for c, plan in zip(cost.reshape(-1, n, m), plans.view(-1, n, m), strict=True):
        neg_cost = -c / epsilon
        plan.copy_(_solve(neg_cost, num_iters, tol, check_every, absorb_threshold, kernel_dtype))
    return plans


def _solve(neg_cost, num_iters, tol, check_every, absorb_threshold, kernel_dtype) -> torch.Tensor:
    """One ``(n, m)`` problem; the per-iteration fallback when a block under/overflowed."""
    if num_iters == 1:
        f, g = sinkhorn_potentials(neg_cost, 1)
        return torch.exp(neg_cost + f.unsqueeze(-1) + g.unsqueeze(-2))
    plan = _iterate(neg_cost, num_iters, tol, check_every, absorb_threshold, kernel_dtype)
    if plan is None and check_every > 1:
        safe = min(absorb_threshold, default_threshold(kernel_dtype, every_iteration=True))
        plan = _iterate(neg_cost, num_iters, tol, 1, safe, kernel_dtype)
    if plan is None:
        raise FloatingPointError("Sinkhorn scalings overflowed; raise epsilon")
    return plan


def _iterate(neg_cost, num_iters, tol, check_every, absorb_threshold, kernel_dtype):
    """Iterations 2..num_iters on the stabilized kernel; None if a check finds a mass that
    under- or overflowed within its block."""
    n, m = neg_cost.shape
    first = first_iteration(neg_cost)
    if first is None:  # entries would underflow: iteration 1 in the log domain
        f, g = sinkhorn_potentials(neg_cost, 1)
        kernel = stabilized_kernel(neg_cost, f, g, kernel_dtype)
    else:
        f, g, kernel = first
        kernel = flushed(kernel, kernel_dtype)
    lo, hi = 1.0 / absorb_threshold, absorb_threshold
    tiny = torch.finfo(kernel_dtype).tiny
    a, b = 1.0 / n, 1.0 / m
    kernel = kernel.numpy()
    u = np.ones(n, dtype=kernel.dtype)
    k_t_u = kernel.T @ u  # (m,): column mass before the v update
    for it in range(1, num_iters):
        v_mass = k_t_u
        v = b / v_mass
        u_mass = kernel @ v
        u = a / u_mass
        last = it == num_iters - 1
        if not last or tol > 0:
            k_t_u = kernel.T @ u
        if it % check_every and not last:
            continue
        if not (_in_range(u_mass, tiny) and _in_range(v_mass, tiny)):
            return None
        if last or (tol > 0 and float(np.abs(v * k_t_u * m - 1.0).max()) < tol):
            break
        if ((u > hi) | (u < lo)).any() or ((v > hi) | (v < lo)).any():
            f = f + torch.log(torch.from_numpy(u).to(f.dtype))
            g = g + torch.log(torch.from_numpy(v).to(g.dtype))
            kernel = stabilized_kernel(neg_cost, f, g, kernel_dtype).numpy()
            u = np.ones(n, dtype=kernel.dtype)
            k_t_u = kernel.T @ u
    plan = torch.from_numpy(kernel).to(neg_cost.dtype)
    u_t, v_t = torch.from_numpy(u).to(neg_cost.dtype), torch.from_numpy(v).to(neg_cost.dtype)
    return plan.mul_(u_t.unsqueeze(-1)).mul_(v_t.unsqueeze(-2))


def first_iteration(neg_cost: torch.Tensor):
    """Iteration 1 from ``u = a``: potentials ``f (..., n)``, ``g (..., m)`` and the stabilized
    kernel ``exp(neg_cost + f_i + g_j)`` in ``neg_cost``'s dtype, with one exponential: each
    column is shifted by its maximum, so its sum is >= 1 and ``exp(g_j + max_j) = (n/m) /
    colsum_j`` is bounded. Exact only while no entry underflows: None when a column's cost range
    exceeds ~680 eps in float64 (~67 eps in float32: cosine costs at eps=0.01 reach 200)."""
    n, m = neg_cost.shape[-2], neg_cost.shape[-1]
    col_max = neg_cost.amax(dim=-2, keepdim=True)  # (..., 1, m)
    safe_range = -math.log(torch.finfo(neg_cost.dtype).tiny) - 20.0
    if not bool(((col_max - neg_cost.amin(dim=-2, keepdim=True)) < safe_range).all()):
        return None
    kernel = torch.exp(neg_cost - col_max)  # <= 1, each column's max is 1
    w = (n / m) / kernel.sum(-2, keepdim=True)  # (..., 1, m) = exp(g_j + col_max_j)
    kernel.mul_(w)  # exp(neg_ij + g_j)
    row = kernel.sum(-1, keepdim=True)  # (..., n, 1)
    if not bool((row > torch.finfo(neg_cost.dtype).tiny).all()):
        return None
    kernel.mul_((1.0 / n) / row)  # exp(neg_ij + f_i + g_j): rows sum to 1/n
    f = -math.log(n) - torch.log(row.squeeze(-1))
    g = torch.log(w.squeeze(-2)) - col_max.squeeze(-2)
    return f, g, kernel


def flushed(kernel: torch.Tensor, dtype: torch.dtype) -> torch.Tensor:
    """``kernel`` cast to ``dtype`` with its subnormal entries set to 0."""
    kernel = kernel.to(dtype)
    return kernel.masked_fill_(kernel < torch.finfo(dtype).tiny, 0.0)


def stabilized_kernel(
    neg_cost: torch.Tensor, f: torch.Tensor, g: torch.Tensor, dtype: torch.dtype
) -> torch.Tensor:
    """``exp(neg_cost + f_i + g_j)`` (computed in ``neg_cost``'s dtype), :func:`flushed` to
    ``dtype``."""
    return flushed(torch.exp(neg_cost + f.unsqueeze(-1) + g.unsqueeze(-2)), dtype)


def _in_range(mass: np.ndarray, tiny: float) -> bool:
    """All of ``mass`` finite and above ``tiny`` (a scaling ``1/mass`` is then exact)."""
    return bool(((mass > tiny) & (mass < math.inf)).all())


def default_threshold(dtype: torch.dtype, every_iteration: bool = False) -> float:
    """Scalings checked every ``check_every`` iterations may reach this before absorption: far
    from float32's 3e38 (a kernel entry flushed at 1e-38 would still carry < 1e-18 of mass).
    ``every_iteration``: the bound of the per-iteration fallback after a block under/overflowed."""
    if dtype == torch.float64:
        return 1e50
    return 1e4 if every_iteration else 1e10
