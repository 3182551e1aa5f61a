"""gymnasium-robotics Fetch tasks (v4): a fixed goal per task, randomized start, scripted experts.

Features are ``observation`` concatenated with ``desired_goal`` (paper Appendix D). The goal is a
config value held across resets (the paper fixed it per task); the start is randomized: the block
by the env itself (Push, PickAndPlace), the gripper by ``start_jitter_steps`` random moves before
the episode begins (FetchReach's own start is always the same).
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from rot.envs.base import SuiteEnv
from rot.envs.render import FastRenderer, free_camera, mujoco_state, place_goal_site
from rot.errors import ConfigError

TASKS = ("FetchReach-v4", "FetchPush-v4", "FetchPickAndPlace-v4")


class FetchEnv(SuiteEnv):
    """One Fetch task.

    Args:
        env_id: ``FetchReach-v4``, ``FetchPush-v4`` or ``FetchPickAndPlace-v4``.
        seed: seeds the env's first reset (block position) and the start jitter.
        goal: the fixed goal ``(3,)``; None keeps the env's random goals.
        camera: free-camera settings ``{distance, azimuth, elevation, lookat}``.
        img_size: square frame size.
        start_jitter_steps: random gripper moves (not part of the episode) after each reset.
    """

    def __init__(
        self,
        env_id: str,
        seed: int,
        goal: list[float] | None,
        camera: dict,
        img_size: int = 84,
        start_jitter_steps: int = 0,
    ) -> None:
        import gymnasium as gym
        import gymnasium_robotics

        if env_id not in TASKS:
            raise ConfigError(f"unknown Fetch task {env_id!r}; known: {list(TASKS)}")
        gym.register_envs(gymnasium_robotics)
        self._env = gym.make(env_id, disable_env_checker=True)
        self._u: Any = cast(Any, self._env.unwrapped)  # MujocoRobotEnv: model, data, _sample_goal
        self.env_id = env_id
        self.goal = None if goal is None else np.asarray(goal, dtype=np.float64)
        if self.goal is not None:
            fixed = self.goal.copy()
            self._u._sample_goal = lambda: fixed.copy()  # the goal every reset gets
        self._seed: int | None = seed
        self._rng = np.random.default_rng(seed)
        self.start_jitter_steps = start_jitter_steps
        space: Any = self._env.observation_space  # a Dict space
        self.features_dim = int(space["observation"].shape[0] + space["desired_goal"].shape[0])
        self.action_dim = int(self._env.action_space.shape[0])  # type: ignore[index]
        self._renderer = FastRenderer(self._u.model, img_size, free_camera(camera))
        self._obs: dict | None = None

    def _features(self, obs: dict) -> np.ndarray:
        return np.concatenate([obs["observation"], obs["desired_goal"]]).astype(np.float32)

    def reset(self) -> np.ndarray:
        obs, _ = self._env.reset(seed=self._seed)
        self._seed = None  # later resets continue the env's own RNG
        place_goal_site(self._u)  # frames show this episode's goal
        for _ in range(self.start_jitter_steps):
            move = self._rng.uniform(-1.0, 1.0, self.action_dim).astype(np.float32)
            move[-1] = 0.0  # gripper fingers untouched
            obs, *_ = self._env.step(move)
        self._obs = obs
        return self._features(obs)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        obs, reward, _, _, info = self._env.step(np.clip(action, -1.0, 1.0).astype(np.float32))
        self._obs = obs
        return self._features(obs), float(reward), bool(info["is_success"])

    def render(self) -> np.ndarray:
        return self._renderer.render(self._u.data)

    def get_state(self) -> np.ndarray:
        return mujoco_state(self._u.data)

    def render_state(self, state: np.ndarray) -> np.ndarray:
        return self._renderer.render_state(state)

    def expert_action(self) -> np.ndarray:
        """Scripted controllers: reach; push from behind the block along the block-to-goal line;
        hover, descend, grasp, carry."""
        obs = self._obs
        if obs is None:
            raise RuntimeError("expert_action before reset")
        grip, goal = obs["observation"][:3], obs["desired_goal"]
        if self.env_id == "FetchReach-v4":
            return _move(grip, goal, gripper=0.0)
        block = obs["observation"][3:6]
        if self.env_id == "FetchPush-v4":
            return _push(grip, block, goal)
        return _pick_and_place(grip, block, goal, obs["observation"][9:11].sum())

    def get_rng_state(self) -> dict:
        return {
            "jitter_rng": self._rng.bit_generator.state,
            "env_rng": self._u.np_random.bit_generator.state,
            "first_seed": self._seed,
        }

    def set_rng_state(self, state: dict) -> None:
        if "jitter_rng" in state:
            self._rng.bit_generator.state = state["jitter_rng"]
            self._seed = state["first_seed"]
            if self._seed is None:
                self._u.np_random.bit_generator.state = state["env_rng"]

    def close(self) -> None:
        self._renderer.close()
        self._env.close()


def _move(grip: np.ndarray, target: np.ndarray, gripper: float, gain: float = 10.0) -> np.ndarray:
    """Position-control action toward ``target`` (actions move the gripper by up to 5 cm)."""
    delta = np.clip(gain * (target - grip), -1.0, 1.0)
    return np.append(delta, gripper).astype(np.float32)


def _push(grip: np.ndarray, block: np.ndarray, goal: np.ndarray) -> np.ndarray:
    if np.linalg.norm(goal[:2] - block[:2]) < 0.015:  # there: back off upward, do not overshoot
        return _move(grip, np.append(grip[:2], block[2] + 0.08), gripper=-1.0)
    direction = goal[:2] - block[:2]
    direction = direction / max(np.linalg.norm(direction), 1e-6)
    behind = block.copy()
    behind[:2] -= 0.06 * direction  # 6 cm behind the block's centre, on the far side from goal
    offset = grip[:2] - behind[:2]
    if np.linalg.norm(offset) > 0.02:  # get behind the block, from above
        target = np.append(behind[:2], block[2] + 0.08)
        if np.linalg.norm(offset) < 0.04:
            target[2] = block[2]
        return _move(grip, target, gripper=-1.0)
    if grip[2] > block[2] + 0.015:  # descend behind it
        return _move(grip, np.append(behind[:2], block[2]), gripper=-1.0)
    target = np.append(goal[:2] - 0.05 * direction, block[2])  # block centre ends on the goal
    return _move(grip, target, gripper=-1.0, gain=6.0)


def _pick_and_place(grip, block, goal, finger_width) -> np.ndarray:
    above = block + np.array([0.0, 0.0, 0.06])
    xy_far = np.linalg.norm(grip[:2] - block[:2]) > 0.01
    holding = np.linalg.norm(grip - block) < 0.02 and finger_width < 0.06
    if not holding:
        if xy_far and grip[2] < above[2] - 0.01 and np.linalg.norm(grip - block) > 0.02:
            return _move(grip, np.append(grip[:2], above[2]), gripper=1.0)  # up, fingers open
        if xy_far:
            return _move(grip, above, gripper=1.0)  # hover above the block
        if grip[2] > block[2] + 0.01:
            return _move(grip, block, gripper=1.0)  # descend, fingers open
        return np.array([0.0, 0.0, 0.0, -1.0], np.float32)  # close on it
    return _move(grip, goal, gripper=-1.0)  # carry, fingers closed
