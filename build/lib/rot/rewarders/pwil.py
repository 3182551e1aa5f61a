"""PWIL's reward (Dadashi et al., ICLR 2021) on the same target features as the OT rewarder.

Primal Wasserstein imitation learning couples the agent's steps to the expert's greedily, one
step at a time (:func:`rot.ot.greedy_coupling_costs`, their Algorithm 1), and rewards step ``t``
with ``alpha * exp(-sigma * c_t)``, ``sigma = beta * T / sqrt(d)`` (``T`` the
episode's steps, ``d`` the atoms' dimension). Their constants: ``alpha = beta = 5``. The atoms are
standardised by the expert atoms' mean and standard deviation (their ``StandardScaler``: a
dimension with no spread keeps scale 1), and every step of every demo is an atom (one pool, each
of weight ``1/M``): PWIL pools its demos rather than picking the closest.

Here the atoms are the target features of ``o_1 .. o_T`` (transition ``t`` earns the reward of
``o_{t+1}``, as for OT) and of demo steps ``1 .. T_e``; PWIL used raw states and actions, which
pixels do not have. The reward is bounded by ``alpha`` and needs no scale rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from rot import ot
from rot.data.episode import Episode
from rot.rewarders.target import DemoFeatureRewarder, TargetSettings
from rot.settings import OneOf, positive, setting


def pwil_rewards(
    agent: torch.Tensor, expert: torch.Tensor, alpha: float, beta: float
) -> torch.Tensor:
    """PWIL's rewards of a trajectory (already standardised atoms).

    Args:
        agent: ``(T, d)`` agent atoms in time order.
        expert: ``(M, d)`` expert atoms.
        alpha, beta: PWIL's constants.
    Returns:
        ``(T,)`` rewards ``alpha * exp(-beta * T / sqrt(d) * c_t)``.
    """
    sigma = beta * len(agent) / math.sqrt(agent.shape[-1])
    return alpha * torch.exp(-sigma * ot.greedy_coupling_costs(agent, expert))


def standardizer(atoms: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(M, d)`` atoms -> mean ``(d,)`` and standard deviation ``(d,)`` (population, as
    sklearn's ``StandardScaler``; 1 where a dimension has no spread)."""
    mean = atoms.mean(0)
    std = atoms.std(0, correction=0)
    return mean, torch.where(std > 0, std, torch.ones_like(std))


@dataclass
class PWILSettings(TargetSettings):
    """PWIL's constants (Dadashi et al. 2021)."""

    alpha: float = setting(5.0, "the reward's maximum (PWIL: 5)", positive())
    beta: float = setting(
        5.0, "the kernel's width, sigma = beta * T / sqrt(d) (PWIL: 5)", positive()
    )
    standardize: bool = setting(
        True,
        "standardise the atoms by the expert atoms' mean and std (PWIL's StandardScaler)",
        OneOf((True, False)),
    )


class PWILRewarder(DemoFeatureRewarder):
    """PWIL rewards of each finished episode against all demos (module docstring).

    The context and settings (:class:`PWILSettings`) as
    :class:`~rot.rewarders.target.DemoFeatureRewarder`'s.
    """

    settings_class = PWILSettings
    settings: PWILSettings

    def expert_atoms(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Standardised expert atoms ``(N*T_e, d)`` (demo steps ``1 .. T_e`` of the cached
        demo features) and the ``(d,)`` mean and scale that standardise them."""
        y = self.demo_features()[:, 1:]
        atoms = y.reshape(-1, y.shape[-1]).double()
        if self.settings.standardize:
            mean, scale = standardizer(atoms)
        else:
            mean, scale = torch.zeros_like(atoms[0]), torch.ones_like(atoms[0])
        return (atoms - mean) / scale, mean, scale

    @torch.no_grad()
    def rewards(self, obs: torch.Tensor) -> torch.Tensor:
        """``(T+1, *obs_shape)`` observations -> ``(T,)`` rewards of ``o_1 .. o_T``."""
        expert, mean, scale = self.expert_atoms()
        agent = (self.encode(obs[1:]).double() - mean) / scale
        return pwil_rewards(agent, expert, self.settings.alpha, self.settings.beta).float()

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        """Set ``episode.rewards`` ``(T,)`` (refreshing the target first when it is due, as
        :class:`~rot.rewarders.ot.ClosestDemoRewarder`). Returns ``pwil/`` metrics."""
        self.count_frames(frames, feature_processor)
        rewards = self.rewards(self.episode_observations(episode)).cpu().numpy()
        if not np.all(np.isfinite(rewards)):
            raise FloatingPointError("PWIL rewards are not finite")
        episode.rewards = rewards.astype(np.float32)
        return {
            "pwil/mean_reward": float(rewards.mean()),
            "pwil/return": float(rewards.sum()),
            "pwil/refreshes": float(self.num_refreshes),
        }


@dataclass
class PWILNode(PWILSettings):
    """The Hydra schema of ``cfgs/rewarder/pwil.yaml``."""

    _target_: str = "rot.rewarders.PWILRewarder"
