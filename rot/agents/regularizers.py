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

import torch

from rot.agents.losses import BC_LOSSES, bc_loss, qfilter_weight
from rot.errors import ConfigError
from rot.schedules import parse_schedule, schedule_range

SCHEDULE_CLOCKS = ("first_update", "agent_step")
POLICY_REG_WEIGHTINGS = ("lambda", "constant")
POLICY_REG_TARGETS = ("bc_policy", "replay_action")


def _one_of(key: str, value: str, known: tuple[str, ...]) -> None:
    if value not in known:
        raise ConfigError(f"regularizer.{key} must be one of {list(known)}, got {value!r}")


class NoRegularizer:
    """No BC term: the actor loss is DDPG's ``-Q`` (``regularizer=none``)."""

    active = False
    needs_reference_policy = False
    schedule_clock = "first_update"  # no schedule: the agent's clock reads it all the same


class BCRegularizer:
    """Base of the BC terms: ``alpha * BC(pi(s_e), a_e)`` on an expert batch, weighted by lambda.

    Args:
        alpha: the BC term's coefficient (paper Table 1: 0.03).
        loss: ``gaussian_nll`` (the 2022 code's, and its published curves) or ``mse`` (the paper's
            literal squared error); see :func:`bc_loss`.
        sigma: the Gaussian NLL's std.
        schedule_clock: the schedules' time (lambda of ``linear``, a scheduled ``policy_reg``):
            agent steps since the first actor update (``first_update``) or since step 0
            (``agent_step``, the 2022 code's clock).
        policy_reg: the replay-state pull's weight (module docstring): a number or a schedule
            ``linear(init,final,duration)`` on the schedule clock; 0 is off.
        policy_reg_weighting: ``lambda`` or ``constant``.
        policy_reg_target: ``bc_policy`` or ``replay_action``.
    """

    active = True

    def __init__(
        self,
        alpha: float = 0.03,
        loss: str = "gaussian_nll",
        sigma: float = 0.1,
        schedule_clock: str = "first_update",
        policy_reg: float | str = 0.0,
        policy_reg_weighting: str = "lambda",
        policy_reg_target: str = "bc_policy",
    ) -> None:
        _one_of("loss", loss, BC_LOSSES)
        _one_of("schedule_clock", schedule_clock, SCHEDULE_CLOCKS)
        _one_of("policy_reg_weighting", policy_reg_weighting, POLICY_REG_WEIGHTINGS)
        _one_of("policy_reg_target", policy_reg_target, POLICY_REG_TARGETS)
        if schedule_range(policy_reg)[0] < 0:
            raise ConfigError(f"regularizer.policy_reg must be >= 0, got {policy_reg}")
        self.alpha = float(alpha)
        self.loss = loss
        self.sigma = float(sigma)
        self.schedule_clock = schedule_clock
        self.policy_reg = policy_reg
        self._policy_reg = parse_schedule(policy_reg)
        self.uses_policy_reg = schedule_range(policy_reg)[1] > 0
        self.policy_reg_weighting = policy_reg_weighting
        self.policy_reg_target = policy_reg_target

    @property
    def needs_reference_policy(self) -> bool:
        """Whether lambda or the pull reads the frozen BC policy's actions (a BC checkpoint)."""
        return self.uses_policy_reg and self.policy_reg_target == "bc_policy"

    needs_q_bc = False  # whether weight() reads the critic's value of the BC policy's actions
    uses_q_spread = False  # whether weight() reads the twin critics' |Q1 - Q2|

    def bc_loss(self, mean_action: torch.Tensor, target_action: torch.Tensor) -> torch.Tensor:
        """:func:`bc_loss` with this regularizer's loss and sigma."""
        return bc_loss(mean_action, target_action, self.loss, self.sigma)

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
        return 1.0 - weight, self.alpha * weight


class QFilter(BCRegularizer):
    """ROT's soft Q-filter (paper Eq. 3): lambda is the fraction of replay states where the
    frozen BC policy's action scores higher than the actor's, by a margin
    ``m(s) = margin + spread * |Q1(s, pi(s)) - Q2(s, pi(s))|`` (0, 0: Eq. 3; the twin critics'
    disagreement is large where they have seen no data).
    """

    needs_q_bc = True

    def __init__(self, margin: float = 0.0, spread: float = 0.0, **kwargs) -> None:
        super().__init__(**kwargs)
        for key, value in (("margin", margin), ("spread", spread)):
            if value < 0:
                raise ConfigError(f"regularizer.{key} must be >= 0, got {value}")
        self.margin = float(margin)
        self.spread = float(spread)
        self.uses_q_spread = self.spread > 0

    @property
    def needs_reference_policy(self) -> bool:
        return True

    def weight(self, q_policy, q_bc, t, q_spread=None):
        margin = self.margin
        if q_spread is not None:
            margin = margin + self.spread * q_spread
        return qfilter_weight(q_policy, q_bc, margin)


class LinearSchedule(BCRegularizer):
    """lambda from a schedule on the schedule clock (paper Table 1: ``linear(1,0.1,20000)``
    agent steps; with ``schedule_clock=first_update``, lambda is 1 at the first update)."""

    def __init__(self, schedule: str = "linear(1.0,0.1,20000)", **kwargs) -> None:
        super().__init__(**kwargs)
        try:
            self._schedule = parse_schedule(schedule)
        except ValueError as e:
            raise ConfigError(f"regularizer.schedule: {e}") from None
        self.schedule = schedule

    def weight(self, q_policy, q_bc, t, q_spread=None):
        return self._schedule(t)


class FixedWeight(BCRegularizer):
    """The paper's fixed-weight ablation: ``-Q + alpha * BC`` (lambda is 1 and does not scale
    the Q term)."""

    def weight(self, q_policy, q_bc, t, q_spread=None):
        return 1.0

    def coefficients(self, weight):
        return 1.0, self.alpha
