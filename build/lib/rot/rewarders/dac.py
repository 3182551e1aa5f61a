"""DAC rewarder (Kostrikov et al. 2019): a discriminator between expert and agent transitions.

The discriminator reads the *target* feature processor's output (no gradient into the agent's
encoder), optionally with the action appended after the trunk, and is trained with binary
cross-entropy plus a gradient penalty on expert/agent interpolates. Its reward
``log D - log(1 - D)`` (the logit) changes as it trains, so the trainer recomputes the rewards of
every replay batch when it is drawn (``recomputes_rewards``) instead of freezing them when an
episode ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from rot.agents.networks import RandomShiftsAug, mlp, weight_init
from rot.data.episode import Episode
from rot.rewarders.base import LearnedRewarder, RewarderContext
from rot.rewarders.target import TargetFeatureRewarder, TargetSettings
from rot.settings import NON_NEGATIVE, OneOf, integer, positive, setting


class Discriminator(nn.Module):
    """MLP ``x -> logit`` on ``x = h`` or ``x = [h, a]``.

    Args:
        feature_dim: width of the target features ``h``.
        action_dim: A (used only when ``use_actions``).
        hidden_dim: width of the two hidden layers.
        use_actions: append the action to the features.
    """

    def __init__(self, feature_dim: int, action_dim: int, hidden_dim: int, use_actions: bool):
        super().__init__()
        self.use_actions = use_actions
        self.net = mlp(feature_dim + (action_dim if use_actions else 0), hidden_dim, 1)
        self.apply(weight_init)

    def inputs(self, h: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """``(B, F), (B, A) -> (B, F [+ A])``: the actions join after the trunk, on features."""
        return torch.cat([h, action], dim=-1) if self.use_actions else h

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(B, in_dim) -> (B, 1)`` logits (expert = 1)."""
        return self.net(x)


