"""The suites: each a class built from ``cfgs/suite/<name>.yaml`` (its ``_target_``), holding the
suite's settings and making its envs.

A suite's settings (:class:`SuiteSettings`: action repeat, frame stack, frame size, the success
conventions, the OT scale's ``c``) are one typed field each; each YAML fills them for its suite.
:meth:`Suite.make_env` builds the raw task from a task config (``cfgs/task/*.yaml``: its keys are
the suite's own, an env id, a camera, ...) and wraps it in the generic :class:`~rot.envs.base.Env`
(action repeat, time limit, frame stacking). The simulators are imported when an env is made, so
``import rot`` stays light. A new suite is a :class:`~rot.envs.base.SuiteEnv`, a :class:`Suite`
subclass here and its YAML (``docs/extending.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from omegaconf import MISSING

from rot.envs.base import OBS_TYPES, Env, SuiteEnv
from rot.errors import ConfigError
from rot.settings import OneOf, Settings, integer, positive, setting

_BOOL = OneOf((True, False))


@dataclass
class SuiteSettings(Settings):
    """What every suite sets (paper Appendix D: action repeat 2, 84x84 frames, 3 stacked)."""

    name: str = setting("", "the suite's name: the demos', weights' and tasks' folder")
    action_repeat: int = setting(2, "physics steps per agent step (rewards summed)", integer(1))
    frame_stack: int = setting(3, "frames stacked along channels for pixels", integer(1))
    img_size: int = setting(84, "the rendered frame's height and width", integer(1))
    strict_success_steps: int = setting(
        10, "strict success: success on more than this many agent steps (the 2022 code)", integer(0)
    )
    success_at_end: bool = setting(
        False, "an episode succeeds at its last step (Fetch), not at any step", _BOOL
    )
    has_success: bool = setting(
        True, "the suite reports success (DMC does not: demos are kept by return)", _BOOL
    )
    ot_scale_factor: float = setting(
        10.0, "c of the OT reward's scale rules: 'nothing happened' scores -c", positive()
    )

    prefix: ClassVar[str] = "suite"


class Suite:
    """A suite: its settings, and the envs of its tasks.

    Args:
        settings: :class:`SuiteSettings`, default: the defaults; overrides: settings by name (what
            ``_target_`` passes from ``cfgs/suite/<name>.yaml``).
    """

    name: ClassVar[str] = ""  # the suite's settings must carry this name
    settings_class = SuiteSettings

    def __init__(self, settings: SuiteSettings | None = None, **overrides: Any) -> None:
        self.settings = SuiteSettings.of(settings, **overrides)  # checked once, there
        if self.settings.name != self.name:
            raise ConfigError(
                f"suite.name must be {self.name!r} for {type(self).__name__}, "
                f"got {self.settings.name!r}"
            )

    def suite_env(self, task_cfg, seed: int, variation_seed: int) -> SuiteEnv:
        """The raw task of ``task_cfg`` (the task's own keys) at ``seed``."""
        raise NotImplementedError

    def episode_frames(self, task_cfg) -> int:
        """Physics steps per episode: the task's ``episode_frames``."""
        return int(task_cfg.episode_frames)

    def make_env(
        self,
        task_cfg,
        obs_type: str,
        seed: int,
        record_pixels: bool = False,
        variation_seed: int | None = None,
    ) -> Env:
        """The task's env: the raw task wrapped in action repeat, the task's time limit
        (``task_cfg.episode_frames``) and frame stacking."""
        s = self.settings
        if task_cfg.suite != s.name:
            raise ConfigError(
                f"task {task_cfg.name!r} belongs to suite {task_cfg.suite!r}, not {s.name!r}: "
                f"pass suite={task_cfg.suite} task={task_cfg.name}"
            )
        if obs_type not in OBS_TYPES:
            raise ConfigError(f"obs_type must be one of {OBS_TYPES}, got {obs_type!r}")
        suite_env = self.suite_env(
            task_cfg, seed, seed if variation_seed is None else variation_seed
        )
        return Env(
            suite_env,
            obs_type=obs_type,
            action_repeat=s.action_repeat,
            episode_frames=self.episode_frames(task_cfg),
            frame_stack=s.frame_stack,
            record_pixels=record_pixels,
            img_size=s.img_size,
        )


class MetaWorld(Suite):
    """Meta-World v3 (``rot/envs/metaworld.py``): a task's ``env_name`` and ``camera``; its 50
    variations drawn by ``variation_seed``."""

    name = "metaworld"

    def suite_env(self, task_cfg, seed, variation_seed):
        from rot.envs.metaworld import MetaWorldEnv

        return MetaWorldEnv(
            task_cfg.env_name,
            seed=seed,
            variation_seed=variation_seed,
            camera=task_cfg.camera,
            img_size=self.settings.img_size,
        )


class DMC(Suite):
    """DeepMind Control (``rot/envs/dmc.py``): a task's ``domain``, ``task`` and ``camera``."""

    name = "dmc"

    def suite_env(self, task_cfg, seed, variation_seed):
        from rot.envs.dmc import DMCEnv

        return DMCEnv(
            task_cfg.domain,
            task_cfg.task,
            seed=seed,
            camera=task_cfg.camera,
            img_size=self.settings.img_size,
        )


class Fetch(Suite):
    """gymnasium-robotics Fetch (``rot/envs/fetch.py``): a task's ``env_id``, fixed ``goal``,
    ``camera`` and ``start_jitter_steps``."""

    name = "fetch"

    def suite_env(self, task_cfg, seed, variation_seed):
        from rot.envs.fetch import FetchEnv

        return FetchEnv(
            task_cfg.env_id,
            seed=seed,
            goal=None if task_cfg.goal is None else list(task_cfg.goal),
            camera=dict(task_cfg.camera),
            img_size=self.settings.img_size,
            start_jitter_steps=task_cfg.start_jitter_steps,
        )


class Particle(Suite):
    """The paper's 2D toy task (``rot/envs/particle.py``): a task's start, goal, obstacle, step
    size and goal radius."""

    name = "particle"

    def suite_env(self, task_cfg, seed, variation_seed):
        from rot.envs.particle import ParticleEnv

        return ParticleEnv(
            seed=seed,
            start=tuple(task_cfg.start),
            goal=tuple(task_cfg.goal),
            start_noise=task_cfg.start_noise,
            obstacle=tuple(task_cfg.obstacle),
            step_size=task_cfg.step_size,
            goal_radius=task_cfg.goal_radius,
            img_size=self.settings.img_size,
        )


class Gymnasium(Suite):
    """Any registered Gymnasium env (``rot/envs/gymnasium_suite.py``): a task's ``env_id``,
    optional ``camera``, ``obs_keys`` and ``make_kwargs``; the episode length is the task's
    ``episode_frames`` or, when null, the env spec's ``max_episode_steps``."""

    name = "gymnasium"

    def suite_env(self, task_cfg, seed, variation_seed):
        from rot.envs.gymnasium_suite import GymnasiumEnv

        camera = task_cfg.get("camera")
        keys = task_cfg.get("obs_keys")
        return GymnasiumEnv(
            task_cfg.env_id,
            seed=seed,
            img_size=self.settings.img_size,
            camera=dict(camera) if hasattr(camera, "items") else camera,
            obs_keys=None if keys is None else list(keys),
            make_kwargs=dict(task_cfg.get("make_kwargs") or {}),
        )

    def episode_frames(self, task_cfg) -> int:
        from rot.envs.gymnasium_suite import episode_steps

        limit = episode_steps(task_cfg.env_id, **dict(task_cfg.get("make_kwargs") or {}))
        frames = task_cfg.get("episode_frames")
        if frames is None:
            frames = limit
        if frames is None:
            raise ConfigError(
                f"task.env_id={task_cfg.env_id}: its spec sets no max_episode_steps; "
                "set task.episode_frames"
            )
        if limit is not None and frames > limit:
            raise ConfigError(
                f"task.episode_frames must be <= the env's max_episode_steps={limit} (its time "
                f"limit ends the episode first), got {frames}"
            )
        return int(frames)


@dataclass
class SuiteNode(SuiteSettings):
    """The Hydra schema of ``cfgs/suite/*.yaml``: the settings and the suite class (each YAML
    names its own)."""

    _target_: str = MISSING


SUITES = {cls.name: cls for cls in (MetaWorld, DMC, Fetch, Particle, Gymnasium)}
"""The shipped suites by name (what ``suite=`` picks is the YAML; this is for messages)."""
