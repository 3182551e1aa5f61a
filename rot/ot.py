"""Optimal-transport core: cost matrices and a batched, numerically safe Sinkhorn.

Pure torch, no agent state. Every function is batched over leading dimensions.
"""

from __future__ import annotations

import math

import torch

__all__ = ["cosine_cost", "euclidean_cost", "sinkhorn", "ot_rewards"]


def cosine_cost(x: torch.Tensor, y: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
    """Cosine distance ``1 - <x, y> / (|x| |y|)``.

    Args:
        x: ``(..., n, d)``.
        y: ``(..., m, d)``.
    Returns:
        ``(..., n, m)`` costs in ``[0, 2]``.
    """
    xn = x / x.norm(dim=-1, keepdim=True).clamp_min(eps)
    yn = y / y.norm(dim=-1, keepdim=True).clamp_min(eps)
    return (1.0 - xn @ yn.transpose(-1, -2)).clamp_(0.0, 2.0)


def euclidean_cost(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Euclidean distance ``|x_i - y_j|``.

    Args:
        x: ``(..., n, d)``.
        y: ``(..., m, d)``.
    Returns:
        ``(..., n, m)``.
    """
    return torch.cdist(x, y)


def _log_half_step(
    log_scale_other: torch.Tensor, neg_cost: torch.Tensor, log_marginal: float, dim: int
) -> torch.Tensor:
    # log of (marginal / (K @ exp(log_scale_other))) with K = exp(neg_cost), in the log domain.
    return log_marginal - torch.logsumexp(neg_cost + log_scale_other, dim=dim)


def _stabilized_kernel(neg: torch.Tensor, f: torch.Tensor, g: torch.Tensor) -> torch.Tensor:
    """``exp(neg + f_i + g_j)`` with subnormal entries flushed to 0: they carry < 1e-38 of mass but
    make every later matrix-vector product several times slower on x86 CPUs (measured 5x on
    random features, benchmarks/ot_rewarder.py)."""
    kernel = torch.exp(neg + f.unsqueeze(-1) + g.unsqueeze(-2))
    return kernel.masked_fill_(kernel < torch.finfo(kernel.dtype).tiny, 0.0)


def sinkhorn(
    cost: torch.Tensor,
    epsilon: float = 0.01,
    num_iters: int = 100,
    tol: float = 0.0,
    check_every: int = 10,
    absorb_threshold: float | None = None,
) -> torch.Tensor:
    """Entropic OT plan with uniform marginals, iterated as POT's ``ot.sinkhorn``.

    Each iteration scales columns (``v = b / K^T u``) then rows (``u = a / K v``), so after the last
    half-step every row carries exactly ``1/n`` of the mass. The first iteration runs in the log
    domain; its dual potentials ``f, g`` are then absorbed into a stabilized kernel
    ``K~ = exp((f_i + g_j - C_ij) / eps)`` (entries <= 1/n, so nothing overflows, and what
    underflows carries no mass). Later iterations are float matrix-vector products on ``K~``;
    every ``check_every`` iterations one host sync checks the scalings, and those outside
    ``[1/absorb_threshold, absorb_threshold]`` are absorbed into the potentials and the kernel is
    rebuilt (Schmitzer 2019). Should a block of iterations still overflow, the plan is recomputed
    with a check after every iteration. Mathematically the iterates equal plain Sinkhorn-Knopp,
    but a plain float32 kernel ``exp(-C/eps)`` underflows for ``C/eps > ~87`` (cosine costs reach
    2 at eps=0.01) and loses the plan's mass; this does not.

    Args:
        cost: ``(..., n, m)`` cost matrices; the iterations run in their dtype (float64 for
            rewards within 1e-5 of an exact plan at eps=0.01).
        epsilon: entropic regularization.
        num_iters: Sinkhorn iterations (>= 1), the most that run.
        tol: stop early, at a check, once every column marginal is within ``tol`` (relative) of
            ``1/m`` (rows are exact after each iteration); 0 runs all ``num_iters``, as POT with
            ``stopThr=0``.
        check_every: iterations between host syncs (absorption and ``tol`` checks).
        absorb_threshold: bound on the scalings before they are absorbed; default 1e4 for 32-bit
            costs and 1e50 for float64 (whose range leaves room for ``check_every`` iterations).
    Returns:
        plan: ``(..., n, m)``, rows summing to ``1/n`` and columns (approximately) to ``1/m``.
    """
    if num_iters < 1:
        raise ValueError(f"num_iters must be >= 1, got {num_iters}")
    if epsilon <= 0:
        raise ValueError(f"epsilon must be > 0, got {epsilon}")
    if check_every < 1:
        raise ValueError(f"check_every must be >= 1, got {check_every}")
    if absorb_threshold is None:
        absorb_threshold = _default_threshold(cost.dtype)
    n, m = cost.shape[-2], cost.shape[-1]
    log_a, log_b = -math.log(n), -math.log(m)
    neg = -cost / epsilon  # (..., n, m)
    # Iteration 1 in the log domain, starting from u = a (POT's start; any constant gives the same).
    f = torch.full(cost.shape[:-1], log_a, dtype=cost.dtype, device=cost.device)  # (..., n)
    g = _log_half_step(f.unsqueeze(-1), neg, log_b, dim=-2)  # (..., m)
    f = _log_half_step(g.unsqueeze(-2), neg, log_a, dim=-1)  # (..., n)
    if num_iters == 1:
        return torch.exp(neg + f.unsqueeze(-1) + g.unsqueeze(-2))
    a, b = 1.0 / n, 1.0 / m
    lo, hi = 1.0 / absorb_threshold, absorb_threshold
    tiny = torch.finfo(cost.dtype).tiny
    kernel = _stabilized_kernel(neg, f, g)
    u = torch.ones_like(f)
    v = torch.ones_like(g)
    k_t_u = _matvec(kernel.transpose(-1, -2), u)  # (..., m): column mass before the v update
    for it in range(1, num_iters):
        v_mass = k_t_u
        v = b / v_mass.clamp_min(tiny)
        u_mass = _matvec(kernel, v)
        u = a / u_mass.clamp_min(tiny)
        last = it == num_iters - 1
        if not last or tol > 0:
            k_t_u = _matvec(kernel.transpose(-1, -2), u)
        if it % check_every and not last:
            continue
        # One host sync: did a mass under/overflow, are scalings to be absorbed, the column error.
        healthy = _in_range(u_mass, tiny) & _in_range(v_mass, tiny)
        out_of_range = ((u > hi) | (u < lo)).any() | ((v > hi) | (v < lo)).any()
        err = ((v * k_t_u - b).abs().amax() / b) if tol > 0 else torch.zeros((), dtype=u.dtype)
        flags = torch.stack([healthy.to(u.dtype), out_of_range.to(u.dtype), err]).tolist()
        if not flags[0]:
            if check_every == 1:
                raise FloatingPointError("Sinkhorn scalings overflowed; raise epsilon")
            # Redo it with a check (and absorption) after every iteration.
            safe = min(absorb_threshold, _default_threshold(cost.dtype))
            return sinkhorn(cost, epsilon, num_iters, tol, 1, safe)
        if last or flags[2] < tol:
            break
        if flags[1]:
            f = f + torch.log(u)
            g = g + torch.log(v)
            u = torch.ones_like(f)
            v = torch.ones_like(g)
            kernel = _stabilized_kernel(neg, f, g)
            k_t_u = _matvec(kernel.transpose(-1, -2), u)
    return u.unsqueeze(-1) * kernel * v.unsqueeze(-2)


def _in_range(mass: torch.Tensor, tiny: float) -> torch.Tensor:
    """All of ``mass`` finite and above ``tiny`` (a scaling ``1/mass`` is then exact)."""
    return (torch.isfinite(mass) & (mass > tiny)).all()


def _default_threshold(dtype: torch.dtype) -> float:
    return 1e50 if dtype == torch.float64 else 1e4


def _matvec(matrix: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """``(..., n, m) @ (..., m) -> (..., n)``."""
    return (matrix @ vec.unsqueeze(-1)).squeeze(-1)


def ot_rewards(cost: torch.Tensor, plan: torch.Tensor) -> torch.Tensor:
    """Per-step OT reward ``r_t = -sum_j C_tj P_tj`` (unscaled).

    Computed as ``(P * C).sum(-1)``, O(n m); ``diag(P @ C^T)`` would be O(n^2 m).

    Args:
        cost: ``(..., n, m)``.
        plan: ``(..., n, m)``.
    Returns:
        ``(..., n)`` rewards (<= 0 for non-negative costs).
    """
    return -(plan * cost).sum(-1)
