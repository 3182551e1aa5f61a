"""The frozen target copy of the agent's feature processor that learned-feature rewarders read."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from rot.data.episode import Episode
from rot.errors import CheckpointError, ConfigError
from rot.rewarders.base import Rewarder, RewarderContext
from rot.settings import Indices, OneOf, Settings, integer, setting


@dataclass
class TargetSettings(Settings):
    """The target feature processor's keys, shared by every learned-feature rewarder."""

    target_update_frames: int | None = setting(
        20000,
        "refresh the target features every this many frames; null: never (the BC features "
        "for the whole run, what the 2022 code's Meta-World runs had)",
        integer(1, nullable=True),
    )
    encode_batch_size: int = setting(512, "chunk size when encoding observations", integer(1))
    features: str = setting(
        "trunk",
        "what the cost compares: trunk, the target copy of the agent's encoder + actor trunk "
        "(the paper's); observation, the feature observations themselves (obs_type=features; "
        "nothing to refresh)",
        OneOf(("trunk", "observation")),
    )
    observation_dims: list[int] | None = setting(
        None,
        "features=observation only: the observation's dims (0-based) that the cost compares, "
        "e.g. a goal-relative vector; null: all of them",
        Indices(nullable=True),
    )

    prefix: ClassVar[str] = "rewarder"


class ObservationDims(nn.Module):
    """``(..., d) -> (..., len(dims))``: the observations' ``dims``, in that order (the
    "target" of ``features=observation observation_dims=[...]``; nothing to learn)."""

    dims: torch.Tensor

    def __init__(self, dims: list[int]) -> None:
        super().__init__()
        self.register_buffer("dims", torch.as_tensor(dims, dtype=torch.long), persistent=False)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs.index_select(-1, self.dims)


class TargetFeatureRewarder(Rewarder):
    """Base of the rewarders that score observations in the agent's feature space.

    Holds a frozen copy of the online ``f_phi`` (encoder + trunk), refreshed every
    ``target_update_frames`` frames (paper Sec. 4: the target features change slowly, so rewards
    stay comparable between refreshes). With ``features=observation`` the "target" is the
    identity: the cost compares the feature observations themselves (only their
    ``observation_dims``, where given: :class:`ObservationDims`), and a refresh changes nothing
    (it is still counted).

    Args:
        context: the run's (:class:`~rot.rewarders.base.RewarderContext`): the agent's online
            feature processor, the observations (which records of an episode to read, how to
            stack) and the device.
        settings: the rewarder's settings (its ``settings_class``), default: the defaults;
        overrides: settings by name, on top of ``settings`` (what ``_target_`` passes from
            ``cfgs/rewarder/*.yaml``).
    """

    settings_class: ClassVar[type[TargetSettings]] = TargetSettings

    def __init__(
        self, context: RewarderContext, settings: TargetSettings | None = None, **overrides: Any
    ) -> None:
        self.settings = self.settings_class.of(settings, **overrides)  # checked once, there
        self.obs_spec = context.obs_spec
        self.device = torch.device(context.device)
        self.frames_since_refresh = 0
        self.num_refreshes = 0
        self.learned = self.settings.features == "trunk"
        if not self.learned and self.obs_spec.is_pixels:
            raise ConfigError(
                "rewarder.features=observation compares the observations themselves: it needs "
                "obs_type=features"
            )
        self.observation_dims = self._observation_dims()
        processor: nn.Module = context.feature_processor
        if not self.learned:
            dims = self.observation_dims
            processor = nn.Identity() if dims is None else ObservationDims(dims)
        self.target = copy.deepcopy(processor).to(self.device).eval()
        for p in self.target.parameters():
            p.requires_grad_(False)

    def _observation_dims(self) -> list[int] | None:
        """``observation_dims`` as plain ints, checked against the features=observation choice
        and the observation's width (the one bound only the run knows)."""
        dims = self.settings.observation_dims
        if dims is None:
            return None
        if self.learned:
            raise ConfigError(
                "rewarder.observation_dims picks dims of the observations: it needs "
                "rewarder.features=observation"
            )
        width = self.obs_spec.frame_shape[-1]
        dims = [int(i) for i in dims]
        if max(dims) >= width:
            raise ConfigError(
                f"rewarder.observation_dims must be dims < {width} (the observation's width), "
                f"got {dims}"
            )
        return dims

    def refresh(self, feature_processor: nn.Module) -> None:
        """Copy the online weights into the target (with ``features=observation``: nothing to
        copy)."""
        if self.learned:
            self.target.load_state_dict(feature_processor.state_dict())
        self.frames_since_refresh = 0
        self.num_refreshes += 1

    def count_frames(self, frames: int, feature_processor: nn.Module) -> None:
        """Add an episode's frames; refresh the target once ``target_update_frames`` are reached."""
        self.frames_since_refresh += frames
        every = self.settings.target_update_frames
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
        size = self.settings.encode_batch_size
        chunks = [self.target(obs[i : i + size].float()) for i in range(0, len(obs), size)]
        return torch.cat(chunks)

    def state_dict(self) -> dict:
        return {
            "target": self.target.state_dict(),
            "features": self.settings.features,
            "observation_dims": self.observation_dims,
            "frames_since_refresh": self.frames_since_refresh,
            "num_refreshes": self.num_refreshes,
        }

    def load_state_dict(self, state: dict) -> None:
        saved = state.get("features", "trunk")  # checkpoints before the key: the trunk's
        if saved != self.settings.features:
            raise CheckpointError(
                f"the checkpoint's rewarder compared features={saved}, this run's "
                f"rewarder.features={self.settings.features}"
            )
        saved_dims = state.get("observation_dims")  # checkpoints before the key: all of them
        if saved_dims != self.observation_dims:
            raise CheckpointError(
                f"the checkpoint's rewarder compared observation_dims={saved_dims}, this run's "
                f"rewarder.observation_dims={self.observation_dims}"
            )
        self.target.load_state_dict(state["target"])
        self.frames_since_refresh = int(state["frames_since_refresh"])
        self.num_refreshes = int(state["num_refreshes"])


class DemoFeatureRewarder(TargetFeatureRewarder):
    """A target-feature rewarder that scores against the demos' target features: holds the demo
    observations on the device and their features, encoded once per target (dropped at every
    refresh and load).

    ``context.demo_obs``: ``(N, T_e+1, *obs_shape)`` expert observations as the agent sees
    them; the rest as :class:`TargetFeatureRewarder`.
    """

    def __init__(
        self, context: RewarderContext, settings: TargetSettings | None = None, **overrides: Any
    ) -> None:
        demo_obs = context.require_demos(type(self).__name__)
        super().__init__(context, settings, **overrides)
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
