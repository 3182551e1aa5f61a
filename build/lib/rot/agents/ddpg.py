"""n-step DDPG (DrQ-v2) with an optional BC regularizer weighted by soft Q-filtering (ROT).

One agent class for every method: BC pretraining (``bc_update``), plain DDPG/DrQ-v2, and ROT
finetuning (``load_bc`` + a regularizer of ``rot/agents/regularizers.py``). Methods differ by
config, not by copied classes.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

import rot.agents.bc_proposals as bc_proposals
import rot.agents.losses as losses
from rot.agents.networks import Actor, Critic, RandomShiftsAug, make_encoder
from rot.agents.regularizers import BCRegularizer, NoRegularizer
from rot.agents.settings import AgentSettings
from rot.data.replay import Batch, ExpertBatch
from rot.obs_spec import ObsSpec
from rot.schedules import parse_schedule


def acts_through_bc(residual_scale: float, ibrl_act: str, ibrl_bootstrap: str) -> bool:
    """Whether an agent with these settings acts or bootstraps through the frozen BC policy."""
    return residual_scale > 0 or "none" not in (ibrl_act, ibrl_bootstrap)


def _set_requires_grad(module: nn.Module, flag: bool) -> None:
    for p in module.parameters():
        p.requires_grad_(flag)


def _make_adam(params, lr: float) -> torch.optim.Optimizer:
    params = list(params)
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except (RuntimeError, TypeError):  # pragma: no cover - device without fused Adam
        return torch.optim.Adam(params, lr=lr, foreach=True)


class DDPGAgent:
    """DrQ-v2 actor-critic with optional BC regularization.

    Args:
        obs_spec: what the agent sees (``rot.obs_spec.ObsSpec``): ``obs_spec.shape`` is
            ``(9, 84, 84)`` for stacked pixels or ``(d,)`` for features.
        action_shape: ``(A,)``; actions in [-1, 1].
        device: torch device.
        regularizer: the actor loss's BC term and its weight (``rot/agents/regularizers.py``);
            None: no BC term.
        settings: the hyperparameters (:class:`~rot.agents.settings.AgentSettings`: each
            one's type, default, doc and bound), default: the defaults;
        overrides: settings by name, on top of ``settings`` (what ``_target_`` passes from
            ``cfgs/agent/ddpg.yaml``).
    """

    settings_class = AgentSettings  # its keys' types, defaults, docs and bounds

    def __init__(
        self,
        obs_spec: ObsSpec,
        action_shape: tuple[int, ...],
        device: str | torch.device,
        regularizer: BCRegularizer | NoRegularizer | None = None,
        settings: AgentSettings | None = None,
        **overrides: Any,
    ) -> None:
        s = AgentSettings.of(settings, **overrides)  # checked once, there
        self.settings = s
        self.obs_spec = obs_spec
        self.obs_shape = obs_spec.shape
        self.action_shape = tuple(action_shape)
        self.device = torch.device(device)
        self._stddev = parse_schedule(s.stddev_schedule)
        self.regularizer = NoRegularizer() if regularizer is None else regularizer
        self._act_counts = [0, 0]  # IBRL acting: BC's action chosen, steps
        self.first_actor_step: int | None = None  # the regularizer's schedule clock starts here
        self.track_step_size = False  # True: report the actor's parameter step (traces)
        action_dim = self.action_shape[0]

        self.encoder = make_encoder(obs_spec).to(self.device)
        repr_dim = self.encoder.repr_dim
        self.actor = Actor(repr_dim, action_dim, s.feature_dim, s.hidden_dim).to(self.device)
        self.critic = Critic(
            repr_dim, action_dim, s.feature_dim, s.hidden_dim, s.num_critics, s.critic_layer_norm
        ).to(self.device)
        self.critic_target = copy.deepcopy(self.critic)
        _set_requires_grad(self.critic_target, False)
        self.aug = RandomShiftsAug(s.augmentation_pad if obs_spec.is_pixels else 0)
        self.bf16_encoder = bool(s.bf16_encoder) and obs_spec.is_pixels

        encoder_params = list(self.encoder.parameters())  # none for features
        self.encoder_opt = _make_adam(encoder_params, s.lr) if encoder_params else None
        self.actor_opt = _make_adam(self.actor.parameters(), s.lr)
        self.critic_opt = _make_adam(self.critic.parameters(), s.lr)
        # Frozen copy of the BC policy (soft Q-filter); set by load_bc.
        self.bc_encoder: nn.Module | None = None
        self.bc_actor: Actor | None = None
        if self.settings.residual_scale > 0:
            self._zero_offset()
        # The evaluated average of encoder + actor (eval_actor=ema); synced by load_bc.
        self.encoder_ema: nn.Module | None = None
        self.actor_ema: Actor | None = None
        if self.settings.eval_actor == "ema":
            self._sync_ema()
        self.train(True)

    # ------------------------------------------------------------------ acting
    def train(self, training: bool = True) -> None:
        for m in (self.encoder, self.actor, self.critic):
            m.train(training)

    def _obs_tensor(self, obs: np.ndarray | torch.Tensor) -> torch.Tensor:
        obs = torch.as_tensor(obs, device=self.device)
        if tuple(obs.shape[-len(self.obs_shape) :]) != self.obs_shape:
            raise ValueError(f"observation shape {tuple(obs.shape)} != agent's {self.obs_shape}")
        return obs.float()

    @torch.no_grad()
    def act(self, obs: np.ndarray, step: int, eval_mode: bool, policy: str = "agent") -> np.ndarray:
        """One action ``(A,)`` in [-1, 1] for one observation ``obs_shape``.

        ``eval_mode``: the mean (of the EMA actor with ``eval_actor=ema``); otherwise a
        clipped-normal sample with the scheduled std, or a uniform action during the first
        ``num_expl_steps`` steps. With a residual the action is added to the BC policy's; with
        IBRL acting (``policy="agent"``) it is chosen between the actor's and BC's (greedy in
        eval). ``policy="actor"``: the actor's action without IBRL's choice (its second eval);
        ``policy="live"``: the live actor where the eval actor is the EMA.
        """
        if policy not in self.eval_policies:
            raise ValueError(f"policy {policy!r} unknown; this agent has {self.eval_policies}")
        obs_t = self._obs_tensor(obs).unsqueeze(0)
        ema = eval_mode and self.actor_ema is not None and policy != "live"
        encoder: nn.Module = self.encoder
        actor: nn.Module = self.actor
        if ema and self.encoder_ema is not None and self.actor_ema is not None:
            encoder, actor = self.encoder_ema, self.actor_ema
        h = self._encode(encoder, obs_t)
        std = self._stddev(step)
        dist = actor(h, std)
        if eval_mode:
            action = dist.mean
        else:
            action = dist.sample(clip=None)
            if step < self.settings.num_expl_steps:
                action.uniform_(-1.0, 1.0)
        if self.settings.residual_scale > 0:
            action = self._compose(action, obs_t)
        if self.settings.ibrl_act != "none" and policy == "agent":
            mode = "hard" if eval_mode else self.settings.ibrl_act
            h_critic = h if not ema else self._encode(self.encoder, obs_t)
            action, chose_bc = self._ibrl_choice(h_critic, obs_t, action, mode, None)
            if not eval_mode:
                self._act_counts[0] += int(chose_bc.sum())
                self._act_counts[1] += len(chose_bc)
        return action[0].cpu().numpy()

    @property
    def eval_policies(self) -> tuple[str, ...]:
        """The policies an eval plays: the agent's first; with IBRL acting the actor alone
        (``actor``); with the EMA eval actor the live weights (``live``). The others cost an
        eval each and change nothing in training (evals act without randomness)."""
        extra: tuple[str, ...] = ("actor",) if self.settings.ibrl_act != "none" else ()
        extra += ("live",) if self.actor_ema is not None else ()
        return ("agent", *extra)

    def pop_act_metrics(self) -> dict[str, float]:
        """Acting metrics since the last call (IBRL: the share of steps that took BC's action)."""
        chosen, steps = self._act_counts
        self._act_counts = [0, 0]
        if self.settings.ibrl_act == "none" or steps == 0:
            return {}
        return {"ibrl/bc_chosen_act": chosen / steps}

    @property
    def needs_bc_policy(self) -> bool:
        """Whether acting or the TD target reads the frozen BC policy (IBRL, the residual)."""
        s = self.settings
        return acts_through_bc(s.residual_scale, s.ibrl_act, s.ibrl_bootstrap)

    @property
    def needs_mc_return(self) -> bool:
        """Whether :meth:`update` reads the batch's Monte-Carlo returns (Cal-QL's floor)."""
        s = self.settings
        return s.conservative_weight > 0 and s.conservative_floor == "mc_return"

    def _bc_action(self, obs: torch.Tensor) -> torch.Tensor:
        """The frozen BC policy's mean action ``(B, A)`` on (augmented) observations."""
        if self.bc_actor is None or self.bc_encoder is None:
            raise ValueError(
                "IBRL selection and the residual act through the BC policy: call "
                "load_bc(<BC checkpoint>) first"
            )
        return self.bc_actor.mean(self._encode(self.bc_encoder, obs))

    def _compose(self, offset: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        """The executed action of actor output ``offset`` ``(B, A)``: itself, or with a
        residual FISH's ``clip(a_BC(obs) + s * offset)``."""
        if self.settings.residual_scale <= 0:
            return offset
        with torch.no_grad():
            base = self._bc_action(obs)
        return bc_proposals.residual_action(base, offset, self.settings.residual_scale)

    def _target_heads(self, h, action, subset: list[int] | None) -> list[torch.Tensor]:
        heads = self.critic_target(h, action)
        return list(heads) if subset is None else [heads[i] for i in subset]

    def _target_subset(self) -> list[int] | None:
        """REDQ's random subset of the target heads for this update (None: all of them)."""
        if self.settings.target_min_of >= self.settings.num_critics:
            return None
        return torch.randperm(self.settings.num_critics)[: self.settings.target_min_of].tolist()

    def _ibrl_choice(
        self, h, obs, rl_action, mode: str, subset: list[int] | None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """IBRL: per row, the actor's ``rl_action`` or the BC policy's at ``obs``, whichever
        the target critics' minimum values higher (``mode``: hard or soft). Returns the
        actions ``(B, A)`` and whether BC's was chosen ``(B,)`` bool."""
        bc_action = self._bc_action(obs)
        q = torch.cat(
            [
                losses.min_q(self._target_heads(h, rl_action, subset)),
                losses.min_q(self._target_heads(h, bc_action, subset)),
            ],
            dim=-1,
        )  # (B, 2)
        index = bc_proposals.select(q, mode, self.settings.ibrl_beta)
        chosen = bc_proposals.take(torch.stack([rl_action, bc_action]), index)
        return chosen, index == 1

    def _encode(self, encoder: nn.Module, obs: torch.Tensor) -> torch.Tensor:
        """``(B, *obs_shape) -> (B, repr_dim)`` float32 (bf16 convolutions if configured)."""
        if not self.bf16_encoder:
            return encoder(obs)
        with torch.autocast(self.device.type, dtype=torch.bfloat16):
            h = encoder(obs)
        return h.float()

    def feature_processor(self) -> nn.Module:
        """The online feature processor ``f_phi`` whose target copy the OT rewarder uses:
        encoder + actor trunk (for features the encoder is the identity)."""
        return nn.Sequential(self.encoder, self.actor.trunk)

    @property
    def needs_expert_batch(self) -> bool:
        """Whether :meth:`update` needs an expert batch (the regularizer's BC term)."""
        return self.regularizer.active

    @property
    def needs_reference_policy(self) -> bool:
        """Whether the regularizer reads the frozen BC policy (:meth:`load_bc` first)."""
        return self.regularizer.active and self.regularizer.needs_reference_policy

    # ------------------------------------------------------------------ BC (phase 1)
    def bc_update(self, expert: ExpertBatch) -> dict[str, float]:
        """One supervised step of encoder + actor on expert pairs (paper Eq. 1, MSE on the mean)."""
        obs = self.aug(expert.obs.float())
        mean = self.actor.mean(self._encode(self.encoder, obs))
        loss = losses.bc_loss(mean, expert.action, "mse")
        for opt in (self.encoder_opt, self.actor_opt):
            if opt is not None:
                opt.zero_grad(set_to_none=True)
        loss.backward()
        for opt in (self.encoder_opt, self.actor_opt):
            if opt is not None:
                opt.step()
        return {"bc/pretrain_loss": float(loss.detach())}

    def load_bc(self, state: dict, init: bool = True) -> None:
        """Keep a frozen copy of the BC encoder + actor in ``state`` (the soft Q-filter's
        reference policy) and, if ``init``, start the online encoder + actor from it too."""
        self.bc_encoder = copy.deepcopy(self.encoder)
        self.bc_actor = copy.deepcopy(self.actor)
        self.bc_encoder.load_state_dict(state["encoder"])
        self.bc_actor.load_state_dict(state["actor"])
        for module in (self.bc_encoder, self.bc_actor):
            module.eval()
            _set_requires_grad(module, False)
        if init:
            self.encoder.load_state_dict(state["encoder"])
            self.actor.load_state_dict(state["actor"])
            if self.settings.residual_scale > 0:  # BC's features, offset 0: BC's executed action
                self._zero_offset()
            if self.actor_ema is not None:
                self._sync_ema()

    def _zero_offset(self) -> None:
        """Zero the actor's last layer (the residual's offset starts at tanh(0) = 0)."""
        last = self.actor.policy[-1]
        assert isinstance(last, nn.Linear)
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)

    def _sync_ema(self) -> None:
        """Start the evaluated average at the current encoder + actor."""
        self.encoder_ema = copy.deepcopy(self.encoder)
        self.actor_ema = copy.deepcopy(self.actor)
        for module in (self.encoder_ema, self.actor_ema):
            module.eval()
            _set_requires_grad(module, False)

    @torch.no_grad()
    def _update_ema(self) -> None:
        assert self.encoder_ema is not None and self.actor_ema is not None
        for ema, live in ((self.encoder_ema, self.encoder), (self.actor_ema, self.actor)):
            dst: list[torch.Tensor] = list(ema.parameters())
            src: list[torch.Tensor] = list(live.parameters())
            if dst:
                torch._foreach_lerp_(dst, src, self.settings.eval_actor_tau)

    # ------------------------------------------------------------------ RL (phase 2)
    def update(
        self, batch: Batch, expert: ExpertBatch | None, step: int, update_actor: bool = True
    ) -> dict[str, float]:
        """One critic step and (if ``update_actor``) one actor step on a replay batch (and an
        expert batch for BC). ``update_actor=False`` is the critic warm-up: the policy stays put,
        so on pixels the encoder (the actor's input as well as the critic's) does too.

        Returns float metrics (one host sync for all of them).
        """
        obs = self.aug(batch.obs.float())
        next_obs = self.aug(batch.next_obs.float())
        h = self._encode(self.encoder, obs)
        if not update_actor:  # no gradient reaches the encoder: its optimizer step skips it
            h = h.detach()
        with torch.no_grad():
            h_next = self._encode(self.encoder, next_obs)
        mc_return = batch.mc_return if self.needs_mc_return else None
        if self.needs_mc_return and mc_return is None:
            raise ValueError("conservative_floor=mc_return needs the batch's Monte-Carlo returns")
        metrics = self.update_critic(
            h, batch.action, batch.reward, batch.discount, h_next, step,
            obs=obs, next_obs=next_obs, mc_return=mc_return,
        )  # fmt: skip
        if update_actor:
            metrics.update(self.update_actor(h.detach(), obs, expert, step, batch.action))
        self.soft_update_target()
        if self.actor_ema is not None:
            self._update_ema()
        return self._floats(metrics)

    @staticmethod
    def _floats(metrics: dict[str, torch.Tensor]) -> dict[str, float]:
        """Tensor metrics as floats with one host sync for all of them."""
        keys = list(metrics)
        values = torch.stack([metrics[k].float() for k in keys]).tolist()
        return dict(zip(keys, values, strict=True))

    def update_critic(
        self,
        h,
        action,
        reward,
        discount,
        h_next,
        step,
        obs: torch.Tensor | None = None,
        next_obs: torch.Tensor | None = None,
        mc_return: torch.Tensor | None = None,
    ) -> dict[str, torch.Tensor]:
        """One critic step on features ``h``/``h_next`` ``(B, repr_dim)``; ``obs``/``next_obs``
        are the (augmented) observations the BC policy reads (the residual, IBRL), defaulting
        to ``h``/``h_next`` (features); ``mc_return`` ``(B, 1)``: Cal-QL's floor."""
        obs = h if obs is None else obs
        next_obs = h_next if next_obs is None else next_obs
        metrics: dict[str, torch.Tensor] = {}
        with torch.no_grad():
            std = self._stddev(step)
            next_action = self.actor(h_next, std).sample(clip=self.settings.stddev_clip)
            next_action = self._compose(next_action, next_obs)
            subset = self._target_subset()
            if self.settings.ibrl_bootstrap != "none":
                next_action, chose_bc = self._ibrl_choice(
                    h_next, next_obs, next_action, self.settings.ibrl_bootstrap, subset
                )
                metrics["ibrl/bc_chosen_target"] = chose_bc.float().mean()
            target_qs = self._target_heads(h_next, next_action, subset)
            target = losses.td_target(reward, discount, target_qs)
        qs = self.critic(h, action)
        loss, critic_metrics = losses.critic_loss(qs, target)
        metrics.update(critic_metrics)
        if self.settings.conservative_weight > 0:
            with torch.no_grad():
                dist = self.actor(h.detach(), self._stddev(step))
                pi_action = dist.sample(clip=self.settings.stddev_clip)
                pi_action = self._compose(pi_action, obs)
            floor = mc_return if self.needs_mc_return else None  # CQL-like: no floor
            gap = losses.conservative_penalty(self.critic(h, pi_action), qs, floor)
            loss = loss + self.settings.conservative_weight * gap
            metrics["train/conservative_gap"] = gap.detach()
        if self.encoder_opt is not None:
            self.encoder_opt.zero_grad(set_to_none=True)
        self.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_opt.step()
        if self.encoder_opt is not None:
            self.encoder_opt.step()
        return metrics

    def update_actor(
        self,
        h: torch.Tensor,
        obs_aug: torch.Tensor,
        expert: ExpertBatch | None,
        step: int,
        replay_action: torch.Tensor | None = None,
    ) -> dict[str, torch.Tensor]:
        """Actor step on detached features ``h`` ``(B, repr_dim)``; ``obs_aug`` is the augmented
        raw observation the frozen BC policy reads for the Q-filter; ``replay_action`` ``(B, A)``
        the batch's stored actions (the pull's target with ``policy_reg_target=replay_action``)."""
        if self.first_actor_step is None:
            self.first_actor_step = int(step)
        std = self._stddev(step)
        dist = self.actor(h, std)
        action = self._compose(dist.sample(clip=self.settings.stddev_clip), obs_aug)
        before = self._actor_params() if self.track_step_size else None
        # The critic is only differentiated w.r.t. the action: no wasted weight gradients.
        _set_requires_grad(self.critic, False)
        try:
            qs = self.critic(h, action)
            q = losses.reduce_q(qs, self.settings.actor_q)
            if self.regularizer.active:
                loss, metrics = self._regularized_loss(h, obs_aug, expert, step, replay_action,
                                                       dist, qs, q)  # fmt: skip
            else:
                loss, metrics = losses.actor_loss(q, None, normalize_q=self.settings.normalize_q)
            self.actor_opt.zero_grad(set_to_none=True)
            loss.backward()
            self.actor_opt.step()
        finally:
            _set_requires_grad(self.critic, True)
        metrics["train/actor_std"] = torch.tensor(std, device=self.device)
        if before is not None:
            after = self._actor_params()
            metrics["train/actor_step"] = torch.linalg.vector_norm(after - before)
        return metrics

    def _regularized_loss(self, h, obs_aug, expert, step, replay_action, dist, qs, q):
        """The actor loss with the regularizer's BC term (and replay-state pull), its metrics.
        With a residual the BC term and the pull read the executed (composed) actions."""
        reg = self.regularizer
        if expert is None:
            raise ValueError("a BC regularizer needs an expert batch")
        extra: dict[str, torch.Tensor] = {}
        with torch.no_grad():
            expert_obs = self.aug(expert.obs.float())
            h_expert = self._encode(self.encoder, expert_obs)
        bc = reg.bc_loss(self._compose(self.actor.mean(h_expert), expert_obs), expert.action)
        bc_action = self._bc_policy_action(obs_aug)  # None without a reference policy
        t = self._clock(step)
        beta = reg.pull_weight(t)
        pull = None  # the replay-state pull, when weighted outside lambda
        if beta > 0:
            target = self._pull_target(bc_action, replay_action)
            pull = reg.bc_loss(self._compose(dist.mean, obs_aug), target)
            extra["bc/policy_reg_loss"] = pull.detach()
            extra["bc/expert_loss"] = bc.detach()
            extra["bc/policy_reg"] = torch.tensor(beta, device=self.device)
            if reg.settings.policy_reg_weighting == "lambda":
                bc, pull = bc + beta * pull, None
            else:
                pull = beta * pull
        q_bc = None
        if reg.needs_q_bc:
            with torch.no_grad():
                q_bc = losses.reduce_q(self.critic(h, bc_action), self.settings.actor_q)
            extra["bc/q_gap"] = (q.detach() - q_bc).mean()
        spread = None
        if reg.uses_q_spread:
            stacked = torch.stack(list(qs)).detach()  # (E, B, 1): |Q1 - Q2| for E = 2
            spread = stacked.amax(0) - stacked.amin(0)
            extra["bc/q_spread"] = spread.mean()
        weight = reg.weight(q.detach(), q_bc, t, spread)
        q_coef, bc_coef = reg.coefficients(weight)
        loss, metrics = losses.actor_loss(q, bc, q_coef, bc_coef, self.settings.normalize_q)
        if pull is not None:  # constant weighting: outside lambda
            loss = loss + reg.settings.alpha * pull
            metrics["train/actor_loss"] = loss.detach()
        metrics["bc/lambda"] = torch.as_tensor(weight, dtype=loss.dtype, device=loss.device)
        metrics.update(extra)
        return loss, metrics

    def _actor_params(self) -> torch.Tensor:
        return torch.cat([p.detach().reshape(-1) for p in self.actor.parameters()])

    def _bc_policy_action(self, obs_aug: torch.Tensor) -> torch.Tensor | None:
        """The frozen BC policy's mean action ``(B, A)`` on the augmented observations, when
        the Q-filter or the replay-state pull needs it."""
        if not self.regularizer.needs_reference_policy:
            return None
        if self.bc_actor is None or self.bc_encoder is None:
            raise ValueError(
                "the soft Q-filter and a pull toward the BC policy need the BC policy: call "
                "load_bc(<BC checkpoint>) first"
            )
        with torch.no_grad():
            return self.bc_actor.mean(self._encode(self.bc_encoder, obs_aug))

    def _pull_target(
        self, bc_action: torch.Tensor | None, replay_action: torch.Tensor | None
    ) -> torch.Tensor:
        """The replay-state pull's target actions ``(B, A)`` (``policy_reg_target``)."""
        reg = self.regularizer
        assert isinstance(reg, BCRegularizer)  # a pull is a BC term's
        if reg.settings.policy_reg_target == "bc_policy":
            if bc_action is None:
                raise ValueError("policy_reg_target=bc_policy needs the BC policy's actions")
            return bc_action
        if replay_action is None:
            raise ValueError("policy_reg_target=replay_action needs the batch's actions")
        return replay_action.float()

    def _clock(self, step: int) -> int:
        """The regularizer's schedule time: agent steps since the first actor update (or 0)."""
        if self.regularizer.schedule_clock == "agent_step" or self.first_actor_step is None:
            return step
        return step - self.first_actor_step

    @torch.no_grad()
    def soft_update_target(self) -> None:
        src: list[torch.Tensor] = list(self.critic.parameters())
        dst: list[torch.Tensor] = list(self.critic_target.parameters())
        torch._foreach_lerp_(dst, src, self.settings.critic_target_tau)

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict:
        state: dict[str, Any] = {
            "encoder": self.encoder.state_dict(),
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
        }
        if self.encoder_opt is not None:
            state["encoder_opt"] = self.encoder_opt.state_dict()
        if self.first_actor_step is not None:
            state["first_actor_step"] = self.first_actor_step
        if self.bc_actor is not None and self.bc_encoder is not None:
            state["bc_encoder"] = self.bc_encoder.state_dict()
            state["bc_actor"] = self.bc_actor.state_dict()
        if self.actor_ema is not None and self.encoder_ema is not None:
            state["encoder_ema"] = self.encoder_ema.state_dict()
            state["actor_ema"] = self.actor_ema.state_dict()
        return state

    def load_state_dict(self, state: dict) -> None:
        self.encoder.load_state_dict(state["encoder"])
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        if self.encoder_opt is not None and "encoder_opt" in state:
            self.encoder_opt.load_state_dict(state["encoder_opt"])
        self.first_actor_step = state.get("first_actor_step")
        if "bc_actor" in state:
            self.load_bc({"encoder": state["bc_encoder"], "actor": state["bc_actor"]}, init=False)
        if self.actor_ema is not None:
            self._sync_ema()  # a checkpoint without the average: start it here
            if "actor_ema" in state and self.encoder_ema is not None:
                self.encoder_ema.load_state_dict(state["encoder_ema"])
                self.actor_ema.load_state_dict(state["actor_ema"])
