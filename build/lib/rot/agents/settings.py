"""The agent's settings, one home each: a typed field with its default, doc and bound.

``cfgs/agent/ddpg.yaml`` takes these fields as its schema (a Hydra structured config,
:func:`rot.schemas.register_configs`), so a key exists, has its type and its default here and
nowhere else; a method preset or the command line overrides it (``agent.hidden_dim=256``).
:class:`~rot.agents.DDPGAgent` takes them as keyword arguments (what ``_target_`` passes) or as an
:class:`AgentSettings`, and checks them once, here. :mod:`rot.config_check` reads the same rules
to reject a bad value before a run builds anything. A new agent setting is one field below.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from rot.agents.bc_proposals import SELECTIONS
from rot.agents.losses import Q_REDUCTIONS
from rot.settings import (
    NON_NEGATIVE,
    Number,
    OneOf,
    Schedule,
    Settings,
    check_at_most,
    integer,
    positive,
    setting,
)

EVAL_ACTORS = ("live", "ema")
CONSERVATIVE_FLOORS = ("none", "mc_return")
_BOOL = OneOf((True, False))
_UNIT = Number(low=0.0, high=1.0, open_low=True)


@dataclass
class AgentSettings(Settings):
    """n-step DDPG, DrQ-v2 style (paper Table 1), and the handoff levers (issue 27: off).

    What the longer ones do:

    normalize_q: divide the actor's Q term by its detached batch mean ``|Q|`` (TD3+BC), so
        the BC/RL balance does not depend on the reward's size.
    conservative_weight: > 0 adds this times ``losses.conservative_penalty`` (the critics'
        values at the actor's actions minus those at the replay's) to the critic loss.
    conservative_floor: ``none`` (CQL-like) or ``mc_return`` (Cal-QL): the penalty's
        push-down stops at the Monte-Carlo return of the episode the replay state came from
        (the BC policy's seed episodes first), under the current reward scale.
    num_critics: Q heads (2: DrQ-v2's twin critic; more: a REDQ/RLPD ensemble).
    target_min_of: the TD target is the minimum over this many heads, a random subset drawn
        each update when fewer than ``num_critics`` (REDQ: 2).
    actor_q: how the actor (and the Q-filter) read the heads: ``min`` or ``mean`` (REDQ).
    critic_layer_norm: LayerNorm after each hidden layer of the Q heads (RLPD).
    ibrl_act, ibrl_bootstrap: IBRL's selection between the actor's and the frozen BC
        policy's action (``rot/agents/bc_proposals.py``) for the executed action and the TD
        target's next action: ``none``, ``hard`` (argmax of the target critics' minimum) or
        ``soft`` (softmax with ``ibrl_beta``). With ``ibrl_act`` the greedy eval policy is
        the hard choice between the two means.
    ibrl_beta: the soft selection's inverse temperature (IBRL: 10).
    residual_scale: > 0: FISH's residual, the executed action is
        ``clip(a_BC(s) + residual_scale * offset(s), -1, 1)`` with the actor's output as the
        offset and the frozen BC policy as the base; the actor's last layer starts at zero
        (offset 0: the BC policy), the rest from BC with ``load_bc``.
    eval_actor: ``live`` or ``ema``: evaluate a Polyak average of the encoder + actor
        weights, ``w_ema <- (1 - eval_actor_tau) w_ema + eval_actor_tau w`` after every
        update, instead of the live actor (training always acts with the live one).
    eval_actor_tau: the average's rate (0.01: the critic target's; a window of ~100
        updates, 400 frames with action repeat 2, against evals 1000-5000 frames apart).
    bf16_encoder: run the pixel encoder's convolutions under bf16 autocast (weights, their
        gradients and everything after the encoder stay float32). On the 2-vCPU AVX512-BF16
        box: conv kernels ~2x faster, a pixel update 1.21 -> 0.90 s; BC learned the same
        (benchmarks/perf/update_step.py, RESULTS.md section 6).
    """

    lr: float = setting(1e-4, "Adam's learning rate: encoder, actor and critic", positive())
    feature_dim: int = setting(50, "the trunk's width (Linear, LayerNorm, tanh)", integer(1))
    hidden_dim: int = setting(1024, "the actor's and critic's MLP width", integer(1))
    critic_target_tau: float = setting(0.01, "the target critic's Polyak rate per update", _UNIT)
    num_expl_steps: int = setting(0, "uniform random steps first (ROT 0, OT/DAC 2000)", integer(0))
    stddev_schedule: Any = setting(
        0.1, "exploration std: a number or linear(init,final,duration) (ROT 0.1)", Schedule()
    )
    stddev_clip: float = setting(0.3, "clip of the actor update's sampled noise", NON_NEGATIVE)
    augmentation_pad: int = setting(4, "pixels: the random shift's pad (features: 0)", integer(0))
    normalize_q: bool = setting(
        False, "the actor's Q term over its detached batch mean |Q| (TD3+BC)", _BOOL
    )
    bf16_encoder: bool = setting(
        False, "pixels: bf16 autocast convolutions (a CPU pixel update 1.2 -> 0.9 s)", _BOOL
    )
    conservative_weight: float = setting(
        0.0,
        "> 0: the critic loss + w * mean[Q(s, a_pi) - Q(s, a_replay)] (CQL-like)",
        NON_NEGATIVE,
    )
    conservative_floor: str = setting(
        "none",
        "none, or mc_return: Cal-QL, the push-down stops at the state's Monte-Carlo return",
        OneOf(CONSERVATIVE_FLOORS),
    )
    num_critics: int = setting(2, "Q heads (REDQ/RLPD ensembles: 10)", integer(2))
    target_min_of: int = setting(
        2, "the TD target's min over a random subset of this many heads", integer(2)
    )
    actor_q: str = setting("min", "how the actor reads the heads: min or mean", OneOf(Q_REDUCTIONS))
    critic_layer_norm: bool = setting(False, "LayerNorm in the Q MLPs (RLPD)", _BOOL)
    ibrl_act: str = setting(
        "none",
        "IBRL acting: the actor's or BC's action by the target critics (none, hard, soft)",
        OneOf(SELECTIONS),
    )
    ibrl_bootstrap: str = setting(
        "none", "IBRL: the same choice for the TD target's next action", OneOf(SELECTIONS)
    )
    ibrl_beta: float = setting(10.0, "soft IBRL's softmax inverse temperature", positive())
    residual_scale: float = setting(
        0.0,
        "> 0: FISH's residual a = clip(a_BC + scale * offset) (FISH: 0.1-0.2)",
        Number(low=0.0, high=2.0),
    )
    eval_actor: str = setting(
        "live", "the evaluated actor: live, or ema (a Polyak average)", OneOf(EVAL_ACTORS)
    )
    eval_actor_tau: float = setting(0.01, "the EMA actor's rate per update", _UNIT)

    prefix: ClassVar[str] = "agent"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_at_most(self, "target_min_of", "num_critics")


@dataclass
class AgentNode(AgentSettings):
    """The Hydra schema of ``cfgs/agent/ddpg.yaml``: the settings and the class they build."""

    _target_: str = "rot.agents.DDPGAgent"
