"""The entropic OT plan in the log domain: the reference every Sinkhorn path here is tested
against (``rot/ot/core.py`` scores it into rewards and runs it on a GPU; ``rot/ot/cpu_sinkhorn.py``
is
the CPU kernel of the same iterates). Uniform marginals, POT's iteration order.
"""

from __future__ import annotations

import math

import torch


def check_sinkhorn_args(epsilon: float, num_iters: int, check_every: int) -> None:
    """Raise ``ValueError`` on an argument no Sinkhorn iteration can use."""
    if num_iters < 1:
        raise ValueError(f"num_iters must be >= 1, got {num_iters}")
    if epsilon <= 0:
        raise ValueError(f"epsilon must be > 0, got {epsilon}")
    if check_every < 1:
        raise ValueError(f"check_every must be >= 1, got {check_every}")


def sinkhorn_potentials(
    neg_cost: torch.Tensor, num_iters: int, tol: float = 0.0, check_every: int = 10
) -> tuple[torch.Tensor, torch.Tensor]:
    """Dual potentials ``f (..., n)``, ``g (..., m)`` of the plan ``exp(f_i + g_j + neg_cost_ij)``
    after ``num_iters`` log-domain Sinkhorn iterations from ``u = a`` (``f = log a``)::

        g_j = log b - logsumexp_i(f_i + neg_cost_ij)      # v = b / K^T u
        f_i = log a - logsumexp_j(g_j + neg_cost_ij)      # u = a / K v

    with uniform marginals ``a = 1/n``, ``b = 1/m`` and ``neg_cost = -C / epsilon``. Rows carry
    exactly ``a`` after each iteration; with ``tol > 0`` the loop stops after iteration
    ``1 + k * check_every`` once every column carries ``b`` within ``tol`` (relative).
    """
    n, m = neg_cost.shape[-2], neg_cost.shape[-1]
    log_a, log_b = -math.log(n), -math.log(m)
    f = torch.full(neg_cost.shape[:-1], log_a, dtype=neg_cost.dtype, device=neg_cost.device)
    for it in range(num_iters):
        g = log_b - torch.logsumexp(neg_cost + f.unsqueeze(-1), dim=-2)
        f = log_a - torch.logsumexp(neg_cost + g.unsqueeze(-2), dim=-1)
        if tol > 0 and it % check_every == 0 and 0 < it < num_iters - 1:
            log_columns = torch.logsumexp(neg_cost + f.unsqueeze(-1), dim=-2) + g
            if float((torch.exp(log_columns - log_b) - 1.0).abs().max()) < tol:
                break
    return f, g


@torch.no_grad()
def sinkhorn(
    cost: torch.Tensor,
    epsilon: float = 0.01,
    num_iters: int = 100,
    tol: float = 0.0,
    check_every: int = 10,
) -> torch.Tensor:
    """Entropic OT plan with uniform marginals, iterated as POT's ``ot.sinkhorn`` (Sinkhorn-Knopp:
    columns then rows), in the log domain (:func:`sinkhorn_potentials`), so nothing underflows:
    a plain float32 kernel ``exp(-C/eps)`` does for ``C/eps > ~87``, and cosine costs reach 2 at
    eps=0.01. No gradient flows through the plan (ROT's rewards are constants for the agent).

    Args:
        cost: ``(..., n, m)`` cost matrices; the iterations run in their dtype.
        epsilon: entropic regularization.
        num_iters: Sinkhorn iterations (>= 1), the most that run.
        tol: stop early, at a check, once every column marginal (of every problem in the batch)
            is within ``tol`` (relative) of ``1/m``; 0 runs all ``num_iters``, as POT with
            ``stopThr=0``.
        check_every: iterations between checks (host syncs on a GPU).
    Returns:
        plan: ``(..., n, m)``, rows summing to ``1/n`` and columns (approximately) to ``1/m``.
    """
    check_sinkhorn_args(epsilon, num_iters, check_every)
    neg_cost = -cost / epsilon
    f, g = sinkhorn_potentials(neg_cost, num_iters, tol, check_every)
    return torch.exp(neg_cost + f.unsqueeze(-1) + g.unsqueeze(-2))
