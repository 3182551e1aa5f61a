"""The envs: ``make_env`` builds a task's env through its suite (``rot/envs/suites.py``, each built
from its ``cfgs/suite/*.yaml``); the simulators are imported lazily, so ``import rot`` stays
light."""

from __future__ import annotations

from rot.envs.base import OBS_TYPES, Env, SuiteEnv, TimeStep
from rot.envs.suites import SUITES, Suite
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec, stack_frames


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
    from hydra.utils import instantiate

    target = suite_cfg.get("_target_")
    if target is None:
        raise ConfigError(
            f"suite {suite_cfg.get('name')!r} has no _target_ (its class, rot.envs.suites); "
            f"known suites: {sorted(SUITES)}"
        )
    try:
        suite = instantiate(suite_cfg, _convert_="all")
    except Exception as e:
        if isinstance(e.__cause__, ConfigError):
            raise e.__cause__ from None
        raise ConfigError(f"unknown suite class suite._target_={target!r}: {e}") from None
    if not isinstance(suite, Suite):
        raise ConfigError(f"suite._target_={target!r} is not a rot.envs.suites.Suite")
    return suite.make_env(task_cfg, obs_type, seed, record_pixels, variation_seed)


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
