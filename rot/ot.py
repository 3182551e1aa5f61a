"""Optimal-transport core: cost matrices and a batched, numerically safe Sinkhorn.

Torch tensors in and out (the CPU Sinkhorn iterates on numpy views), no agent state. Every
function is batched over leading dimensions.
"""

from __future__ import annotations

import math

import torch

__all__ = ["cosine_cost", "euclidean_cost", "sinkhorn", "ot_rewards", "sinkhorn_rewards"]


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


def _first_iteration(neg: torch.Tensor):
    """Iteration 1 from ``u = a``: potentials ``f (..., n)``, ``g (..., m)`` and the stabilized
    kernel ``exp(neg + f_i + g_j)`` in ``neg``'s dtype, with one exponential: each column is
    shifted by its maximum, so its sum is >= 1 and ``exp(g_j + max_j) = (n/m) / colsum_j`` is
    bounded. Exact only while no entry underflows: None when a column's cost range exceeds
    ~680 eps in float64 (~67 eps in float32: cosine costs at eps=0.01 reach 200), and the caller
    takes the log domain."""
    n, m = neg.shape[-2], neg.shape[-1]
    col_max = neg.amax(dim=-2, keepdim=True)  # (..., 1, m)
    safe_range = -math.log(torch.finfo(neg.dtype).tiny) - 20.0
    if not bool(((col_max - neg.amin(dim=-2, keepdim=True)) < safe_range).all()):
        return None
    kernel = torch.exp(neg - col_max)  # <= 1, each column's max is 1
    w = (n / m) / kernel.sum(-2, keepdim=True)  # (..., 1, m) = exp(g_j + col_max_j)
    kernel.mul_(w)  # exp(neg_ij + g_j)
    row = kernel.sum(-1, keepdim=True)  # (..., n, 1)
    if not bool((row > torch.finfo(neg.dtype).tiny).all()):
        return None
    kernel.mul_((1.0 / n) / row)  # exp(neg_ij + f_i + g_j): rows sum to 1/n
    f = -math.log(n) - torch.log(row.squeeze(-1))
    g = torch.log(w.squeeze(-2)) - col_max.squeeze(-2)
    return f, g, kernel


def _flushed(kernel: torch.Tensor, dtype: torch.dtype) -> torch.Tensor:
    kernel = kernel.to(dtype)
    return kernel.masked_fill_(kernel < torch.finfo(dtype).tiny, 0.0)


def _stabilized_kernel(
    neg: torch.Tensor, f: torch.Tensor, g: torch.Tensor, dtype: torch.dtype
) -> torch.Tensor:
    """``exp(neg + f_i + g_j)`` (computed in ``neg``'s dtype), cast to ``dtype`` with subnormal
    entries flushed to 0: they carry < 1e-38 of mass but make every later matrix-vector product
    several times slower on x86 CPUs (benchmarks/ot_rewarder.py)."""
    return _flushed(torch.exp(neg + f.unsqueeze(-1) + g.unsqueeze(-2)), dtype)


