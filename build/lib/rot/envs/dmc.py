"""DeepMind Control Suite tasks (state features = the flattened observation dict)."""

from __future__ import annotations

from typing import Any

import numpy as np

from rot.envs.base import SuiteEnv
from rot.errors import ConfigError


class DMCEnv(SuiteEnv):
    """One DMC task. Actions in [-1, 1] are mapped to the task's action bounds.

    Args:
        domain, task: e.g. ``cartpole``, ``swingup``.
        seed: the task's random state (initial states).
        camera: camera id (DrQ-v2: 0; 2 for quadruped).
        img_size: square frame size.
    """

    def __init__(self, domain: str, task: str, seed: int, camera: int = 0, img_size: int = 84):
        from dm_control import suite

        if (domain, task) not in suite.ALL_TASKS:
            known = sorted(f"{d}_{t}" for d, t in suite.ALL_TASKS)
            raise ConfigError(f"unknown DMC task {domain}_{task}; known: {known}")
        self._env = suite.load(domain, task, task_kwargs={"random": seed})
        spec = self._env.action_spec()
        self._low = spec.minimum.astype(np.float32)
        self._high = spec.maximum.astype(np.float32)
        self.action_dim = int(spec.shape[0])
        self.features_dim = int(
            sum(int(np.prod(v.shape)) for v in self._env.observation_spec().values())
        )
        self.camera, self.img_size = camera, img_size
        self._camera: Any = None  # dm_control Camera, made on first use

    @staticmethod
    def _flat(observation) -> np.ndarray:
        return np.concatenate([np.asarray(v, np.float32).ravel() for v in observation.values()])

    def reset(self) -> np.ndarray:
        ts = self._env.reset()
        return self._flat(ts.observation)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        a = np.clip(np.asarray(action, np.float32), -1.0, 1.0)
        a = self._low + (a + 1.0) * 0.5 * (self._high - self._low)
        ts = self._env.step(a)
        return self._flat(ts.observation), float(ts.reward or 0.0), False  # DMC has no success

    def render(self) -> np.ndarray:
        """``(3, H, W)`` uint8 from one reused camera, shadows/reflections/MSAA off."""
        return self.render_state(self.get_state())

    def get_state(self) -> np.ndarray:
        """``physics.get_state()``: qpos, qvel, act (float64)."""
        return np.asarray(self._env.physics.get_state(), np.float64).copy()

    def render_state(self, state: np.ndarray) -> np.ndarray:
        """The frame of ``state``, drawn from a private copy of the physics (the live one is
        not touched) after ``forward`` brings its positions up to date."""
        if self._camera is None:
            from dm_control.mujoco import Camera

            physics = self._env.physics
            physics.model.vis.quality.shadowsize = 0  # before the GL context exists
            physics.model.vis.quality.offsamples = 0
            self._physics = physics.copy(share_model=True)
            self._camera = Camera(self._physics, self.img_size, self.img_size, self.camera)
            self._state_shape = self._physics.get_state().shape
        state = np.asarray(state, np.float64)
        if state.shape != self._state_shape:
            raise ValueError(f"state has shape {state.shape}, this task's is {self._state_shape}")
        with self._physics.reset_context():  # forward() on exit
            self._physics.set_state(state)
        img = self._camera.render(render_flag_overrides={"shadow": False, "reflection": False})
        return np.ascontiguousarray(img.transpose(2, 0, 1))

    def get_rng_state(self) -> dict:
        """Plain types (checkpoints load with ``weights_only=True``)."""
        name, keys, pos, has_gauss, cached = self._env.task.random.get_state()
        return {"task_rng": [name, keys.tolist(), int(pos), int(has_gauss), float(cached)]}

    def set_rng_state(self, state: dict) -> None:
        if "task_rng" in state:
            name, keys, pos, has_gauss, cached = state["task_rng"]
            keys = np.asarray(keys, dtype=np.uint32)
            self._env.task.random.set_state((name, keys, pos, has_gauss, cached))

    def close(self) -> None:
        if self._camera is not None:
            self._camera._scene.free()  # noqa: SLF001 - dm_control has no public close
            self._camera = None
            self._physics.free()
        self._env.close()
