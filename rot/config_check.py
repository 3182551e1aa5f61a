"""Every config key's range, checked in one place when a run starts.

:func:`check_config` reads the keys of :data:`RULES` that the config has (each script composes a
subset) and raises one :class:`~rot.errors.ConfigError` naming the key, the value and what it must
be: ``num_demos must be an integer >= 1, got 0``. The entry points that take a config
(:class:`rot.trainer.Trainer`, :func:`rot.bc.pretrain_bc`, :func:`rot.collect.collect_demos`,
:func:`rot.eval_checkpoint.evaluate_checkpoint`) call it first, so a bad value fails before an env
is built, never thousands of steps in. A new key with a range gets one line here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from rot.agents.bc_proposals import SELECTIONS
from rot.agents.ddpg import CONSERVATIVE_FLOORS, EVAL_ACTORS
from rot.agents.losses import BC_LOSSES, Q_REDUCTIONS
from rot.agents.regularizers import POLICY_REG_TARGETS, POLICY_REG_WEIGHTINGS, SCHEDULE_CLOCKS
from rot.discount_schedules import DISCOUNT_SCHEDULES
from rot.envs.base import OBS_TYPES
from rot.errors import ConfigError
from rot.rewarders.ot import PRECISIONS
from rot.rewarders.scale import SCALE_RULES
from rot.rewarders.squash import SQUASHES
from rot.schedules import parse_schedule, schedule_range

_ABSENT = object()
_DEVICE = re.compile(r"^(auto|cpu|mps|cuda(:\d+)?)$")


@dataclass(frozen=True)
class Number:
    """A number in ``[low, high]`` (``(low, ...`` with ``open_low``), an integer if ``integer``."""

    low: float = -math.inf
    high: float = math.inf
    integer: bool = False
    open_low: bool = False
    nullable: bool = False

    def problem(self, value) -> str | None:
        kind = "an integer" if self.integer else "a number"
        ok_type = isinstance(value, int) if self.integer else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok_type or (not self.integer and math.isnan(value)):
            return self._requirement(kind)
        below = value <= self.low if self.open_low else value < self.low
        if below or value > self.high:
            return self._requirement(kind)
        return None

    def _requirement(self, kind: str) -> str:
        parts = []
        if self.low > -math.inf:
            parts.append(f"{'>' if self.open_low else '>='} {self.low:g}")
        if self.high < math.inf:
            parts.append(f"<= {self.high:g}")
        text = f"{kind} {' and '.join(parts)}".strip()
        return text + (" or null" if self.nullable else "")


@dataclass(frozen=True)
class OneOf:
    """One of ``choices``."""

    choices: tuple
    nullable: bool = False

    def problem(self, value) -> str | None:
        if value in self.choices:
            return None
        return f"one of {list(self.choices)}" + (" or null" if self.nullable else "")


@dataclass(frozen=True)
class Pattern:
    """A string matching ``regex`` (``shown`` is what the error says it must be)."""

    regex: re.Pattern
    shown: str

    def problem(self, value) -> str | None:
        return None if isinstance(value, str) and self.regex.match(value) else self.shown


@dataclass(frozen=True)
class Schedule:
    """A number or ``linear(init,final,duration)`` (:mod:`rot.schedules`), never below ``low``."""

    low: float = -math.inf

    def problem(self, value) -> str | None:
        shape = "a number or 'linear(init,final,duration)' with duration > 0"
        try:
            parse_schedule(value)
        except ValueError:
            return shape
        if schedule_range(value)[0] < self.low:
            return f"{shape}, never below {self.low:g}"
        return None


def _int(low: float = -math.inf, nullable: bool = False) -> Number:
    return Number(low=low, integer=True, nullable=nullable)


def _positive(nullable: bool = False) -> Number:
    return Number(low=0.0, open_low=True, nullable=nullable)


_NON_NEGATIVE = Number(low=0.0)

RULES: dict[str, Number | OneOf | Pattern | Schedule] = {
    # every script (cfgs/common.yaml, eval.yaml, collect_demos.yaml)
    "seed": _int(),
    "device": Pattern(_DEVICE, "auto, cpu, cuda, cuda:<index> or mps"),
    "obs_type": OneOf(OBS_TYPES),
    "num_demos": _int(1),
    "num_eval_episodes": _int(1),
    "final_eval_episodes": _int(1, nullable=True),
    "eval_seed_offset": _int(),
    "eval_variation_seed": _int(nullable=True),
    "batch_size": _int(1),
    # phase 1 (cfgs/pretrain_bc.yaml)
    "bc_steps": _int(1),
    "eval_every_steps": _int(1),
    "log_every_steps": _int(1),
    # phase 2 (cfgs/train_rot.yaml)
    "num_train_frames": _int(1),
    "num_seed_frames": _int(0),
    "critic_warmup_frames": _int(0),
    "agent_update_every_steps": _int(1),
    "update_repeat": _int(1),
    "expert_batch_size": _int(1),
    "eval_every_frames": _int(1),
    "dense_eval_every_frames": _int(0),
    "dense_eval_frames": _int(0),
    "early_stop_threshold": Number(nullable=True),
    "early_stop_metric": Pattern(re.compile(r"^eval/\w+$"), "an eval metric, eval/<name>"),
    "early_stop_evals": _int(1),
    "save_every_frames": _int(1),
    "log_every_frames": _int(1),
    "trace_updates": _int(0),
    "replay_buffer_size": _int(1),
    "nstep": _int(1),
    "discount": Number(low=0.0, high=1.0, open_low=True),
    "resume": OneOf((True, False, "auto")),
    # the agent (cfgs/agent/ddpg.yaml)
    "agent.lr": _positive(),
    "agent.feature_dim": _int(1),
    "agent.hidden_dim": _int(1),
    "agent.critic_target_tau": Number(low=0.0, high=1.0, open_low=True),
    "agent.num_expl_steps": _int(0),
    "agent.stddev_schedule": Schedule(),
    "agent.stddev_clip": _NON_NEGATIVE,
    "agent.augmentation_pad": _int(0),
    "agent.conservative_weight": _NON_NEGATIVE,
    "agent.conservative_floor": OneOf(CONSERVATIVE_FLOORS),
    "agent.num_critics": _int(2),
    "agent.target_min_of": _int(2),
    "agent.actor_q": OneOf(Q_REDUCTIONS),
    "agent.critic_layer_norm": OneOf((True, False)),
    "agent.ibrl_act": OneOf(SELECTIONS),
    "agent.ibrl_bootstrap": OneOf(SELECTIONS),
    "agent.ibrl_beta": _positive(),
    "agent.residual_scale": Number(low=0.0, high=2.0),
    "agent.eval_actor": OneOf(EVAL_ACTORS),
    "agent.eval_actor_tau": Number(low=0.0, high=1.0, open_low=True),
    # the BC term (cfgs/regularizer/*.yaml)
    "regularizer.alpha": _NON_NEGATIVE,
    "regularizer.loss": OneOf(BC_LOSSES),
    "regularizer.sigma": _positive(),
    "regularizer.schedule_clock": OneOf(SCHEDULE_CLOCKS),
    "regularizer.policy_reg": Schedule(low=0.0),
    "regularizer.policy_reg_weighting": OneOf(POLICY_REG_WEIGHTINGS),
    "regularizer.policy_reg_target": OneOf(POLICY_REG_TARGETS),
    "regularizer.margin": _NON_NEGATIVE,
    "regularizer.spread": _NON_NEGATIVE,
    "regularizer.schedule": Schedule(),
    # the rewarder (cfgs/rewarder/*.yaml)
    "rewarder.epsilon": _positive(),
    "rewarder.num_iters": _int(1),
    "rewarder.tol": _NON_NEGATIVE,
    "rewarder.precision": OneOf(tuple(PRECISIONS)),
    "rewarder.scale_rule": OneOf(SCALE_RULES),
    "rewarder.scale": _positive(),
    "rewarder.scale_factor": _positive(),
    "rewarder.scale_cap": _positive(nullable=True),
    "rewarder.target_update_frames": _int(1, nullable=True),
    "rewarder.encode_batch_size": _int(1),
    "rewarder.grad_penalty": _NON_NEGATIVE,
    "rewarder.top_k": _int(1),
    "rewarder.squash": OneOf(SQUASHES),
    "rewarder.squash_alpha": _positive(),
    "rewarder.squash_beta": _positive(),
    "rewarder.mask_k": Number(low=0.0, nullable=True),
    "rewarder.context_window": _int(1),
    "rewarder.alpha": _positive(),
    "rewarder.beta": _positive(),
    # the discount schedule (cfgs/discount_schedule/*.yaml)
    "discount_schedule.name": OneOf(DISCOUNT_SCHEDULES),
    "discount_schedule.alpha": Number(low=0.0, high=1.0, open_low=True),
    "discount_schedule.threshold": Number(low=0.0, high=1.0),
    "discount_schedule.progress_start": Number(low=0.0, high=1.0),
    "discount_schedule.max_progress_delta": _int(1),
    "discount_schedule.agent_score_percentile": Number(low=0.0, high=100.0),
    "discount_schedule.ref_score_percentile": Number(low=0.0, high=100.0),
    "discount_schedule.window_episodes": _int(1),
    "discount_schedule.update_every_episodes": _int(1),
    # expert demos (cfgs/collect_demos.yaml)
    "max_attempts": _int(1),
    "min_return": Number(nullable=True),
}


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
    warmup = OmegaConf.select(cfg, "critic_warmup_frames", default=None)
    seed_frames = OmegaConf.select(cfg, "num_seed_frames", default=None)
    target_min = OmegaConf.select(cfg, "agent.target_min_of", default=None)
    critics = OmegaConf.select(cfg, "agent.num_critics", default=None)
    if target_min is not None and critics is not None and target_min > critics:
        raise ConfigError(
            f"agent.target_min_of must be <= agent.num_critics={critics}, got {target_min}"
        )
    if warmup is not None and seed_frames is not None and warmup > seed_frames:
        raise ConfigError(
            f"critic_warmup_frames must be <= num_seed_frames={seed_frames}, got {warmup}"
        )
