"""Any registered Gymnasium environment as a task (``suite=gymnasium task.env_id=<id>``; an env
that no installed package registers: ``task.env_id=<module>:<id>``, which imports ``module``
first, as ``gymnasium.make`` does).

Features: a flat ``Box`` observation as it is; a ``Dict`` one flattened, by default as
gymnasium-robotics goal envs need: ``observation`` then ``desired_goal`` where the observation holds
the achieved goal (Fetch, PointMaze), ``observation``, ``achieved_goal``, ``desired_goal`` where it
does not (AntMaze, whose observation leaves out the ant's position; checked on resets of two fixed
seeds, :data:`FLATTEN_SEEDS`), and otherwise every key in sorted order; a task may name the keys
(``task.obs_keys``). Actions: the agent's ``[-1, 1]`` mapped affinely onto the env's ``Box`` bounds.
Success: ``info["is_success"]``, else ``info["success"]``; an env with neither reports no success
(its return is what a run is judged by: ``suite.has_success=false``). Pixels, for MuJoCo envs: the
frame of the simulator state through :class:`~rot.envs.render.FastRenderer`, so demos record states
and are re-rendered as the other suites' are; the camera is a named camera, an id or a free camera
(``{distance, azimuth, elevation, lookat}``). Other envs that render ``rgb_array`` frames (classic
control, Box2D: their rendering needs pygame) are made with ``render_mode="rgb_array"``, their
frames resized to the suite's size (OpenCV's area filter); they have no simulator state, so their
demos record the frames (``record_pixels=true``) for pixel runs. Fetch's goal is drawn (its
``target0`` site, placed at each reset as its own ``render()`` does). An env that terminates (Hopper
falling), or truncates before the episode's frames are up, holds its last observation with reward 0
until they are (an absorbing state: every episode has the same length, as in DMC and Meta-World);
gymnasium's MuJoCo locomotion tasks also take ``terminate_when_unhealthy=false``
(``task.make_kwargs``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rot.envs.base import SuiteEnv
from rot.envs.gymnasium_experts import scripted_expert
from rot.envs.render import FastRenderer, free_camera, mujoco_state, place_goal_site
from rot.errors import ConfigError

GOAL_KEYS = ("observation", "desired_goal")
FLATTEN_SEEDS = (0, 1)
"""The resets whose observations tell whether a goal env's observation holds its achieved goal
(the same for every env of a task, whatever its seed)."""
ACHIEVED = "achieved_goal"


def holds(observation: np.ndarray, part: np.ndarray) -> bool:
    """Whether ``part`` ``(k,)`` is a contiguous slice of ``observation`` ``(m,)``, bit for bit (a
    goal env's achieved goal copied into its observation)."""
    o, p = np.asarray(observation).ravel(), np.asarray(part).ravel()
    return any(np.array_equal(o[i : i + len(p)], p) for i in range(len(o) - len(p) + 1))


def one_line(space: Any) -> str:
    """A gymnasium space on one line (numpy wraps the bounds of a wide ``Box`` over several)."""
    return " ".join(str(space).split())


def make_gymnasium(env_id: str, **kwargs: Any):
    """``gymnasium.make(env_id)`` with gymnasium-robotics' envs registered (when installed); an
    unknown id is a :class:`ConfigError` naming it."""
    import gymnasium as gym

    try:
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
    except ImportError:  # pragma: no cover - gymnasium-robotics is a dependency here
        pass
    try:
        return gym.make(env_id, disable_env_checker=True, **kwargs)
    except (gym.error.Error, ModuleNotFoundError) as e:  # the latter: ``module:id``'s module
        raise ConfigError(f"task.env_id={env_id!r}: {e}") from None
    except TypeError as e:  # a keyword the env's constructor does not take
        raise ConfigError(f"task.make_kwargs={kwargs} for {env_id}: {e}") from None


def episode_steps(env_id: str, **make_kwargs: Any) -> int | None:
    """The ``max_episode_steps`` of the env as ``make_kwargs`` make it (its spec's, or theirs;
    None: neither sets one)."""
    env = make_gymnasium(env_id, **make_kwargs)  # registers, and checks the id
    try:
        return env.spec.max_episode_steps if env.spec is not None else None
    finally:
        env.close()


def flatten_keys(space, obs_keys: list[str] | None, starts: list | None = None) -> list[str] | None:
    """The ``Dict`` keys whose values make the features, in order (None: a ``Box``);
    ``starts``, observations of the env, tell whether a goal env's ``observation`` holds its
    achieved goal: it does where every one of them holds it (module docstring)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        if obs_keys:
            raise ConfigError(f"task.obs_keys={obs_keys} given, but the observations are a Box")
        return None
    if not isinstance(space, spaces.Dict):
        raise ConfigError(f"observations of type {type(space).__name__}: a Box or a Dict of Boxes")
    keys = list(obs_keys) if obs_keys else (
        list(GOAL_KEYS) if set(GOAL_KEYS) <= set(space.spaces) else sorted(space.spaces)
    )  # fmt: skip
    if (
        not obs_keys
        and keys == list(GOAL_KEYS)
        and ACHIEVED in space.spaces
        and starts
        and not all(holds(o["observation"], o[ACHIEVED]) for o in starts)
    ):
        keys = ["observation", ACHIEVED, "desired_goal"]
    missing = [k for k in keys if k not in space.spaces]
    if missing:
        raise ConfigError(
            f"task.obs_keys: {missing} not in the observations {sorted(space.spaces)}"
        )
    for k in keys:
        if not isinstance(space.spaces[k], spaces.Box):
            raise ConfigError(f"observation {k!r} is a {type(space.spaces[k]).__name__}, not a Box")
    return keys


class GymnasiumEnv(SuiteEnv):
    """One registered Gymnasium env.

    Args:
        env_id: its id (``Hopper-v5``, ``PointMaze_UMaze-v3``, ...).
        seed: seeds the env's first reset; later resets continue its own RNG.
        img_size: square frame size.
        camera: a MuJoCo camera name or id, or a free camera dict; None: MuJoCo's default free
            camera (-1, fixed on the model's centre; not gymnasium's ``default_camera_config``).
        obs_keys: a ``Dict`` observation's keys to concatenate (None: module docstring).
        make_kwargs: passed to ``gymnasium.make``.
    """

    def __init__(
        self,
        env_id: str,
        seed: int,
        img_size: int = 84,
        camera: str | int | dict | None = None,
        obs_keys: list[str] | None = None,
        make_kwargs: dict | None = None,
    ) -> None:
        from gymnasium import spaces

        self._env = make_gymnasium(env_id, **(make_kwargs or {}))
        self.env_id = env_id
        self._u: Any = self._env.unwrapped
        action_space = self._env.action_space
        if not isinstance(action_space, spaces.Box) or len(action_space.shape) != 1:
            raise ConfigError(f"{env_id}: actions must be a flat Box, got {one_line(action_space)}")
        self._low = np.asarray(action_space.low, np.float64)
        self._high = np.asarray(action_space.high, np.float64)
        if not (np.all(np.isfinite(self._low)) and np.all(np.isfinite(self._high))):
            raise ConfigError(
                f"{env_id}: the action bounds must be finite, got {one_line(action_space)}"
            )
        self._seed: int | None = seed % 2**64  # negative: a 64-bit seed as int64 (Minari's)
        space = self._env.observation_space
        starts = None
        if not obs_keys and isinstance(space, spaces.Dict) and ACHIEVED in space.spaces:
            # resets of fixed seeds, so that every env of the task flattens alike (the first
            # reset of self._seed reseeds the env, and the RNGs inside it)
            starts = [self._env.reset(seed=s)[0] for s in FLATTEN_SEEDS]
        self._keys = flatten_keys(space, obs_keys, starts)
        self.action_dim = int(action_space.shape[0])
        self.features_dim = int(self._features(self._env.observation_space.sample()).shape[0])
        self._renderer = None
        self._img_size = img_size
        self._rgb_array = False  # frames from the env's own render(): not a MuJoCo env
        if hasattr(self._u, "model") and hasattr(self._u, "data"):  # a MuJoCo env
            view = -1 if camera is None else camera
            view = free_camera(view) if isinstance(view, dict) else view
            self._renderer = FastRenderer(self._u.model, img_size, view)
        elif "rgb_array" in self._env.metadata.get("render_modes", []):
            self._env.close()
            self._env = make_gymnasium(env_id, render_mode="rgb_array", **(make_kwargs or {}))
            self._u = self._env.unwrapped
            self._rgb_array = True
        self._expert = scripted_expert(env_id, self._u)  # None: no scripted expert
        self._last: np.ndarray | None = None  # the features an absorbing state repeats
        self._obs: Any = None  # the env's last observation (the scripted expert reads it)
        self._done = False
        self._ended_success = False  # the absorbing state's success (a goal reached stays so)
        self._reports_success = False  # a step's info has had is_success or success

    def _features(self, obs) -> np.ndarray:
        if self._keys is None:
            return np.asarray(obs, np.float32).ravel()
        return np.concatenate([np.asarray(obs[k], np.float32).ravel() for k in self._keys])

    def action(self, action: np.ndarray) -> np.ndarray:
        """``[-1, 1]`` -> the env's bounds, ``(A,)`` in the action space's dtype."""
        return env_action(action, self._low, self._high).astype(self._env.action_space.dtype)

    def reset(self) -> np.ndarray:
        obs, _ = self._env.reset(seed=self._seed)
        self._seed = None
        if self._renderer is not None:
            place_goal_site(self._u)
        self._done = False
        self._ended_success = False
        self._obs = obs
        self._last = self._features(obs)
        return self._last

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        if self._done:  # absorbing: the last observation, no reward, the success it ended with
            assert self._last is not None
            return self._last, 0.0, self._ended_success
        obs, reward, terminated, truncated, info = self._env.step(self.action(action))
        self._done = bool(terminated or truncated)  # the env's own end: no step after it
        self._obs = obs
        self._last = self._features(obs)
        self._reports_success = self._reports_success or "is_success" in info or "success" in info
        success = bool(info.get("is_success", info.get("success", False)))
        self._ended_success = success
        return self._last, float(reward), success

    @property
    def reports_success(self) -> bool:
        return self._reports_success

    def expert_action(self) -> np.ndarray:
        """A scripted expert where the env family has one (``rot/envs/gymnasium_experts.py``:
        gymnasium-robotics' point mazes, gymnasium's Reacher). Others: train an expert
        (``scripts/train_expert.py``)."""
        if self._expert is None:
            raise NotImplementedError(
                f"{self.env_id} has no scripted expert: train one (scripts/train_expert.py)"
            )
        if self._obs is None:
            raise RuntimeError("expert_action before reset")
        return unit_action(self._expert(self._obs), self._low, self._high)

    @property
    def has_state(self) -> bool:
        """Whether :meth:`get_state` records a simulator state (MuJoCo envs)."""
        return self._renderer is not None

    def _need_renderer(self) -> FastRenderer:
        if self._renderer is None:
            raise ConfigError(
                f"{self.env_id} is not a MuJoCo env: it has no simulator state to record or "
                "render (its demos record frames instead: record_pixels=true)"
            )
        return self._renderer

    def render(self) -> np.ndarray:
        if self._rgb_array:
            return self._env_frame()
        if self._renderer is None:
            raise ConfigError(
                f"{self.env_id} renders no rgb_array frames (not MuJoCo, and its render modes are "
                f"{self._env.metadata.get('render_modes', [])}): use obs_type=features"
            )
        return self._renderer.render(self._u.data)

    def _env_frame(self) -> np.ndarray:
        """The env's own ``rgb_array`` frame at the suite's size, ``(3, H, W)`` uint8."""
        import cv2
        from gymnasium.error import DependencyNotInstalled

        try:
            frame = np.asarray(self._env.render())
        except DependencyNotInstalled as e:
            raise ConfigError(f"{self.env_id} cannot render: {e}") from None
        if frame.ndim != 3 or frame.shape[-1] != 3:
            raise ConfigError(
                f"{self.env_id} rendered a frame of shape {frame.shape}, not (H, W, 3)"
            )
        size = (self._img_size, self._img_size)
        frame = cv2.resize(frame.astype(np.uint8), size, interpolation=cv2.INTER_AREA)
        return np.ascontiguousarray(frame.transpose(2, 0, 1))

    def get_state(self) -> np.ndarray:
        self._need_renderer()
        return mujoco_state(self._u.data)

    def render_state(self, state: np.ndarray) -> np.ndarray:
        return self._need_renderer().render_state(state)

    def _inner_envs(self) -> dict[str, Any]:
        """The envs inside the env, by attribute (AntMaze's ``ant_env``, PointMaze's
        ``point_env``): each has an RNG of its own, which a reset with no seed (every one after
        the first) continues."""
        import gymnasium as gym

        return {k: v for k, v in sorted(vars(self._u).items()) if isinstance(v, gym.Env)}

    def get_rng_state(self) -> dict:
        inner = {k: e.np_random.bit_generator.state for k, e in self._inner_envs().items()}
        return {"env_rng": self._u.np_random.bit_generator.state, "inner_rngs": inner,
                "first_seed": self._seed}  # fmt: skip

    def set_rng_state(self, state: dict) -> None:
        if "env_rng" in state:
            self._seed = state["first_seed"]
            if self._seed is None:
                self._u.np_random.bit_generator.state = state["env_rng"]
                envs = self._inner_envs()
                for k, rng in state.get("inner_rngs", {}).items():  # none in older checkpoints
                    envs[k].np_random.bit_generator.state = rng

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self._env.close()


def env_action(unit: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The agent's ``[-1, 1]`` (clipped) -> the env's bounds ``[low, high]``, float64, ``(..., A)``:
    ``centre + u * half``, so that symmetric unit bounds map every action to itself bit for bit
    (:func:`unit_action` is the inverse; on other bounds a float32 round trip is within one ulp)."""
    u = np.clip(np.asarray(unit, np.float64), -1.0, 1.0)
    low, high = np.asarray(low, np.float64), np.asarray(high, np.float64)
    return (high + low) / 2 + u * ((high - low) / 2)


def unit_action(action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Env actions ``(..., A)`` -> the agent's ``[-1, 1]``, float32 (an action out of the bounds
    is clipped, as :func:`env_action` clips)."""
    a = np.asarray(action, np.float64)
    low, high = np.asarray(low, np.float64), np.asarray(high, np.float64)
    return np.clip((a - (high + low) / 2) / ((high - low) / 2), -1.0, 1.0).astype(np.float32)