@torch.no_grad()
def sinkhorn(
    cost: torch.Tensor,
    epsilon: float = 0.01,
    num_iters: int = 100,
    tol: float = 0.0,
    check_every: int = 10,
    absorb_threshold: float | None = None,
    kernel_dtype: torch.dtype | None = None,
) -> torch.Tensor:
    """Entropic OT plan with uniform marginals, iterated as POT's ``ot.sinkhorn``.

    Each iteration scales columns (``v = b / K^T u``) then rows (``u = a / K v``), so after the last
    half-step every row carries exactly ``1/n`` of the mass. The first iteration runs in the log
    domain; its dual potentials ``f, g`` are then absorbed into a stabilized kernel
    ``K~ = exp((f_i + g_j - C_ij) / eps)`` (entries <= 1/n, so nothing overflows, and what
    underflows carries no mass). Later iterations are matrix-vector products on ``K~``; every
    ``check_every`` iterations one check looks at the scalings, and those outside
    ``[1/absorb_threshold, absorb_threshold]`` are absorbed into the potentials and the kernel is
    rebuilt (Schmitzer 2019). Should a block of iterations still under/overflow, the plan is
    recomputed with a check after every iteration. Mathematically the iterates equal plain
    Sinkhorn-Knopp, but a plain float32 kernel ``exp(-C/eps)`` underflows for ``C/eps > ~87``
    (cosine costs reach 2 at eps=0.01) and loses the plan's mass; this does not.

    Precision: the costs, potentials and the returned plan are in ``cost.dtype``; the iterations
    run on a kernel of ``kernel_dtype``. float64 costs with a float32 kernel give rewards within
    ~1e-7 of an all-float64 plan at half the memory traffic; float32 costs lose ~1e-4 on unconverged
    plans (``C/eps`` is rounded before the exponential).

    Speed: on the CPU a batch is solved one problem at a time with numpy matrix-vector products, so
    that each kernel stays in the core's cache over all iterations and a small problem is not
    dominated by per-operation overhead; on a GPU the batch runs at once.

    No gradient flows through the plan (ROT's rewards are constants for the agent).

    Args:
        cost: ``(..., n, m)`` cost matrices.
        epsilon: entropic regularization.
        num_iters: Sinkhorn iterations (>= 1), the most that run.
        tol: stop early, at a check, once every column marginal is within ``tol`` (relative) of
            ``1/m`` (rows are exact after each iteration); 0 runs all ``num_iters``, as POT with
            ``stopThr=0``.
        check_every: iterations between checks (host syncs on a GPU).
        absorb_threshold: bound on the scalings before they are absorbed; default 1e10 for a
            float32 kernel and 1e50 for float64 (both leave room for ``check_every`` iterations).
        kernel_dtype: dtype of the iterations; default ``cost.dtype``.
    Returns:
        plan: ``(..., n, m)``, rows summing to ``1/n`` and columns (approximately) to ``1/m``.
    """
    if num_iters < 1:
        raise ValueError(f"num_iters must be >= 1, got {num_iters}")
    if epsilon <= 0:
        raise ValueError(f"epsilon must be > 0, got {epsilon}")
    if check_every < 1:
        raise ValueError(f"check_every must be >= 1, got {check_every}")
    kernel_dtype = cost.dtype if kernel_dtype is None else kernel_dtype
    if absorb_threshold is None:
        absorb_threshold = _default_threshold(kernel_dtype)
    args = (epsilon, num_iters, tol, check_every, absorb_threshold, kernel_dtype)
    n, m = cost.shape[-2], cost.shape[-1]
    if cost.device.type == "cpu" and cost.dim() > 2:
        plans = torch.empty(cost.shape, dtype=cost.dtype)
        for c, plan in zip(cost.reshape(-1, n, m), plans.view(-1, n, m), strict=True):
            _sinkhorn(c, *args, out=plan)
        return plans
    return _sinkhorn(cost, *args)


def _sinkhorn(
    cost,
    epsilon,
    num_iters,
    tol,
    check_every,
    absorb_threshold,
    kernel_dtype,
    out=None,
    use_numpy: bool | None = None,
) -> torch.Tensor:
    """One problem (or, on a GPU, a batch); ``out``: where to write the plan; ``use_numpy``:
    iterate on numpy arrays (default: on the CPU) or on tensors."""
    n, m = cost.shape[-2], cost.shape[-1]
    neg = -cost / epsilon  # (..., n, m)
    # Iteration 1 from u = a (POT's start; any constant gives the same): with one exponential
    # where nothing underflows, else in the log domain.
    first = _first_iteration(neg) if num_iters > 1 else None
    if first is None:
        log_a, log_b = -math.log(n), -math.log(m)
        f = torch.full(cost.shape[:-1], log_a, dtype=cost.dtype, device=cost.device)  # (..., n)
        g = _log_half_step(f.unsqueeze(-1), neg, log_b, dim=-2)  # (..., m)
        f = _log_half_step(g.unsqueeze(-2), neg, log_a, dim=-1)  # (..., n)
        if num_iters == 1:
            return _into(torch.exp(neg + f.unsqueeze(-1) + g.unsqueeze(-2)), out)
        kernel = _stabilized_kernel(neg, f, g, kernel_dtype)
    else:
        f, g, kernel = first
        kernel = _flushed(kernel, kernel_dtype)
    on_cpu = cost.device.type == "cpu" if use_numpy is None else use_numpy
    lo, hi = 1.0 / absorb_threshold, absorb_threshold
    tiny = torch.finfo(kernel_dtype).tiny
    a, b = 1.0 / n, 1.0 / m
    # The loop uses only operators that numpy arrays (CPU) and tensors (GPU) share.
    matvec = _matvec if cost.dim() > 2 else _matmul
    kernel, kernel_t = _with_transpose(kernel, on_cpu)
    u = _ones_like(f, kernel_dtype, on_cpu)
    k_t_u = matvec(kernel_t, u)  # (..., m): column mass before the v update
    for it in range(1, num_iters):
        v_mass = k_t_u
        v = b / v_mass
        u_mass = matvec(kernel, v)
        u = a / u_mass
        last = it == num_iters - 1
        if not last or tol > 0:
            k_t_u = matvec(kernel_t, u)
        if it % check_every and not last:
            continue
        healthy = bool(_in_range(u_mass, tiny) & _in_range(v_mass, tiny))
        if not healthy:  # a mass under- or overflowed within the block
            if check_every == 1:
                raise FloatingPointError("Sinkhorn scalings overflowed; raise epsilon")
            # Redo it with a check (and absorption) after every iteration.
            safe = min(absorb_threshold, _default_threshold(kernel_dtype, every_iteration=True))
            return _sinkhorn(cost, epsilon, num_iters, tol, 1, safe, kernel_dtype, out, on_cpu)
        if last or (tol > 0 and float(abs(v * k_t_u * m - 1.0).max()) < tol):
            break
        if bool(((u > hi) | (u < lo)).any() | ((v > hi) | (v < lo)).any()):
            f = f + torch.log(_tensor(u, f))
            g = g + torch.log(_tensor(v, g))
            kernel, kernel_t = _with_transpose(_stabilized_kernel(neg, f, g, kernel_dtype), on_cpu)
            u = _ones_like(f, kernel_dtype, on_cpu)
            k_t_u = matvec(kernel_t, u)
    kernel = torch.from_numpy(kernel) if on_cpu else kernel
    plan = _into(kernel, out, cost.dtype)  # in the costs' dtype
    return plan.mul_(_tensor(u, f).unsqueeze(-1)).mul_(_tensor(v, g).unsqueeze(-2))


