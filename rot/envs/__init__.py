"""Environment factories, one per suite, imported lazily so ``import rot`` stays light."""

from __future__ import annotations

from collections.abc import Callable

from rot.envs.base import OBS_TYPES, Env, SuiteEnv, TimeStep
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec, stack_frames


def _make_metaworld(task_cfg, seed: int, variation_seed: int, img_size: int) -> SuiteEnv:
    from rot.envs.metaworld import MetaWorldEnv

    return MetaWorldEnv(
        task_cfg.env_name,
        seed=seed,
        variation_seed=variation_seed,
        camera=task_cfg.camera,
        img_size=img_size,
    )


def _make_dmc(task_cfg, seed: int, variation_seed: int, img_size: int) -> SuiteEnv:
    from rot.envs.dmc import DMCEnv

    return DMCEnv(
        task_cfg.domain, task_cfg.task, seed=seed, camera=task_cfg.camera, img_size=img_size
    )


def _make_fetch(task_cfg, seed: int, variation_seed: int, img_size: int) -> SuiteEnv:
    from rot.envs.fetch import FetchEnv

    return FetchEnv(
        task_cfg.env_id,
        seed=seed,
        goal=None if task_cfg.goal is None else list(task_cfg.goal),
        camera=dict(task_cfg.camera),
        img_size=img_size,
        start_jitter_steps=task_cfg.start_jitter_steps,
    )


def _make_particle(task_cfg, seed: int, variation_seed: int, img_size: int) -> SuiteEnv:
    from rot.envs.particle import ParticleEnv

    return ParticleEnv(
        seed=seed,
        start=tuple(task_cfg.start),
        goal=tuple(task_cfg.goal),
        start_noise=task_cfg.start_noise,
        obstacle=tuple(task_cfg.obstacle),
        step_size=task_cfg.step_size,
        goal_radius=task_cfg.goal_radius,
        img_size=img_size,
    )


SUITES: dict[str, Callable[..., SuiteEnv]] = {
    "metaworld": _make_metaworld,
    "dmc": _make_dmc,
    "fetch": _make_fetch,
    "particle": _make_particle,
}


def make_env(
    suite_cfg,
    task_cfg,
    obs_type: str,
    seed: int,
    record_pixels: bool = False,
    variation_seed: int | None = None,
) -> Env:
    """Build the environment for ``suite``/``task`` from their configs.

    Args:
        suite_cfg: ``cfg.suite`` (name, action_repeat, frame_stack, img_size).
        task_cfg: ``cfg.task`` (name, suite, env_name, episode_frames, camera, ...).
        obs_type: ``features`` or ``pixels``.
        seed: environment seed (episode randomness, e.g. which variation each reset draws).
        variation_seed: fixes the set of task variations (Meta-World's 50); default ``seed``.
        record_pixels: render frames even for ``features`` (demo collection, videos).
    """
    if suite_cfg.name not in SUITES:
        raise ConfigError(f"unknown suite {suite_cfg.name!r}; known: {sorted(SUITES)}")
    if task_cfg.suite != suite_cfg.name:
        raise ConfigError(
            f"task {task_cfg.name!r} belongs to suite {task_cfg.suite!r}, not {suite_cfg.name!r}: "
            f"pass suite={task_cfg.suite} task={task_cfg.name}"
        )
    if obs_type not in OBS_TYPES:
        raise ConfigError(f"obs_type must be one of {OBS_TYPES}, got {obs_type!r}")
    if variation_seed is None:
        variation_seed = seed
    suite_env = SUITES[suite_cfg.name](task_cfg, seed, variation_seed, suite_cfg.img_size)
    return Env(
        suite_env,
        obs_type=obs_type,
        action_repeat=suite_cfg.action_repeat,
        episode_frames=task_cfg.episode_frames,
        frame_stack=suite_cfg.frame_stack,
        record_pixels=record_pixels,
        img_size=suite_cfg.img_size,
    )


__all__ = [
    "Env",
    "ObsSpec",
    "SuiteEnv",
    "TimeStep",
    "OBS_TYPES",
    "make_env",
    "stack_frames",
    "SUITES",
]
