"""Every config key's range, checked in one place when a run starts.

:func:`check_config` reads the keys of :data:`RULES` that the config has (each script composes a
subset) and raises one :class:`~rot.errors.ConfigError` naming the key, the value and what it must
be: ``num_demos must be an integer >= 1, got 0``. The entry points that take a config
(:class:`rot.training.trainer.Trainer`, :func:`rot.training.bc.pretrain_bc`,
:func:`rot.data.collect.collect_demos`,
:func:`rot.training.eval_checkpoint.evaluate_checkpoint`) call it first, so a bad value fails
before an env
is built, never thousands of steps in. A component with a settings class (the agent:
``rot/agents/settings.py``; the BC term: ``rot/agents/regularizers.py``) checks its own keys, by
the same rules and in the same words; any
other key with a range gets one line here.
"""

from __future__ import annotations

import re

from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf

from rot.envs.base import OBS_TYPES
from rot.errors import ConfigError
from rot.settings import (
    Number,
    OneOf,
    Pattern,
    Rule,
    integer,
)

_ABSENT = object()
_DEVICE = re.compile(r"^(auto|cpu|mps|cuda(:\d+)?)$")

RULES: dict[str, Rule] = {
    # every script (cfgs/common.yaml, eval.yaml, collect_demos.yaml)
    "seed": integer(),
    "device": Pattern(_DEVICE, "auto, cpu, cuda, cuda:<index> or mps"),
    "obs_type": OneOf(OBS_TYPES),
    "num_demos": integer(1),
    "num_eval_episodes": integer(1),
    "final_eval_episodes": integer(1, nullable=True),
    "eval_seed_offset": integer(),
    "eval_variation_seed": integer(nullable=True),
    "batch_size": integer(1),
    # phase 1 (cfgs/pretrain_bc.yaml)
    "bc_steps": integer(1),
    "eval_every_steps": integer(1),
    "log_every_steps": integer(1),
    # phase 2 (cfgs/train_rot.yaml)
    "num_train_frames": integer(1),
    "num_seed_frames": integer(0),
    "critic_warmup_frames": integer(0),
    "agent_update_every_steps": integer(1),
    "update_repeat": integer(1),
    "expert_batch_size": integer(1),
    "eval_every_frames": integer(1),
    "dense_eval_every_frames": integer(0),
    "dense_eval_frames": integer(0),
    "early_stop_threshold": Number(nullable=True),
    "early_stop_metric": Pattern(re.compile(r"^eval/\w+$"), "an eval metric, eval/<name>"),
    "early_stop_evals": integer(1),
    "save_every_frames": integer(1),
    "log_every_frames": integer(1),
    "trace_updates": integer(0),
    "replay_buffer_size": integer(1),
    "nstep": integer(1),
    "discount": Number(low=0.0, high=1.0, open_low=True),
    "resume": OneOf((True, False, "auto")),
    # the agent's, the BC term's, the rewarder's and the discount schedule's keys: their settings
    # classes check them (rot/agents/settings.py, rot/agents/regularizers.py, rot/rewarders/*.py,
    # rot/training/discount_schedules.py)
    # expert demos (cfgs/collect_demos.yaml)
    "max_attempts": integer(1),
    "min_return": Number(nullable=True),
}


def _check_settings(cfg: DictConfig, key: str) -> None:
    """The component at ``cfg.<key>`` checks its keys itself: its ``_target_`` class's
    ``settings_class`` (a :class:`rot.settings.Settings`) is made from them."""
    node = OmegaConf.select(cfg, key, default=None)
    if node is None or "_target_" not in node:
        return
    try:
        settings_class = getattr(get_class(node._target_), "settings_class", None)
    except Exception as e:
        raise ConfigError(f"{key}._target_={node._target_!r} cannot be imported: {e}") from e
    if settings_class is not None:
        container = OmegaConf.to_container(node, resolve=True)
        assert isinstance(container, dict)
        values = {str(k): v for k, v in container.items() if k != "_target_"}
        settings_class.of(**values)


def check_config(cfg: DictConfig, nullable: tuple[str, ...] = ()) -> None:
    """Raise :class:`ConfigError` on the first key of ``cfg`` outside its rule in :data:`RULES`,
    or on keys that do not fit together. Keys the config does not have are skipped; the keys in
    ``nullable`` may also be null (a script's own default, e.g. ``eval.py``'s ``seed``)."""
    for key, rule in RULES.items():
        value = OmegaConf.select(cfg, key, default=_ABSENT)
        if value is _ABSENT or (
            value is None and (key in nullable or getattr(rule, "nullable", False))
        ):
            continue
        problem = rule.problem(value)
        if problem is not None:
            raise ConfigError(f"{key} must be {problem}, got {value!r}")
    _check_settings(cfg, "suite")
    _check_settings(cfg, "agent")
    _check_settings(cfg, "regularizer")
    _check_settings(cfg, "rewarder")
    _check_settings(cfg, "discount_schedule")
    warmup = OmegaConf.select(cfg, "critic_warmup_frames", default=None)
    seed_frames = OmegaConf.select(cfg, "num_seed_frames", default=None)
    if warmup is not None and seed_frames is not None and warmup > seed_frames:
        raise ConfigError(
            f"critic_warmup_frames must be <= num_seed_frames={seed_frames}, got {warmup}"
        )
