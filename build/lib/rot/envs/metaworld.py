"""Meta-World v3 tasks (scripted experts, 39-dim state, corner cameras)."""

from __future__ import annotations

import functools

import numpy as np

from rot.envs.base import SuiteEnv
from rot.envs.render import FastRenderer, mujoco_state
from rot.errors import ConfigError


@functools.lru_cache(maxsize=64)
def variations(env_name: str, variation_seed: int) -> tuple:
    """The 50 variations of ``metaworld.MT1(env_name, seed=variation_seed)``, made once per
    process: MT1 resets a fresh env 50 times to draw them (about 1.6 s, most of an env's
    construction). They are pure data (pickled goal vectors), and MT1 restores numpy's global RNG
    after drawing them, so a cached set changes nothing but the time."""
    import metaworld

    return tuple(metaworld.MT1(env_name, seed=variation_seed).train_tasks)


class MetaWorldEnv(SuiteEnv):
    """One Meta-World v3 task; each reset draws one of the task's 50 variations (as MT1 does).

    Args:
        env_name: Meta-World id, e.g. ``drawer-close-v3``.
        seed: the sequence in which resets draw variations.
        variation_seed: fixes the set of 50 variations (``metaworld.MT1(env_name, seed=...)``).
        camera: camera name; the ``corner*`` cameras render upside down and are rotated here.
        img_size: square frame size.
    """

    def __init__(
        self,
        env_name: str,
        seed: int,
        variation_seed: int | None = None,
        camera: str = "corner",
        img_size: int = 84,
    ):
        try:
            import metaworld
        except ImportError as e:  # pragma: no cover - dependency of the package
            raise ImportError("suite=metaworld needs the 'metaworld' package") from e
        if env_name not in metaworld.ALL_V3_ENVIRONMENTS:
            raise ConfigError(
                f"unknown Meta-World env {env_name!r}; "
                f"known: {sorted(metaworld.ALL_V3_ENVIRONMENTS)}"
            )
        variation_seed = seed if variation_seed is None else variation_seed
        self._env = metaworld.ALL_V3_ENVIRONMENTS[env_name]()
        self._env.seed(seed)
        self._tasks = variations(env_name, variation_seed)
        self._rng = np.random.default_rng(seed)
        self.env_name = env_name
        self.features_dim = int(self._env.observation_space.shape[0])  # type: ignore[index]
        self.action_dim = int(self._env.action_space.shape[0])  # type: ignore[index]
        self._renderer = FastRenderer(
            self._env.model, img_size, camera, rotate_180=camera.startswith("corner")
        )
        self.task_index = -1

    def reset(self) -> np.ndarray:
        self.task_index = int(self._rng.integers(len(self._tasks)))
        self._env.set_task(self._tasks[self.task_index])
        obs, _ = self._env.reset()
        self._obs = obs
        return obs.astype(np.float32)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        obs, reward, _, _, info = self._env.step(np.clip(action, -1.0, 1.0))
        self._obs = obs
        return obs.astype(np.float32), float(reward), bool(info["success"])

    def expert_action(self) -> np.ndarray:
        """The scripted expert's action for the current state."""
        if not hasattr(self, "_policy"):
            from metaworld.policies import ENV_POLICY_MAP

            self._policy = ENV_POLICY_MAP[self.env_name]()  # type: ignore[abstract]
        return np.clip(self._policy.get_action(self._obs), -1.0, 1.0).astype(np.float32)

    def render(self) -> np.ndarray:
        return self._renderer.render(self._env.data)

    def get_state(self) -> np.ndarray:
        return mujoco_state(self._env.data)

    def render_state(self, state: np.ndarray) -> np.ndarray:
        return self._renderer.render_state(state)

    def get_rng_state(self) -> dict:
        return {"task_rng": self._rng.bit_generator.state}

    def set_rng_state(self, state: dict) -> None:
        if "task_rng" in state:
            self._rng.bit_generator.state = state["task_rng"]

    def close(self) -> None:
        self._renderer.close()
        self._env.close()
