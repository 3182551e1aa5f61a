"""The frozen target copy of the agent's feature processor that learned-feature rewarders read."""

from __future__ import annotations

import copy

import torch
from torch import nn

from rot.envs.base import stack_frames
from rot.episode import Episode
from rot.errors import ConfigError
from rot.rewarders.base import Rewarder, RewarderContext


class TargetFeatureRewarder(Rewarder):
    """Base of the rewarders that score observations in the agent's feature space.

    Holds a frozen copy of the online ``f_phi`` (encoder + trunk), refreshed every
    ``target_update_frames`` frames (paper Sec. 4: the target features change slowly, so rewards
    stay comparable between refreshes).

    Args:
        feature_processor: the agent's online feature processor.
        obs_type: ``features`` or ``pixels`` (which observations of an episode to read).
        frame_stack: frames stacked for pixels.
        device: where the features are computed.
        target_update_frames: refresh after this many frames; None: never (the features of the
            starting policy for the whole run, what the 2022 code's Meta-World runs had).
        encode_batch_size: chunk size when encoding observations.
    """

    @classmethod
    def build(cls, context: RewarderContext, **settings) -> TargetFeatureRewarder:
        """``cls(demo_obs, feature_processor, obs_type, frame_stack, device, **settings)``."""
        c = context
        return cls(c.demo_obs, c.feature_processor, c.obs_type, c.frame_stack, c.device, **settings)

    def __init__(
        self,
        feature_processor: nn.Module,
        obs_type: str,
        frame_stack: int,
        device,
        target_update_frames: int | None,
        encode_batch_size: int,
    ) -> None:
        if target_update_frames is not None and target_update_frames < 1:
            raise ConfigError(
                f"rewarder.target_update_frames must be >= 1 or null (never), got "
                f"{target_update_frames}"
            )
        self.obs_type = obs_type
        self.frame_stack = frame_stack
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
        due = self.target_update_frames is not None
        if due and self.frames_since_refresh >= self.target_update_frames:
            self.refresh(feature_processor)

    def episode_observations(self, episode: Episode) -> torch.Tensor:
        """``(T+1, *obs_shape)`` observations of an episode as the agent sees them (pixels
        frame-stacked), on the device."""
        obs = episode.observations(self.obs_type)
        if self.obs_type == "pixels":
            obs = stack_frames(obs, self.frame_stack)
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
