"""What the agent observes, described once: the observation spec and frame stacking.

:func:`rot.envs.make_env` makes the run's :class:`ObsSpec` (``env.obs_spec``) and hands it to the
agent (its input shape), the replay (what a slot stores, how samples are stacked), the rewarder
and the expert sampler (how demos and episodes become observations). Everything stored is
*unstacked* (``frame_shape``: one step's features or frame); the agent sees ``shape``. Stacking
repeats an episode's first frame, by one rule (:func:`stack_offsets`) wherever it happens.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OBS_TYPES = ("features", "pixels")


def stack_offsets(pos: np.ndarray, frame_stack: int) -> np.ndarray:
    """How far back each stacked frame of steps at episode positions ``pos`` ``(B,)`` lies,
    ``(B, frame_stack)``, oldest first: ``k-1, ..., 1, 0``, clipped at the episode's first
    frame (which is repeated)."""
    back = np.arange(frame_stack - 1, -1, -1)  # k-1 .. 0
    return np.minimum(back[None, :], np.asarray(pos)[:, None])


def stack_frames(frames: np.ndarray, frame_stack: int) -> np.ndarray:
    """Stack consecutive frames of one episode along channels (first frame repeated).

    Args:
        frames: ``(T, C, H, W)``.
    Returns:
        ``(T, frame_stack*C, H, W)``; row t holds frames ``t-k+1 .. t`` (clipped at 0).
    """
    t = np.arange(len(frames))
    idx = t[:, None] - stack_offsets(t, frame_stack)  # (T, k)
    stacked = frames[idx]  # (T, k, C, H, W)
    return stacked.reshape(len(frames), -1, *frames.shape[2:])


@dataclass(frozen=True)
class ObsSpec:
    """The run's observations.

    kind: ``features`` or ``pixels``.
    frame_shape: one step's record, what episodes, demos and the replay store: ``(d,)``
        float32 features or a ``(3, H, W)`` uint8 frame.
    frame_stack: frames stacked along channels into one observation (1 for features).
    """

    kind: str
    frame_shape: tuple[int, ...]
    frame_stack: int = 1

    def __post_init__(self) -> None:
        if self.kind not in OBS_TYPES:
            raise ValueError(f"obs_type must be one of {OBS_TYPES}, got {self.kind!r}")
        if self.frame_stack < 1 or (self.kind == "features" and self.frame_stack != 1):
            raise ValueError(f"frame_stack {self.frame_stack}: >= 1, and 1 for features")
        object.__setattr__(self, "frame_shape", tuple(int(d) for d in self.frame_shape))

    @classmethod
    def features(cls, dim: int) -> ObsSpec:
        return cls("features", (dim,))

    @classmethod
    def pixels(cls, img_size: int, frame_stack: int) -> ObsSpec:
        return cls("pixels", (3, img_size, img_size), frame_stack)

    @property
    def is_pixels(self) -> bool:
        return self.kind == "pixels"

    @property
    def dtype(self) -> type:
        """What a stored frame is: ``np.uint8`` pixels or ``np.float32`` features."""
        return np.uint8 if self.is_pixels else np.float32

    @property
    def shape(self) -> tuple[int, ...]:
        """What the agent sees: ``(frame_stack*3, H, W)`` or ``(d,)``."""
        c, *rest = self.frame_shape
        return (self.frame_stack * c, *rest)

    def stack(self, frames: np.ndarray) -> np.ndarray:
        """One episode's records ``(T, *frame_shape)`` -> observations ``(T, *shape)``."""
        return stack_frames(frames, self.frame_stack) if self.frame_stack > 1 else frames
