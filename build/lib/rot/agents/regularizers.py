"""The actor loss's BC term and its weight lambda (paper Eq. 2-3), one class per weighting.

``cfg.regularizer`` picks one (``cfgs/regularizer/``): ``none`` (DDPG's ``-Q``), ``qfilter``
(ROT's soft Q-filter), ``linear`` (a scheduled lambda) or ``fixed`` (``-Q + alpha * BC``). The
agent asks its regularizer what it needs (an expert batch, the frozen BC policy's actions, the
critic's value of them) and for lambda; the loss is ``q_coef * (-Q) + bc_coef * BC`` with the
coefficients of :meth:`BCRegularizer.coefficients`. A fourth weighting is one subclass and one
YAML file.

Every regularizer may also pull the policy toward a target on the replay batch's states
(``policy_reg > 0``, off by default): ``policy_reg * BC-loss(pi(s), target(s))`` with the target
the frozen BC policy's action (``bc_policy``) or the action stored with ``s``
(``replay_action``), inside lambda with the demo term (``policy_reg_weighting=lambda``) or
weighted by alpha alone (``constant``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import torch

from rot.agents.losses import BC_LOSSES, bc_loss, qfilter_weight
from rot.schedules import parse_schedule, schedule_range
from rot.settings import NON_NEGATIVE, OneOf, Schedule, Settings, positive, setting

SCHEDULE_CLOCKS = ("first_update", "agent_step")
POLICY_REG_WEIGHTINGS = ("lambda", "constant")
POLICY_REG_TARGETS = ("bc_policy", "replay_action")


@dataclass
class RegularizerSettings(Settings):
    """The keys every BC term shares (``cfgs/regularizer/*.yaml`` take these as their schema).

    ``alpha * gaussian_nll(sigma)`` is what the 2022 ROT code optimised and what produced the
    published curves; its gradient equals ``(alpha / (2 sigma^2)) * mse = 1.5 * mse`` for alpha
    0.03, sigma 0.1. The paper's literal "0.03 * squared error" is ``loss=mse alpha=0.03``.
    """

    alpha: float = setting(0.03, "the BC term's coefficient (paper Table 1: 0.03)", NON_NEGATIVE)
    loss: str = setting(
        "gaussian_nll", "gaussian_nll (the 2022 code's) or mse (the paper's)", OneOf(BC_LOSSES)
    )
    sigma: float = setting(0.1, "the Gaussian NLL's std", positive())
    schedule_clock: str = setting(
        "first_update",
        "the schedules' time: agent steps since the first actor update, or since step 0 "
        "(agent_step: the 2022 code's clock)",
        OneOf(SCHEDULE_CLOCKS),
    )
    policy_reg: Any = setting(
        0.0,
        "> 0: a pull toward policy_reg_target on the replay states, a number or "
        "linear(init,final,duration) on the schedule clock",
        Schedule(low=0.0),
    )
    policy_reg_weighting: str = setting(
        "lambda",
        "the pull inside lambda with the demo term (lambda) or weighted by alpha alone (constant)",
        OneOf(POLICY_REG_WEIGHTINGS),
    )
    policy_reg_target: str = setting(
        "bc_policy",
        "the pull's target: the frozen BC policy's action, or the action stored with s "
        "(replay_action: a trust region that follows the agent's data)",
        OneOf(POLICY_REG_TARGETS),
    )

    prefix: ClassVar[str] = "regularizer"


@dataclass
class QFilterSettings(RegularizerSettings):
    """The soft Q-filter's margin ``m(s) = margin + spread * |Q1 - Q2|`` (0, 0: paper Eq. 3;
    with an ensemble, ``max_i Q_i - min_i Q_i`` in place of ``|Q1 - Q2|``)."""

    margin: float = setting(0.0, "the Q-filter's constant margin", NON_NEGATIVE)
    spread: float = setting(
        0.0,
        "the margin's multiple of the critics' spread |Q1 - Q2| (an ensemble: max - min)",
        NON_NEGATIVE,
    )


@dataclass
class LinearScheduleSettings(RegularizerSettings):
    """lambda's schedule (the paper's fixed-schedule ablation)."""

    schedule: Any = setting(
        "linear(1.0,0.1,20000)",
        "lambda: a number or linear(init,final,duration) in agent steps (paper Table 1)",
        Schedule(),
    )


class NoRegularizer:
    """No BC term: the actor loss is DDPG's ``-Q`` (``regularizer=none``)."""

    active = False
    needs_reference_policy = False
    schedule_clock = "first_update"  # no schedule: the agent's clock reads it all the same


class BCRegularizer:
    """Base of the BC terms: ``alpha * BC(pi(s_e), a_e)`` on an expert batch, weighted by lambda.

    Args:
        settings: the shared keys (:class:`RegularizerSettings`, or the subclass's
            ``settings_class``: each one's type, default, doc and bound), default: the defaults;
        overrides: settings by name, on top of ``settings`` (what ``_target_`` passes from
            ``cfgs/regularizer/*.yaml``).
    """

    active = True
    settings_class: ClassVar[type[RegularizerSettings]] = RegularizerSettings

    def __init__(self, settings: RegularizerSettings | None = None, **overrides: Any) -> None:
        self.settings = self.settings_class.of(settings, **overrides)  # checked once, there
        self._policy_reg = parse_schedule(self.settings.policy_reg)
        self.uses_policy_reg = schedule_range(self.settings.policy_reg)[1] > 0

    @property
    def schedule_clock(self) -> str:
        return self.settings.schedule_clock

    @property
    def needs_reference_policy(self) -> bool:
        """Whether lambda or the pull reads the frozen BC policy's actions (a BC checkpoint)."""
        return self.uses_policy_reg and self.settings.policy_reg_target == "bc_policy"

    needs_q_bc = False  # whether weight() reads the critic's value of the BC policy's actions
    uses_q_spread = False  # whether weight() reads the twin critics' |Q1 - Q2|

    def bc_loss(self, mean_action: torch.Tensor, target_action: torch.Tensor) -> torch.Tensor:
        """:func:`bc_loss` with this regularizer's loss and sigma."""
        return bc_loss(mean_action, target_action, self.settings.loss, self.settings.sigma)

    def pull_weight(self, t: int) -> float:
        """The replay-state pull's weight at schedule time ``t``."""
        return self._policy_reg(t)

    def weight(
        self,
        q_policy: torch.Tensor,
        q_bc: torch.Tensor | None,
        t: int,
        q_spread: torch.Tensor | None = None,
    ) -> torch.Tensor | float:
        """lambda in [0, 1] from the critic's values ``(B, 1)`` of the actor's and the BC
        policy's actions, the schedule time ``t`` and the twin critics' spread ``(B, 1)``."""
        raise NotImplementedError

    def coefficients(self, weight: torch.Tensor | float) -> tuple:
        """``(q_coef, bc_coef)`` of the actor loss ``q_coef * (-Q) + bc_coef * BC`` (Eq. 2)."""
        return 1.0 - weight, self.settings.alpha * weight


class QFilter(BCRegularizer):
    """ROT's soft Q-filter (paper Eq. 3): lambda is the fraction of replay states where the
    frozen BC policy's action scores higher than the actor's, by a margin
    ``m(s) = margin + spread * |Q1(s, pi(s)) - Q2(s, pi(s))|`` (0, 0: Eq. 3; the twin critics'
    disagreement is large where they have seen no data; an ensemble's is ``max_i - min_i``).
    """

    needs_q_bc = True
    settings_class = QFilterSettings
    settings: QFilterSettings

    @property
    def uses_q_spread(self) -> bool:  # type: ignore[override]
        return self.settings.spread > 0

    @property
    def needs_reference_policy(self) -> bool:
        return True

    def weight(self, q_policy, q_bc, t, q_spread=None):
        margin = self.settings.margin
        if q_spread is not None:
            margin = margin + self.settings.spread * q_spread
        return qfilter_weight(q_policy, q_bc, margin)


class LinearSchedule(BCRegularizer):
    """lambda from a schedule on the schedule clock (paper Table 1: ``linear(1,0.1,20000)``
    agent steps; with ``schedule_clock=first_update``, lambda is 1 at the first update)."""

    settings_class = LinearScheduleSettings
    settings: LinearScheduleSettings

    def __init__(self, settings: LinearScheduleSettings | None = None, **overrides: Any) -> None:
        super().__init__(settings, **overrides)
        self._schedule = parse_schedule(self.settings.schedule)

    def weight(self, q_policy, q_bc, t, q_spread=None):
        return self._schedule(t)


class FixedWeight(BCRegularizer):
    """The paper's fixed-weight ablation: ``-Q + alpha * BC`` (lambda is 1 and does not scale
    the Q term)."""

    def weight(self, q_policy, q_bc, t, q_spread=None):
        return 1.0

    def coefficients(self, weight):
        return 1.0, self.settings.alpha


@dataclass
class QFilterNode(QFilterSettings):
    """The Hydra schema of ``cfgs/regularizer/qfilter.yaml``."""

    _target_: str = "rot.agents.regularizers.QFilter"


@dataclass
class LinearScheduleNode(LinearScheduleSettings):
    """The Hydra schema of ``cfgs/regularizer/linear.yaml``."""

    _target_: str = "rot.agents.regularizers.LinearSchedule"


@dataclass
class FixedWeightNode(RegularizerSettings):
    """The Hydra schema of ``cfgs/regularizer/fixed.yaml``."""

    _target_: str = "rot.agents.regularizers.FixedWeight"


SCHEMAS = {"qfilter": QFilterNode, "linear": LinearScheduleNode, "fixed": FixedWeightNode}
"""``cfgs/regularizer/<name>.yaml``'s schema, stored as ``<name>_schema``."""
