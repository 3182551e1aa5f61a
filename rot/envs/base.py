"""The environment contract shared by every suite.

A suite implements :class:`SuiteEnv` (one physics step, state features, one camera frame). The
generic :class:`Env` adds action repeat, the episode time limit, the choice of observation
(``features`` or frame-stacked ``pixels``) and the per-step record that the rollout, the demo
collector and the replay all consume.
"""

from __future__ import annotations

import abc
import collections
import time
from dataclasses import dataclass

import numpy as np

from rot.obs_spec import OBS_TYPES, ObsSpec


class SuiteEnv(abc.ABC):
    """One task of one suite, without action repeat or time limit."""

    features_dim: int
    action_dim: int

    @abc.abstractmethod
    def reset(self) -> np.ndarray:
        """Start an episode. Returns features ``(features_dim,)`` float32."""

    @abc.abstractmethod
    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        """One physics step. Returns ``(features (features_dim,), reward, success)``."""

    @abc.abstractmethod
    def render(self) -> np.ndarray:
        """The current camera frame, upright, ``(3, H, W)`` uint8."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Free renderers and simulators."""

    def expert_action(self) -> np.ndarray:
        """A scripted expert's action for the current state (suites that have one)."""
        raise NotImplementedError(f"{type(self).__name__} has no scripted expert")

    @property
    def reports_success(self) -> bool | None:
        """Whether the env's steps have reported a success flag (None: the suite's
        ``has_success`` says, as for every suite but ``gymnasium``, whose envs may or may not)."""
        return None

    @property
    def has_state(self) -> bool:
        """Whether :meth:`get_state` records a simulator state (demo collection stores it)."""
        return True

    def get_state(self) -> np.ndarray:
        """The simulator state ``(S,)`` float64 that the current frame is drawn from (demo files
        record it at every step instead of pixels)."""
        raise NotImplementedError(f"{type(self).__name__} cannot record its simulator state")

    def render_state(self, state: np.ndarray) -> np.ndarray:
        """The frame ``(3, H, W)`` uint8 of a state from :meth:`get_state`, by the renderer
        :meth:`render` uses (``render() == render_state(get_state())``). Call it after a
        :meth:`reset` of the episode's seed: a task variation may change the model (object and
        goal placements), which the state does not hold. The live episode is not changed."""
        raise NotImplementedError(f"{type(self).__name__} cannot render a recorded state")

    # Optional state for exact resume (suites that can, override both).
    def get_rng_state(self) -> dict:
        return {}

    def set_rng_state(self, state: dict) -> None:  # noqa: B027
        pass


@dataclass
class TimeStep:
    """What the agent sees after a reset or an (action-repeated) step.

    observation: what the agent acts on, ``(frame_stack*3, H, W)`` uint8 or ``(features_dim,)``
    float32. ``features`` ``(features_dim,)`` and ``pixels`` ``(3, H, W)`` (or None when not
    rendered) are the unstacked per-step records that demos and the replay store.
    """

    observation: np.ndarray
    features: np.ndarray
    pixels: np.ndarray | None
    reward: float
    success: bool
    first: bool
    last: bool


class Env:
    """Action repeat, time limit, frame stacking and observation selection over a SuiteEnv.

    Args:
        suite_env: the raw task.
        obs_type: ``features`` or ``pixels``.
        action_repeat: physics steps per agent step (rewards summed, success if any sub-step).
        episode_frames: physics steps per episode (the last agent step may repeat fewer times).
        frame_stack: frames stacked along channels for ``pixels``.
        record_pixels: also render frames when ``obs_type=features`` (demo collection, videos).
        img_size: the suite env's frame size (needed for ``pixels``).

    ``obs_spec`` (:class:`~rot.obs_spec.ObsSpec`) describes the observations for everyone else.
    """

    def __init__(
        self,
        suite_env: SuiteEnv,
        obs_type: str,
        action_repeat: int,
        episode_frames: int,
        frame_stack: int,
        record_pixels: bool = False,
        img_size: int | None = None,
    ) -> None:
        if obs_type not in OBS_TYPES:
            raise ValueError(f"obs_type must be one of {OBS_TYPES}, got {obs_type!r}")
        if obs_type == "pixels" and img_size is None:
            raise ValueError("obs_type=pixels needs the frame size (img_size)")
        if action_repeat < 1 or episode_frames < 1 or frame_stack < 1:
            raise ValueError("action_repeat, episode_frames and frame_stack must be >= 1")
        self.suite_env = suite_env
        self.obs_type = obs_type
        self.action_repeat = action_repeat
        self.episode_frames = episode_frames
        self.frame_stack = frame_stack
        self.render_pixels = obs_type == "pixels" or record_pixels
        self._frames: collections.deque = collections.deque(maxlen=frame_stack)
        self._physics_steps = 0
        self.render_seconds = 0.0  # time spent rendering observations (the trainer's time/render)
        self.episode_steps = -(-episode_frames // action_repeat)  # agent steps per episode
        self.action_shape = (suite_env.action_dim,)
        if obs_type == "pixels":
            assert img_size is not None  # checked above
            self.obs_spec = ObsSpec.pixels(img_size, frame_stack)
        else:
            self.obs_spec = ObsSpec.features(suite_env.features_dim)

    def _timestep(self, features, reward, success, first, last) -> TimeStep:
        features = np.asarray(features, dtype=np.float32)
        pixels = None
        if self.render_pixels:
            t0 = time.perf_counter()
            pixels = self.suite_env.render()
            self.render_seconds += time.perf_counter() - t0
        if self.obs_spec.is_pixels:
            if pixels is None or pixels.shape != self.obs_spec.frame_shape:
                shape = None if pixels is None else pixels.shape
                raise ValueError(f"frames are {shape}, expected {self.obs_spec.frame_shape}")
            # online frame stacking: the rule of rot.obs_spec.stack_frames (first frame repeated)
            if first:
                self._frames.extend([pixels] * self.frame_stack)
            else:
                self._frames.append(pixels)
            observation = np.concatenate(list(self._frames), axis=0)
        else:
            observation = features
        return TimeStep(observation, features, pixels, float(reward), bool(success), first, last)

    def reset(self) -> TimeStep:
        self._physics_steps = 0
        features = self.suite_env.reset()
        return self._timestep(features, 0.0, False, True, False)

    def step(self, action: np.ndarray) -> TimeStep:
        action = np.asarray(action, dtype=np.float32)
        if action.shape != self.action_shape:
            raise ValueError(f"action shape {action.shape} != expected {self.action_shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"non-finite action {action}")
        reward, success = 0.0, False
        for _ in range(self.action_repeat):
            features, r, s = self.suite_env.step(action)
            reward += r
            success = success or s
            self._physics_steps += 1
            if self._physics_steps >= self.episode_frames:
                break
        last = self._physics_steps >= self.episode_frames
        return self._timestep(features, reward, success, False, last)

    def render(self) -> np.ndarray:
        """Current frame ``(3, H, W)`` uint8 (for videos)."""
        return self.suite_env.render()

    def close(self) -> None:
        self.suite_env.close()
