"""Reward squashing: a fixed map of the per-step OT reward, applied before the replay.

OTR (Luo et al., ICLR 2023; their ``squashing_exponential``) squashes the OT reward
``r_t = -sum_j C_tj P_tj`` as ``alpha * exp(beta' * r_t)`` with ``beta' = beta * T / d``: ``T``
atoms of weight ``1/T`` make ``T r_t`` the step's mean cost, and ``d`` (the atoms' dimension,
their ``normalize_by_atom``) keeps the exponent's range comparable across tasks. Their
constants: ``alpha = beta = 5``. A squashed reward lies in ``(0, alpha]`` and replaces the reward
scale (the scale rule is not applied: the squash sets the reward's size).
"""

from __future__ import annotations

import torch

SQUASHES = (None, "exp")


class RewardSquash:
    """``rewarder.squash``: None (the OT reward as it is, scaled by the scale rule) or ``exp``.

    The values come checked, from the rewarder's settings
    (:class:`~rot.rewarders.ot.MatchingSettings`).

    Args:
        kind: one of :data:`SQUASHES`.
        alpha: the squashed reward's maximum (OTR: 5).
        beta: the exponent's slope (OTR: 5).
        per_dim: divide ``beta * T`` by the feature dimension ``d`` (OTR's default).
    """

    def __init__(
        self, kind: str | None, alpha: float = 5.0, beta: float = 5.0, per_dim: bool = True
    ) -> None:
        self.kind, self.alpha, self.beta, self.per_dim = kind, float(alpha), float(beta), per_dim

    @property
    def enabled(self) -> bool:
        return self.kind is not None

    def __call__(
        self, rewards: torch.Tensor, feature_dim: int, mass_weighted: bool = True
    ) -> torch.Tensor:
        """``(..., n)`` OT rewards of ``n`` atoms (weights ``1/n``) -> ``alpha *
        exp(beta * n / d * r)`` (``d = 1`` unless ``per_dim``); ``mass_weighted=False``: rewards
        that are already a step's whole cost (the step-aligned reward), ``n`` taken as 1. The
        rewards unchanged when disabled."""
        if not self.enabled:
            return rewards
        n = rewards.shape[-1] if mass_weighted else 1
        slope = self.beta * n / (feature_dim if self.per_dim else 1)
        return self.alpha * torch.exp(slope * rewards)
