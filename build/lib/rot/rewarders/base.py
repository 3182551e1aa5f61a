"""The rewarder contract: what the trainer calls, and one way to build each rewarder.

A rewarder relabels each finished episode before it enters the replay (paper Algorithm 1):
:meth:`Rewarder.relabel` sets ``episode.rewards`` ``(T,)`` and returns metrics. Its state is
checkpointed with the run (:meth:`~Rewarder.state_dict`). A learned rewarder (DAC) also trains
(:meth:`LearnedRewarder.update`, once per agent update) and rescores every replay batch
(:meth:`LearnedRewarder.transition_rewards`), so it never serves stale rewards.

Each rewarder is built the way every component is, from its config's ``_target_``:
``cls(context, **settings)``, with ``settings`` its config's keys (the fields of its
``settings_class``, each with its type, default, doc and bound: the schema of its
``cfgs/rewarder/*.yaml``) and ``context`` what the run provides (:class:`RewarderContext`); each
class takes from it what it needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import torch
from torch import nn

from rot.data.episode import Episode
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec
from rot.settings import Settings


@dataclass(frozen=True)
class RewarderContext:
    """What a run hands its rewarder besides the config's settings.

    demo_obs: ``(N, T_e+1, *obs_shape)`` expert observations as the agent sees them (features,
    or frame-stacked uint8 pixels); None when the run has no demos (the env reward).
    feature_processor: the agent's online ``f_phi`` (encoder + actor trunk).
    obs_spec: the run's observations (:class:`~rot.obs_spec.ObsSpec`).
    device: where rewards are computed; action_dim: A (a rewarder of actions needs it).
    """

    demo_obs: np.ndarray | None
    feature_processor: nn.Module
    obs_spec: ObsSpec
    device: torch.device | str
    action_dim: int | None = None

    def require_demos(self, who: str) -> np.ndarray:
        """The demo observations, or a :class:`~rot.errors.ConfigError` saying ``who`` needs
        them."""
        if self.demo_obs is None:
            raise ConfigError(f"{who} scores against demos: the run loaded none")
        return self.demo_obs


class Rewarder:
    """Base of the rewarders. Class attributes tell the trainer and the factory what it needs:

    ``uses_demos``: the run must load demos for it; ``recomputes_rewards``: replay batches are
    rescored with :meth:`LearnedRewarder.transition_rewards`; ``replay_scale``: what the replay
    multiplies stored rewards by when it draws a batch (a rescaling rule changes it, never the
    stored rewards).
    """

    uses_demos = True
    recomputes_rewards = False
    settings_class: ClassVar[type[Settings] | None] = None  # its config's keys (None: none)

    @property
    def replay_scale(self) -> float:
        return 1.0

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        """Set ``episode.rewards`` ``(T,)``; ``frames``: the episode's frames (for rewarders
        that refresh their target features from ``feature_processor``). Returns metrics."""
        raise NotImplementedError

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class LearnedRewarder(Rewarder):
    """A rewarder that trains along with the agent and rescores every replay batch."""

    recomputes_rewards = True

    def transition_rewards(
        self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor
    ) -> torch.Tensor:
        """Rewards ``(K,)`` of transitions ``o_t`` ``(K, *obs_shape)``, ``a_t`` ``(K, A)``,
        ``o_{t+1}`` ``(K, *obs_shape)``."""
        raise NotImplementedError

    def update(
        self,
        policy_obs: torch.Tensor,
        policy_action: torch.Tensor,
        expert_obs: torch.Tensor,
        expert_action: torch.Tensor,
    ) -> dict[str, float]:
        """One training step on agent ``(B, *obs_shape), (B, A)`` and expert pairs."""
        raise NotImplementedError


class EnvRewarder(Rewarder):
    """Keeps the environment reward (DrQ-v2 with the task reward): no demos, no settings."""

    uses_demos = False

    def __init__(self, context: RewarderContext | None = None) -> None:
        pass

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        episode.rewards = episode.env_rewards.astype(np.float32)
        return {}


@dataclass
class EnvNode:
    """The Hydra schema of ``cfgs/rewarder/env.yaml``: no settings."""

    _target_: str = "rot.rewarders.EnvRewarder"
