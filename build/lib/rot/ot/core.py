"""Optimal-transport core: cost matrices, the entropic plan and the OT reward (paper Eq. 2-4).

Torch tensors in and out, no agent state; every function is batched over leading dimensions.
:func:`sinkhorn` is the log-domain reference, written as the equations, and what a GPU runs;
:func:`sinkhorn_rewards` hands CPU problems to the tuned kernel of :mod:`rot.ot.cpu_sinkhorn`
(the same iterates, tested against this reference and POT).
"""

from __future__ import annotations

import math

import numpy as np
import torch

from rot.ot.cpu_sinkhorn import sinkhorn_cpu

# the log-domain Sinkhorn (rot/ot/torch_sinkhorn.py) and the CPU kernel built on it, re-exported
# here
from rot.ot.torch_sinkhorn import check_sinkhorn_args, sinkhorn, sinkhorn_potentials

__all__ = [
    "band_mask",
    "check_sinkhorn_args",
    "context_cost",
    "cosine_cost",
    "euclidean_cost",
    "greedy_coupling_costs",
    "sinkhorn",
    "sinkhorn_potentials",
    "ot_rewards",
    "sinkhorn_rewards",
]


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


def context_cost(cost: torch.Tensor, window: int) -> torch.Tensor:
    """TemporalOT's context cost (Fu et al., NeurIPS 2024; their code's ``context_num``): the
    cost of step ``i`` against demo step ``j`` averaged over the ``window`` steps that follow
    both,

        C^ctx_ij = (1/w) sum_{l=0}^{w-1} C_{min(i+l, n-1), min(j+l, m-1)}

    (indices clipped at the ends, as their code does). ``window=1`` is ``cost`` itself.

    Args:
        cost: ``(..., n, m)``.
        window: ``w >= 1``.
    Returns:
        ``(..., n, m)``.
    """
    if window < 1:
        raise ValueError(f"context window must be >= 1, got {window}")
    if window == 1:
        return cost
    n, m = cost.shape[-2], cost.shape[-1]
    rows = torch.arange(n, device=cost.device)
    cols = torch.arange(m, device=cost.device)
    total = torch.zeros_like(cost)
    for lag in range(window):
        shifted = cost.index_select(-2, (rows + lag).clamp_max(n - 1))
        total += shifted.index_select(-1, (cols + lag).clamp_max(m - 1))
    return total / window


def band_mask(n: int, m: int, k: float, device=None) -> torch.Tensor:
    """TemporalOT's temporal mask (Fu et al., NeurIPS 2024; their code's ``mask_k``): the
    entries of an ``(n, m)`` plan within ``k`` steps of the diagonal,
    ``|i (m-1)/(n-1) - j| <= k`` (``i`` scaled to the demo's time; the plain band
    ``|i - j| <= k`` when ``n == m``).

    Raises ``ValueError`` when a row or a column has no entry in the band (no plan with uniform
    marginals exists then).

    Returns:
        ``(n, m)`` bool, True inside the band.
    """
    if k < 0:
        raise ValueError(f"mask band k must be >= 0, got {k}")
    ratio = (m - 1) / (n - 1) if n > 1 else 0.0
    i = torch.arange(n, device=device).unsqueeze(-1)
    j = torch.arange(m, device=device).unsqueeze(0)
    # |i (m-1)/(n-1) - j| <= k, multiplied by n-1: integers on the left, so the band is exact
    span = max(n - 1, 1)
    mask = (i * (m - 1 if n > 1 else 0) - j * span).abs() <= k * span
    if not (bool(mask.any(-1).all()) and bool(mask.any(-2).all())):
        raise ValueError(
            f"a temporal mask of k={k} leaves a row or column of the {n}x{m} plan empty "
            f"(a step ratio of {ratio:.2f}); raise k"
        )
    return mask


def greedy_coupling_costs(agent: torch.Tensor, expert: torch.Tensor) -> torch.Tensor:
    """PWIL's greedy coupling (Dadashi et al., ICLR 2021, Algorithm 1): the agent's atoms arrive
    one at a time, each of weight ``1/T``, and each takes its mass from the closest expert atoms
    (weight ``1/M`` each) that still have mass, closest first; the step's cost is
    ``c_t = sum_j w_tj |a_t - e_j|`` over the mass ``w_tj`` it took. Order-dependent and
    online, so scoring a finished episode step by step equals scoring it as it ran.

    Weights are counted in integer units (an agent atom carries ``M``, an expert atom ``T``, of
    ``T*M`` in all), so the coupling is exact: no float residue decides which atom is used up.

    Args:
        agent: ``(T, d)`` agent atoms in arrival order.
        expert: ``(M, d)`` expert atoms.
    Returns:
        ``(T,)`` costs ``c_t`` in ``agent``'s dtype (each ``<= max distance / T``).
    """
    t_agent, m_expert = len(agent), len(expert)
    dist = torch.cdist(agent.double(), expert.double()).cpu().numpy()  # (T, M)
    remaining = np.full(m_expert, t_agent, dtype=np.int64)  # units left in each expert atom
    costs = np.zeros(t_agent)
    for t in range(t_agent):
        need = m_expert
        order = np.argsort(np.where(remaining > 0, dist[t], np.inf), kind="stable")
        for j in order:
            take = min(need, int(remaining[j]))
            costs[t] += take * dist[t, j]
            remaining[j] -= take
            need -= take
            if need == 0:
                break
    costs /= t_agent * m_expert
    return torch.as_tensor(costs, dtype=agent.dtype, device=agent.device)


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


def sinkhorn_rewards(
    cost: torch.Tensor,
    epsilon: float = 0.01,
    num_iters: int = 100,
    tol: float = 0.0,
    kernel_dtype: torch.dtype | None = None,
    mask: torch.Tensor | None = None,
) -> torch.Tensor:
    """``ot_rewards(cost, plan)`` of each problem's Sinkhorn plan.

    CPU tensors go to :func:`rot.ot.cpu_sinkhorn.sinkhorn_cpu` one problem at a time (each plan is
    scored while it is still in the cache; its iterations run on a ``kernel_dtype`` kernel);
    others (a GPU) to :func:`sinkhorn`, the whole batch at once in the costs' dtype.

    Args:
        cost: ``(..., n, m)``; epsilon, num_iters, tol: :func:`sinkhorn`'s.
        kernel_dtype: the CPU kernel's dtype (default: the costs').
        mask: ``(n, m)`` bool (:func:`band_mask`): the plan is restricted to its True entries,
            exactly: the others get an infinite cost, so ``exp(-C/eps)`` is 0 there in the
            log domain and in the kernel; the rewards are scored on the unmasked ``cost``.
    Returns:
        ``(..., n)`` rewards in the costs' dtype.
    """
    plan_cost = cost if mask is None else cost.masked_fill(~mask, math.inf)
    if cost.device.type != "cpu":
        return ot_rewards(cost, sinkhorn(plan_cost, epsilon, num_iters, tol))
    n, m = cost.shape[-2], cost.shape[-1]
    flat, flat_plan = cost.reshape(-1, n, m), plan_cost.reshape(-1, n, m)
    rewards = [
        ot_rewards(c, sinkhorn_cpu(p, epsilon, num_iters, tol, kernel_dtype=kernel_dtype))
        for c, p in zip(flat, flat_plan, strict=True)
    ]
    return torch.stack(rewards).reshape(cost.shape[:-1])
