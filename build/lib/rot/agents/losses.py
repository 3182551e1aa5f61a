"""Small pure loss functions of the DDPG + BC objective (paper Eq. 1-4 and Appendix C)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import cast

import torch
import torch.nn.functional as F

BC_LOSSES = ("gaussian_nll", "mse")
Q_NORM_FLOOR = 1e-6  # normalize_q: the smallest mean |Q| divided by (a division guard, not a knob)


def min_q(qs: Sequence[torch.Tensor]) -> torch.Tensor:
    """Elementwise minimum of Q heads, each ``(B, 1)`` -> ``(B, 1)``."""
    if len(qs) == 2:
        return torch.min(qs[0], qs[1])
    return torch.stack(tuple(qs)).min(0).values


def reduce_q(qs: Sequence[torch.Tensor], how: str) -> torch.Tensor:
    """The actor's value of an action from the heads ``(B, 1)`` each: ``min`` (DrQ-v2's clipped
    double Q) or ``mean`` (REDQ's ensemble average, for more than two heads)."""
    if how == "min":
        return min_q(qs)
    if how == "mean":
        return torch.stack(tuple(qs)).mean(0)
    raise ValueError(f"unknown Q reduction {how!r}; known: {list(Q_REDUCTIONS)}")


Q_REDUCTIONS = ("min", "mean")


def td_target(
    reward: torch.Tensor, discount: torch.Tensor, next_qs: Sequence[torch.Tensor]
) -> torch.Tensor:
    """Clipped n-step target ``y = R + gamma^n * min_i Q_i'``: two heads is DrQ-v2's clipped
    double Q; REDQ/RLPD pass a random subset of an ensemble's heads.

    Args:
        reward: ``(B, 1)`` discounted n-step return ``sum_i gamma^i r_{t+i}``.
        discount: ``(B, 1)`` bootstrap factor ``gamma^n`` (0 at terminal states).
        next_qs: ``(B, 1)`` each, target-critic values at ``(s_{t+n}, a_{t+n})``.
    Returns:
        ``(B, 1)``.
    """
    return reward + discount * min_q(next_qs)


def critic_loss(
    qs: Sequence[torch.Tensor], target: torch.Tensor
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """``sum_i MSE(Q_i, y)`` over the heads; all ``(B, 1)``, target detached by the caller."""
    loss = cast(torch.Tensor, sum(F.mse_loss(q, target) for q in qs))
    return loss, {
        "train/critic_loss": loss.detach(),
        "train/critic_q1": qs[0].detach().mean(),
        "train/critic_target_q": target.detach().mean(),
    }


def conservative_penalty(
    q_policy: Sequence[torch.Tensor],
    q_data: Sequence[torch.Tensor],
    floor: torch.Tensor | None = None,
) -> torch.Tensor:
    """``mean_batch sum_i [Q_i(s, a_pi) - Q_i(s, a_data)]``: a CQL-style gap (Kumar et al. 2020,
    with one policy action in place of the log-sum-exp), added to the critic loss times a weight.
    It lowers the critics' values of the actor's own actions relative to the replay's, so the
    actor cannot climb values the critic has no data for.

    ``floor`` calibrates it as Cal-QL does (Nakamoto et al. 2023, Eq. 4.1): the pushed-down term
    is ``max(Q_i(s, a_pi), V(s))`` with ``V(s)`` a Monte-Carlo return of a reference policy, so
    the penalty stops pushing once ``Q`` is at the reference's return and ``Q`` stays on the
    return's scale instead of sinking below it.

    Args:
        q_policy: ``(B, 1)`` per head, at the actor's (noisy, detached) actions.
        q_data: ``(B, 1)`` per head, at the replay batch's actions.
        floor: ``(B, 1)`` or None.
    Returns:
        scalar.
    """
    if floor is not None:
        q_policy = [torch.maximum(q, floor) for q in q_policy]
    gap = cast(torch.Tensor, sum(p - d for p, d in zip(q_policy, q_data, strict=True)))
    return gap.mean()


def bc_loss(
    mean_action: torch.Tensor,
    expert_action: torch.Tensor,
    kind: str = "mse",
    sigma: float | None = None,
) -> torch.Tensor:
    """Behaviour-cloning loss, summed over action dims and averaged over the batch.

    ``mse``: ``|a_e - pi(s_e)|^2`` (paper Eq. 1).
    ``gaussian_nll``: ``-log N(a_e; pi(s_e), sigma^2)``
    ``= |a_e - pi(s_e)|^2 / (2 sigma^2) + A (log sigma + log(2 pi)/2)``, what the 2022 ROT code
    optimised; so ``alpha * gaussian_nll`` has the gradient of ``alpha / (2 sigma^2) * mse``
    (alpha=0.03, sigma=0.1: 1.5 x mse).

    Args:
        mean_action: ``(B, A)`` the policy's mean action on expert observations.
        expert_action: ``(B, A)``.
        kind: ``mse`` or ``gaussian_nll``; sigma: the latter's std.
    """
    sq = (mean_action - expert_action).pow(2).sum(-1)
    if kind == "mse":
        return sq.mean()
    if kind == "gaussian_nll":
        if sigma is None:
            raise ValueError("bc loss gaussian_nll needs sigma")
        a = mean_action.shape[-1]
        const = a * (math.log(sigma) + 0.5 * math.log(2 * math.pi))
        return (sq / (2 * sigma**2)).mean() + const
    raise ValueError(f"unknown bc loss {kind!r}; known: {BC_LOSSES}")


def qfilter_weight(
    q_policy: torch.Tensor, q_bc: torch.Tensor, margin: float | torch.Tensor = 0.0
) -> torch.Tensor:
    """Soft Q-filter ``lambda = mean_batch 1[Q(s, pi_BC(s)) + margin > Q(s, pi(s))]``.

    ``margin=0`` is the paper's Eq. 3. A margin ``m > 0`` (in Q units) turns the BC term off on a
    state only where the actor's action beats the BC policy's by more than ``m``: a critic a few
    hundred updates old ranks actions it has never seen by differences of 0.01-0.1 (RESULTS 7.1).

    Args:
        q_policy, q_bc: ``(B, 1)`` critic values of the current and the BC policy's actions.
        margin: ``>= 0``, a number or one per state ``(B, 1)``.
    Returns:
        scalar in [0, 1], no gradient.
    """
    return (q_bc + margin > q_policy).float().mean().detach()


def actor_loss(
    q_policy: torch.Tensor,
    bc: torch.Tensor | None,
    q_coef: torch.Tensor | float = 1.0,
    bc_coef: torch.Tensor | float = 0.0,
    normalize_q: bool = False,
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """ROT actor loss ``q_coef * (-Q(s, pi(s))) + bc_coef * BC`` (paper Eq. 2).

    The soft Q-filter and a schedule give ``q_coef = 1 - lambda``, ``bc_coef = alpha * lambda``;
    the fixed-weight ablation ``1, alpha`` (``rot/agents/regularizers.py``). With ``bc=None`` (no
    regularizer) it is DDPG's ``-Q``. ``normalize_q`` uses ``-Q / mean_batch |Q|`` (detached
    denominator, TD3+BC) as the Q term.

    Args:
        q_policy: ``(B, 1)`` min of the twin critics at the policy's action.
        bc: scalar BC loss on an expert batch, or None.
        q_coef, bc_coef: the two terms' coefficients (numbers or scalar tensors).
    """
    q_term = -q_policy.mean()
    if normalize_q:
        q_term = q_term / q_policy.detach().abs().mean().clamp_min(Q_NORM_FLOOR)
    if bc is None:
        q_mean = q_policy.detach().mean()
        return q_term, {"train/actor_loss": q_term.detach(), "train/actor_q": q_mean}
    loss = q_coef * q_term + bc_coef * bc
    return loss, {
        "train/actor_loss": loss.detach(),
        "train/actor_q": q_policy.detach().mean(),
        "bc/loss": bc.detach(),
    }
