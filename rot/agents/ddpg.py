"""n-step DDPG (DrQ-v2) with an optional BC regularizer weighted by soft Q-filtering (ROT).

One agent class for every method: BC pretraining (``bc_update``), plain DDPG/DrQ-v2, and ROT
finetuning (``load_bc`` + a regularizer of ``rot/agents/regularizers.py``). Methods differ by
config, not by copied classes.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from rot.agents import losses
from rot.agents.regularizers import BCRegularizer, NoRegularizer
from rot.errors import ConfigError
from rot.networks import Actor, Critic, RandomShiftsAug, make_encoder
from rot.replay import Batch
from rot.schedules import parse_schedule


@dataclass
class ExpertBatch:
    """Expert (observation, action) pairs. obs: ``(B, *obs_shape)``; action: ``(B, A)`` float32."""

    obs: torch.Tensor
    action: torch.Tensor


def _set_requires_grad(module: nn.Module, flag: bool) -> None:
    for p in module.parameters():
        p.requires_grad_(flag)


def _make_adam(params, lr: float) -> torch.optim.Optimizer:
    params = list(params)
    if not params:
        return None
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except (RuntimeError, TypeError):  # pragma: no cover - device without fused Adam
        return torch.optim.Adam(params, lr=lr, foreach=True)


class DDPGAgent:
    """DrQ-v2 actor-critic with optional BC regularization.

    Args:
        obs_shape: ``(9, 84, 84)`` pixels or ``(d,)`` features.
        action_shape: ``(A,)``; actions in [-1, 1].
        obs_type: ``pixels`` or ``features``.
        device: torch device.
        lr, feature_dim, hidden_dim, critic_target_tau, num_expl_steps, stddev_schedule,
        stddev_clip, augmentation_pad: DrQ-v2 hyperparameters (paper Table 1).
        regularizer: the actor loss's BC term and its weight (``rot/agents/regularizers.py``);
            None: no BC term.
        normalize_q: divide the actor's Q term by its detached batch mean ``|Q|`` (TD3+BC), so
            the BC/RL balance does not depend on the reward's size.
        conservative_weight: > 0 adds this times ``losses.conservative_penalty`` (the critics'
            values at the actor's actions minus those at the replay's) to the critic loss.
        bf16_encoder: run the pixel encoder's convolutions under bf16 autocast (weights, their
            gradients and everything after the encoder stay float32). On the 2-vCPU AVX512-BF16
            box: conv kernels ~2x faster, a pixel update 1.21 -> 0.90 s; BC learned the same
            (benchmarks/update_step.py, RESULTS.md section 6).
    """

    def __init__(
        self,
        obs_shape: tuple[int, ...],
        action_shape: tuple[int, ...],
        obs_type: str,
        device: str | torch.device,
        lr: float = 1e-4,
        feature_dim: int = 50,
        hidden_dim: int = 1024,
        critic_target_tau: float = 0.01,
        num_expl_steps: int = 0,
        stddev_schedule: str | float = 0.1,
        stddev_clip: float = 0.3,
        augmentation_pad: int = 4,
        regularizer: BCRegularizer | NoRegularizer | None = None,
        normalize_q: bool = False,
        bf16_encoder: bool = False,
        conservative_weight: float = 0.0,
    ) -> None:
        self.obs_shape = tuple(obs_shape)
        self.action_shape = tuple(action_shape)
        self.obs_type = obs_type
        self.device = torch.device(device)
        self.critic_target_tau = critic_target_tau
        self.num_expl_steps = num_expl_steps
        self.stddev_schedule = stddev_schedule
        self._stddev = parse_schedule(stddev_schedule)
        self.stddev_clip = stddev_clip
        self.regularizer = NoRegularizer() if regularizer is None else regularizer
        self.normalize_q = bool(normalize_q)
        if conservative_weight < 0:
            raise ConfigError(f"agent.conservative_weight must be >= 0, got {conservative_weight}")
        self.conservative_weight = float(conservative_weight)
        self.first_actor_step: int | None = None  # the regularizer's schedule clock starts here
        self.track_step_size = False  # True: report the actor's parameter step (traces)
        action_dim = self.action_shape[0]

        self.encoder = make_encoder(obs_type, self.obs_shape).to(self.device)
        repr_dim = self.encoder.repr_dim
        self.actor = Actor(repr_dim, action_dim, feature_dim, hidden_dim).to(self.device)
        self.critic = Critic(repr_dim, action_dim, feature_dim, hidden_dim).to(self.device)
        self.critic_target = copy.deepcopy(self.critic)
        _set_requires_grad(self.critic_target, False)
        self.aug = RandomShiftsAug(augmentation_pad if obs_type == "pixels" else 0)
        self.bf16_encoder = bool(bf16_encoder) and obs_type == "pixels"

        self.encoder_opt = _make_adam(self.encoder.parameters(), lr)
        self.actor_opt = _make_adam(self.actor.parameters(), lr)
        self.critic_opt = _make_adam(self.critic.parameters(), lr)
        # Frozen copy of the BC policy (soft Q-filter); set by load_bc.
        self.bc_encoder: nn.Module | None = None
        self.bc_actor: nn.Module | None = None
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
    def act(self, obs: np.ndarray, step: int, eval_mode: bool) -> np.ndarray:
        """One action ``(A,)`` in [-1, 1] for one observation ``obs_shape``.

        ``eval_mode``: the mean; otherwise a clipped-normal sample with the scheduled std, or a
        uniform action during the first ``num_expl_steps`` steps.
        """
        h = self._encode(self.encoder, self._obs_tensor(obs).unsqueeze(0))
        std = self._stddev(step)
        dist = self.actor(h, std)
        if eval_mode:
            action = dist.mean
        else:
            action = dist.sample(clip=None)
            if step < self.num_expl_steps:
                action.uniform_(-1.0, 1.0)
        return action[0].cpu().numpy()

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

    # ------------------------------------------------------------------ RL (phase 2)
    def update(
        self, batch: Batch, expert: ExpertBatch | None, step: int, update_actor: bool = True
    ) -> dict[str, float]:
        """One critic step and (if ``update_actor``) one actor step on a replay batch (and an
        expert batch for BC). ``update_actor=False`` is the critic warm-up: the policy stays put.

        Returns float metrics (one host sync for all of them).
        """
        obs = self.aug(batch.obs.float())
        next_obs = self.aug(batch.next_obs.float())
        h = self._encode(self.encoder, obs)
        with torch.no_grad():
            h_next = self._encode(self.encoder, next_obs)
        metrics = self.update_critic(h, batch.action, batch.reward, batch.discount, h_next, step)
        if update_actor:
            metrics.update(self.update_actor(h.detach(), obs, expert, step, batch.action))
        self.soft_update_target()
        return self._floats(metrics)

    @staticmethod
    def _floats(metrics: dict[str, torch.Tensor]) -> dict[str, float]:
        """Tensor metrics as floats with one host sync for all of them."""
        keys = list(metrics)
        values = torch.stack([metrics[k].float() for k in keys]).tolist()
        return dict(zip(keys, values, strict=True))

    def update_critic(self, h, action, reward, discount, h_next, step) -> dict[str, torch.Tensor]:
        with torch.no_grad():
            next_action = self.actor(h_next, self._stddev(step)).sample(clip=self.stddev_clip)
            target_q1, target_q2 = self.critic_target(h_next, next_action)
            target = losses.td_target(reward, discount, target_q1, target_q2)
        q1, q2 = self.critic(h, action)
        loss, metrics = losses.critic_loss(q1, q2, target)
        if self.conservative_weight > 0:
            with torch.no_grad():
                pi_action = self.actor(h.detach(), self._stddev(step)).sample(clip=self.stddev_clip)
            gap = losses.conservative_penalty(*self.critic(h, pi_action), q1, q2)
            loss = loss + self.conservative_weight * gap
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
        action = dist.sample(clip=self.stddev_clip)
        before = self._actor_params() if self.track_step_size else None
        # The critic is only differentiated w.r.t. the action: no wasted weight gradients.
        _set_requires_grad(self.critic, False)
        try:
            q1, q2 = self.critic(h, action)
            q = torch.min(q1, q2)
            if self.regularizer.active:
                loss, metrics = self._regularized_loss(h, obs_aug, expert, step, replay_action,
                                                       dist, q1, q2, q)  # fmt: skip
            else:
                loss, metrics = losses.actor_loss(q, None, normalize_q=self.normalize_q)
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

    def _regularized_loss(self, h, obs_aug, expert, step, replay_action, dist, q1, q2, q):
        """The actor loss with the regularizer's BC term (and replay-state pull), its metrics."""
        reg = self.regularizer
        if expert is None:
            raise ValueError("a BC regularizer needs an expert batch")
        extra: dict[str, torch.Tensor] = {}
        with torch.no_grad():
            h_expert = self._encode(self.encoder, self.aug(expert.obs.float()))
        bc = reg.bc_loss(self.actor.mean(h_expert), expert.action)
        bc_action = self._bc_policy_action(obs_aug)  # None without a reference policy
        t = self._clock(step)
        beta = reg.pull_weight(t)
        pull = None  # the replay-state pull, when weighted outside lambda
        if beta > 0:
            target = self._pull_target(bc_action, replay_action)
            pull = reg.bc_loss(dist.mean, target)
            extra["bc/policy_reg_loss"] = pull.detach()
            extra["bc/expert_loss"] = bc.detach()
            extra["bc/policy_reg"] = torch.tensor(beta, device=self.device)
            if reg.policy_reg_weighting == "lambda":
                bc, pull = bc + beta * pull, None
            else:
                pull = beta * pull
        q_bc = None
        if reg.needs_q_bc:
            with torch.no_grad():
                q_bc = torch.min(*self.critic(h, bc_action))
            extra["bc/q_gap"] = (q.detach() - q_bc).mean()
        spread = None
        if reg.uses_q_spread:
            spread = (q1 - q2).abs().detach()
            extra["bc/q_spread"] = spread.mean()
        weight = reg.weight(q.detach(), q_bc, t, spread)
        q_coef, bc_coef = reg.coefficients(weight)
        loss, metrics = losses.actor_loss(q, bc, q_coef, bc_coef, self.normalize_q)
        if pull is not None:  # constant weighting: outside lambda
            loss = loss + reg.alpha * pull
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
        if self.bc_actor is None:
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
        if self.regularizer.policy_reg_target == "bc_policy":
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
        src = list(self.critic.parameters())
        dst = list(self.critic_target.parameters())
        torch._foreach_lerp_(dst, src, self.critic_target_tau)

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict:
        state = {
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
        if self.bc_actor is not None:
            state["bc_encoder"] = self.bc_encoder.state_dict()
            state["bc_actor"] = self.bc_actor.state_dict()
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
