"""The frozen target copy of the agent's feature processor that learned-feature rewarders read."""

from __future__ import annotations

import copy

import numpy as np
import torch
from torch import nn

from rot.episode import Episode
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec
from rot.rewarders.base import Rewarder, RewarderContext


class TargetFeatureRewarder(Rewarder):
    """Base of the rewarders that score observations in the agent's feature space.

    Holds a frozen copy of the online ``f_phi`` (encoder + trunk), refreshed every
    ``target_update_frames`` frames (paper Sec. 4: the target features change slowly, so rewards
    stay comparable between refreshes).

    Args:
        feature_processor: the agent's online feature processor.
        obs_spec: the run's observations (which records of an episode to read, how to stack).
        device: where the features are computed.
        target_update_frames: refresh after this many frames; None: never (the features of the
            starting policy for the whole run, what the 2022 code's Meta-World runs had).
        encode_batch_size: chunk size when encoding observations.
    """

    def __init__(
        self,
        feature_processor: nn.Module,
        obs_spec: ObsSpec,
        device,
        target_update_frames: int | None,
        encode_batch_size: int,
    ) -> None:
        if target_update_frames is not None and target_update_frames < 1:
            raise ConfigError(
                f"rewarder.target_update_frames must be >= 1 or null (never), got "
                f"{target_update_frames}"
            )
        self.obs_spec = obs_spec
        self.device = torch.device(device)
        self.target_update_frames = target_update_frames
        self.encode_batch_size = encode_batch_size
        self.frames_since_refresh = 0
        self.num_refreshes = 0
        self.target = copy.deepcopy(feature_processor).eval()
        for p in self.target.parameters():
            p.requires_grad_(False)

    def refresh(self, feature_processor: nn.Module) -> None:
        """Copy the online weights into the target."""
        self.target.load_state_dict(feature_processor.state_dict())
        self.frames_since_refresh = 0
        self.num_refreshes += 1

    def count_frames(self, frames: int, feature_processor: nn.Module) -> None:
        """Add an episode's frames; refresh the target once ``target_update_frames`` are reached."""
        self.frames_since_refresh += frames
        every = self.target_update_frames
        if every is not None and self.frames_since_refresh >= every:
            self.refresh(feature_processor)

    def episode_observations(self, episode: Episode) -> torch.Tensor:
        """``(T+1, *obs_spec.shape)`` observations of an episode as the agent sees them, on the
        device."""
        obs = self.obs_spec.stack(episode.observations(self.obs_spec))
        return torch.as_tensor(obs, device=self.device)

    @torch.no_grad()
    def encode(self, obs: torch.Tensor) -> torch.Tensor:
        """``(T, *obs_shape) -> (T, feature_dim)`` through the target (no gradient)."""
        chunks = [
            self.target(obs[i : i + self.encode_batch_size].float())
            for i in range(0, len(obs), self.encode_batch_size)
        ]
        return torch.cat(chunks)

    def state_dict(self) -> dict:
        return {
            "target": self.target.state_dict(),
            "frames_since_refresh": self.frames_since_refresh,
            "num_refreshes": self.num_refreshes,
        }

    def load_state_dict(self, state: dict) -> None:
        self.target.load_state_dict(state["target"])
        self.frames_since_refresh = int(state["frames_since_refresh"])
        self.num_refreshes = int(state["num_refreshes"])


class DemoFeatureRewarder(TargetFeatureRewarder):
    """A target-feature rewarder that scores against the demos' target features: holds the demo
    observations on the device and their features, encoded once per target (dropped at every
    refresh and load).

    Args:
        demo_obs: ``(N, T_e+1, *obs_shape)`` expert observations as the agent sees them.
        feature_processor, obs_spec, device, target_update_frames, encode_batch_size: as
            :class:`TargetFeatureRewarder`.
    """

    @classmethod
    def build(cls, context: RewarderContext, **settings) -> DemoFeatureRewarder:
        """``cls(demo_obs, feature_processor, obs_spec, device, **settings)``."""
        c = context
        if c.demo_obs is None:
            raise ValueError(f"{cls.__name__} scores against demos: the context has none")
        return cls(c.demo_obs, c.feature_processor, c.obs_spec, c.device, **settings)

    def __init__(
        self,
        demo_obs: np.ndarray,
        feature_processor: nn.Module,
        obs_spec: ObsSpec,
        device,
        target_update_frames: int | None,
        encode_batch_size: int,
    ) -> None:
        super().__init__(
            feature_processor, obs_spec, device, target_update_frames, encode_batch_size
        )
        self.demo_obs = torch.as_tensor(np.asarray(demo_obs), device=self.device)
        self._demo_features: torch.Tensor | None = None  # cache, valid until the next refresh

    def demo_features(self) -> torch.Tensor:
        """``(N, T_e+1, feature_dim)``, cached until the target changes."""
        if self._demo_features is None:
            n, t = self.demo_obs.shape[:2]
            flat = self.demo_obs.reshape(n * t, *self.demo_obs.shape[2:])
            self._demo_features = self.encode(flat).reshape(n, t, -1)
        return self._demo_features

    def refresh(self, feature_processor: nn.Module) -> None:
        """Copy the online weights into the target and drop the cached demo features."""
        super().refresh(feature_processor)
        self._demo_features = None

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self._demo_features = None
