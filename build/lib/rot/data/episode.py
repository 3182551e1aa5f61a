"""A finished episode, as recorded by the rollout and relabelled by a rewarder."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rot.envs.base import TimeStep
from rot.obs_spec import ObsSpec


@dataclass
class Episode:
    """One episode of ``T`` agent steps.

    features: ``(T+1, d)`` float32; pixels: ``(T+1, 3, H, W)`` uint8 or None (unstacked frames);
    actions: ``(T, A)``; env_rewards, successes: ``(T,)``; rewards: ``(T,)`` the training reward
    (set by a rewarder; ``rewards[t]`` is earned on the transition ``o_t -> o_{t+1}``).
    """

    features: np.ndarray
    pixels: np.ndarray | None
    actions: np.ndarray
    env_rewards: np.ndarray
    successes: np.ndarray
    rewards: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.actions)

    def succeeded(self, at_end: bool = False) -> bool:
        """Success at any step (Meta-World), or at the last step (``at_end``: Fetch)."""
        return succeeded(self.successes, at_end)

    def observations(self, obs_spec: ObsSpec) -> np.ndarray:
        """Unstacked observations ``(T+1, *obs_spec.frame_shape)``: pixels or features."""
        if obs_spec.is_pixels:
            if self.pixels is None:
                raise ValueError("episode has no pixels")
            return self.pixels
        return self.features


@dataclass
class EpisodeBuilder:
    """Accumulates TimeSteps and actions into an :class:`Episode`."""

    features: list = field(default_factory=list)
    pixels: list = field(default_factory=list)
    actions: list = field(default_factory=list)
    env_rewards: list = field(default_factory=list)
    successes: list = field(default_factory=list)

    def start(self, ts: TimeStep) -> None:
        for name in ("features", "pixels", "actions", "env_rewards", "successes"):
            getattr(self, name).clear()
        self._add_obs(ts)

    def _add_obs(self, ts: TimeStep) -> None:
        self.features.append(ts.features)
        if ts.pixels is not None:
            self.pixels.append(ts.pixels)

    def add(self, action: np.ndarray, ts: TimeStep) -> None:
        self.actions.append(np.asarray(action, dtype=np.float32))
        self.env_rewards.append(ts.reward)
        self.successes.append(ts.success)
        self._add_obs(ts)

    def build(self) -> Episode:
        return Episode(
            features=np.stack(self.features).astype(np.float32),
            pixels=np.stack(self.pixels) if self.pixels else None,
            actions=np.stack(self.actions),
            env_rewards=np.asarray(self.env_rewards, dtype=np.float32),
            successes=np.asarray(self.successes, dtype=bool),
        )


def succeeded(successes: np.ndarray, at_end: bool = False) -> bool:
    """``successes`` ``(T,)`` bool per step -> the episode's success (any step, or the last)."""
    return bool(successes[-1]) if at_end else bool(np.any(successes))