def discriminator_loss(expert_logits: torch.Tensor, policy_logits: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy, expert labelled 1 and agent 0, each side averaged over its batch:
    ``mean_e[-log sigmoid(l_e)] + mean_p[-log(1 - sigmoid(l_p))]``. Logits ``(B, 1)``."""
    expert = F.binary_cross_entropy_with_logits(expert_logits, torch.ones_like(expert_logits))
    policy = F.binary_cross_entropy_with_logits(policy_logits, torch.zeros_like(policy_logits))
    return expert + policy


def gradient_penalty(
    disc: nn.Module, x_expert: torch.Tensor, x_policy: torch.Tensor, mix: torch.Tensor
) -> torch.Tensor:
    """``mean_i (||grad_x D(x_i)||_2 - 1)^2`` at ``x_i = mix_i x_e,i + (1 - mix_i) x_p,i``
    (Gulrajani et al. 2017, as DAC uses it). ``x_*``: ``(B, in_dim)``; ``mix``: ``(B, 1)`` in
    [0, 1]. Differentiable w.r.t. the discriminator's weights."""
    x = (mix * x_expert + (1.0 - mix) * x_policy).detach().requires_grad_(True)
    out = disc(x)
    (grad,) = torch.autograd.grad(out.sum(), x, create_graph=True)
    return (grad.norm(2, dim=-1) - 1.0).pow(2).mean()


def dac_reward(logits: torch.Tensor) -> torch.Tensor:
    """``log D - log(1 - D)`` with ``D = sigmoid(logit)``: the logit itself (exact, no overflow)."""
    return logits


@dataclass
class DACSettings(TargetSettings):
    """The discriminator's keys (DAC, Kostrikov et al. 2019); ``cfgs/rewarder/dac.yaml`` ties
    hidden_dim, lr and augmentation_pad to the agent's."""

    hidden_dim: int = setting(1024, "the discriminator's width", integer(1))
    lr: float = setting(1e-4, "the discriminator's Adam learning rate", positive())
    grad_penalty: float = setting(
        10.0, "the gradient penalty's coefficient (DAC: 10)", NON_NEGATIVE
    )
    use_actions: bool = setting(
        False, "discriminate (o_t, a_t), DAC's form; false: o_{t+1}, as OT", OneOf((True, False))
    )
    scale: float = setting(1.0, "the reward's multiplier", positive())
    augmentation_pad: int = setting(
        4, "pixels: the random shift's pad in the discriminator's step (the agent's)", integer(0)
    )


class DACRewarder(TargetFeatureRewarder, LearnedRewarder):
    """Adversarial imitation reward of transition ``o_t -> o_{t+1}``:
    ``scale * logit D(f_target(o_{t+1}))`` (state only, the default) or
    ``scale * logit D(f_target(o_t), a_t)`` (``use_actions``, DAC's own form).

    The state-only reward scores ``o_{t+1}``, the state the transition reaches, as the OT reward
    does (its ``r_t`` is that of ``o_{t+1}``), so DAC and OT rank the same transitions by the same
    observation and the n-step returns of the two methods line up. Scoring ``o_t`` instead would
    give a reward that does not depend on ``a_t`` at all. The discriminator is trained on
    observations ``o_t`` (``t < T``) of expert and agent alike; pixel inputs get the agent's
    random shift during its training step (``augmentation_pad``), never when scoring.

    Args:
        context: the run's; its demos ``(N, T_e+1, *obs_shape)`` (only their shape is used here:
            expert batches come from the trainer's expert sampler) and ``action_dim`` are
            needed, the rest as :class:`~rot.rewarders.target.TargetFeatureRewarder`.
        settings: :class:`DACSettings`, default: the defaults; overrides: settings by name.
    """

    replay_scale = 1.0  # batches are rescored by transition_rewards (scale included)
    settings_class = DACSettings
    settings: DACSettings

    def __init__(
        self, context: RewarderContext, settings: DACSettings | None = None, **overrides: Any
    ) -> None:
        demo_obs = context.require_demos("DAC's discriminator")
        if context.action_dim is None:
            raise ValueError("DAC's discriminator needs the context's action_dim")
        super().__init__(context, settings, **overrides)
        s = self.settings
        probe = torch.as_tensor(np.asarray(demo_obs)[0, :1], device=self.device)
        feature_dim = self.encode(probe).shape[-1]
        self.disc = Discriminator(feature_dim, context.action_dim, s.hidden_dim, s.use_actions)
        self.disc.to(self.device)
        self.opt = torch.optim.Adam(self.disc.parameters(), lr=s.lr)
        self.aug = RandomShiftsAug(s.augmentation_pad if self.obs_spec.is_pixels else 0)
        self.scale = s.scale  # saved with the state (the checkpoints' format)

    def _inputs(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.disc.inputs(self.encode(obs), action.float())

    @torch.no_grad()
    def transition_rewards(
        self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor
    ) -> torch.Tensor:
        """Rewards ``(K,)`` of transitions ``o_t`` ``(K, *obs_shape)``, ``a_t`` ``(K, A)``,
        ``o_{t+1}`` ``(K, *obs_shape)`` with the current discriminator."""
        scored = obs if self.settings.use_actions else next_obs
        return self.scale * dac_reward(self.disc(self._inputs(scored, action))).squeeze(-1)

    def update(
        self,
        policy_obs: torch.Tensor,
        policy_action: torch.Tensor,
        expert_obs: torch.Tensor,
        expert_action: torch.Tensor,
    ) -> dict[str, float]:
        """One discriminator step: agent ``(B_p, *obs_shape), (B_p, A)`` against expert
        ``(B_e, ...)`` pairs; the penalty interpolates the first ``min(B_p, B_e)`` of each.
        Returns float metrics."""
        x_policy = self._inputs(self.aug(policy_obs.float()), policy_action)
        x_expert = self._inputs(self.aug(expert_obs.float()), expert_action)
        l_expert, l_policy = self.disc(x_expert), self.disc(x_policy)
        bce = discriminator_loss(l_expert, l_policy)
        n = min(len(x_policy), len(x_expert))
        mix = torch.rand(n, 1, device=self.device)
        gp = gradient_penalty(self.disc, x_expert[:n], x_policy[:n], mix)
        loss = bce + self.settings.grad_penalty * gp
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()
        with torch.no_grad():
            accuracy = 0.5 * ((l_expert > 0).float().mean() + (l_policy < 0).float().mean())
            metrics = {
                "dac/loss": bce,
                "dac/grad_penalty": gp,
                "dac/expert_logit": l_expert.mean(),
                "dac/policy_logit": l_policy.mean(),
                "dac/accuracy": accuracy,
            }
            values = torch.stack(list(metrics.values())).tolist()  # one host sync
        return dict(zip(metrics, values, strict=True))

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        """Count frames (target refresh) and set ``episode.rewards`` ``(T,)`` with the current
        discriminator: what the replay stores and the train log shows; batches are rescored."""
        self.count_frames(frames, feature_processor)
        obs = self.episode_observations(episode)
        action = torch.as_tensor(episode.actions, device=self.device)
        scored = self.transition_rewards(obs[:-1], action, obs[1:])
        rewards = scored.cpu().numpy().astype(np.float32)
        if not np.all(np.isfinite(rewards)):
            bad = int((~np.isfinite(rewards)).sum())
            raise FloatingPointError(f"DAC rewards are not finite ({bad} of {len(rewards)})")
        episode.rewards = rewards
        return {
            "dac/mean_reward": float(rewards.mean()),
            "dac/return": float(rewards.sum()),
            "dac/refreshes": float(self.num_refreshes),
        }

    def state_dict(self) -> dict:
        return {
            **super().state_dict(),
            "disc": self.disc.state_dict(),
            "opt": self.opt.state_dict(),
            "scale": self.scale,
        }

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.disc.load_state_dict(state["disc"])
        self.opt.load_state_dict(state["opt"])
        self.scale = float(state["scale"])


@dataclass
class DACNode(DACSettings):
    """The Hydra schema of ``cfgs/rewarder/dac.yaml``."""

    _target_: str = "rot.rewarders.DACRewarder"