def _into(x: torch.Tensor, out: torch.Tensor | None, dtype=None) -> torch.Tensor:
    """``x`` copied (cast to ``dtype``) into ``out``, or into a new tensor when ``out`` is None."""
    return x.to(dtype or x.dtype, copy=True) if out is None else out.copy_(x)


def _with_transpose(kernel: torch.Tensor, as_numpy: bool):
    """The kernel and its transpose (a view): numpy arrays on the CPU."""
    if as_numpy:
        kernel = kernel.numpy()
        return kernel, kernel.swapaxes(-1, -2)
    return kernel, kernel.transpose(-1, -2)


def _matmul(matrix, vec):
    """``(n, m) @ (m,) -> (n,)``."""
    return matrix @ vec


def _matvec(matrix, vec):
    """``(..., n, m) @ (..., m) -> (..., n)``."""
    return (matrix @ vec[..., None])[..., 0]


def _in_range(mass, tiny: float):
    """All of ``mass`` finite and above ``tiny`` (a scaling ``1/mass`` is then exact)."""
    return ((mass > tiny) & (mass < math.inf)).all()


def _ones_like(x: torch.Tensor, dtype: torch.dtype, as_numpy: bool):
    ones = torch.ones(x.shape, dtype=dtype, device=x.device)
    return ones.numpy() if as_numpy else ones


def _tensor(x, like: torch.Tensor) -> torch.Tensor:
    """A numpy array or tensor as a tensor of ``like``'s dtype and device."""
    x = torch.from_numpy(x) if not isinstance(x, torch.Tensor) else x
    return x.to(dtype=like.dtype, device=like.device)


def _default_threshold(dtype: torch.dtype, every_iteration: bool = False) -> float:
    """Scalings checked every ``check_every`` iterations may reach this before absorption: far
    from float32's 3e38 (a kernel entry flushed at 1e-38 would still carry < 1e-18 of mass).
    ``every_iteration``: the bound of the per-iteration fallback after a block under/overflowed."""
    if dtype == torch.float64:
        return 1e50
    return 1e4 if every_iteration else 1e10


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


def sinkhorn_rewards(cost: torch.Tensor, epsilon: float = 0.01, num_iters: int = 100, **kwargs):
    """``ot_rewards(cost, sinkhorn(cost, ...))`` without holding every plan: on the CPU each
    problem's plan is scored while it is still in the cache.

    Args:
        cost: ``(..., n, m)``; kwargs: :func:`sinkhorn`'s.
    Returns:
        ``(..., n)`` rewards in the costs' dtype.
    """
    n, m = cost.shape[-2], cost.shape[-1]
    if cost.device.type != "cpu" or cost.dim() == 2:
        return ot_rewards(cost, sinkhorn(cost, epsilon, num_iters, **kwargs))
    flat = cost.reshape(-1, n, m)
    rewards = [ot_rewards(c, sinkhorn(c, epsilon, num_iters, **kwargs)) for c in flat]
    return torch.stack(rewards).reshape(cost.shape[:-1])
