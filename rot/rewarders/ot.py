"""Sinkhorn OT rewarder: relabels a finished episode against the closest expert demo.

Sits between episode and replay (paper Algorithm 1): it reads the episode's observations through a
*target* copy of the agent's feature processor, computes one batched Sinkhorn over all demos, and
returns the per-step rewards of the demo whose total reward is highest.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from rot import ot
from rot.episode import Episode
from rot.rewarders.target import TargetFeatureRewarder

COSTS = {"cosine": ot.cosine_cost, "euclidean": ot.euclidean_cost}
# precision: (dtype of the costs and potentials, dtype of the Sinkhorn kernel iterations)
PRECISIONS = {
    "mixed": (torch.float64, torch.float32),
    "float64": (torch.float64, torch.float64),
    "float32": (torch.float32, torch.float32),
}


class OTRewarder(TargetFeatureRewarder):
    """Entropic-OT trajectory matching reward.

    Args:
        demo_obs: ``(N, T_e+1, *obs_shape)`` expert observations as the agent sees them
            (features, or frame-stacked uint8 pixels).
        feature_processor: the agent's online ``f_phi`` (encoder + trunk); a frozen target copy
            is taken now and refreshed every ``target_update_frames`` frames.
        obs_type: ``features`` or ``pixels`` (which observations of an episode to read).
        frame_stack: frames stacked for pixels.
        device: where the features and Sinkhorn run.
        cost: ``cosine`` or ``euclidean``.
        epsilon, num_iters: Sinkhorn settings.
        tol: stop the Sinkhorn iterations early once the column marginals are within ``tol``
            (relative); 0 runs all ``num_iters``.
        precision: ``mixed`` (costs and potentials in float64, iterations on a float32 kernel:
            rewards within ~1e-7 of all-float64), ``float64``, or ``float32`` (costs rounded
            before the exponential: ~1e-4 off on unconverged plans).
        scale: reward multiplier (replaced after the first episode when ``auto_scale``).
        auto_scale: after the first episode set ``scale = scale_factor / |sum_t r_t|``.
        scale_factor: target magnitude of the first episode's return.
        target_update_frames: refresh the target feature processor after this many frames.
        encode_batch_size: chunk size when encoding observations.
    """

    def __init__(
        self,
        demo_obs: np.ndarray,
        feature_processor: nn.Module,
        obs_type: str,
        frame_stack: int,
        device,
        cost: str = "cosine",
        epsilon: float = 0.01,
        num_iters: int = 100,
        tol: float = 0.0,
        precision: str = "mixed",
        scale: float = 1.0,
        auto_scale: bool = True,
        scale_factor: float = 10.0,
        target_update_frames: int = 20000,
        encode_batch_size: int = 512,
    ) -> None:
        if cost not in COSTS:
            raise ValueError(f"unknown OT cost {cost!r}; known: {sorted(COSTS)}")
        super().__init__(
            feature_processor,
            obs_type,
            frame_stack,
            device,
            target_update_frames,
            encode_batch_size,
        )
        self.demo_obs = torch.as_tensor(np.asarray(demo_obs), device=self.device)
        self.cost_fn = COSTS[cost]
        if precision not in PRECISIONS:
            raise ValueError(f"OT precision {precision!r} unknown; known: {sorted(PRECISIONS)}")
        self.epsilon, self.num_iters, self.tol = epsilon, num_iters, tol
        self.cost_dtype, self.kernel_dtype = PRECISIONS[precision]
        self.scale = float(scale)
        self.auto_scale = auto_scale
        self.scale_factor = scale_factor
        self.scale_set = not auto_scale
        self._demo_features: torch.Tensor | None = None  # cache, valid until the next refresh

    def refresh(self, feature_processor: nn.Module) -> None:
        """Copy the online weights into the target and drop the cached demo features."""
        super().refresh(feature_processor)
        self._demo_features = None

    def demo_features(self) -> torch.Tensor:
        """``(N, T_e+1, feature_dim)``, cached until the target changes."""
        if self._demo_features is None:
            n, t = self.demo_obs.shape[:2]
            flat = self.demo_obs.reshape(n * t, *self.demo_obs.shape[2:])
            self._demo_features = self.encode(flat).reshape(n, t, -1)
        return self._demo_features

    @torch.no_grad()
    def rewards(self, obs: torch.Tensor) -> torch.Tensor:
        """Unscaled OT rewards of each observation against each demo.

        Args:
            obs: ``(T+1, *obs_shape)`` agent observations.
        Returns:
            ``(N, T+1)`` rewards ``-sum_j C_tj P_tj`` per demo.
        """
        x = self.encode(obs).to(self.cost_dtype)  # (T+1, f), encoded once, not once per demo
        y = self.demo_features().to(self.cost_dtype)  # (N, T_e+1, f)
        n_demos, t_e = y.shape[:2]
        # one matrix product against every demo step, viewed as (N, T+1, T_e+1)
        cost = self.cost_fn(x, y.reshape(n_demos * t_e, -1)).view(len(x), n_demos, t_e)
        rewards = ot.sinkhorn_rewards(
            cost.transpose(0, 1),
            self.epsilon,
            self.num_iters,
            tol=self.tol,
            kernel_dtype=self.kernel_dtype,
        )
        return rewards.float()

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        """Set ``episode.rewards`` ``(T,)`` (transition t earns the reward of ``o_{t+1}``).

        ``frames``: the episode's frames, counted since the last target refresh; once
        ``target_update_frames`` are reached the target is refreshed from ``feature_processor``
        before this episode is scored. Returns ``ot/`` metrics.
        """
        self.count_frames(frames, feature_processor)
        per_demo = self.rewards(self.episode_observations(episode))  # (N, T+1)
        totals = per_demo[:, 1:].sum(-1)
        best = int(torch.argmax(totals))
        raw = per_demo[best, 1:]
        if not self.scale_set:
            total = float(raw.sum().abs())
            if total > 1e-8:  # else keep the configured scale
                self.scale = self.scale_factor / total
            self.scale_set = True
        rewards = (self.scale * raw).cpu().numpy().astype(np.float32)
        if not np.all(np.isfinite(rewards)):
            bad = int((~np.isfinite(rewards)).sum())
            raise FloatingPointError(f"OT rewards are not finite ({bad} of {len(rewards)})")
        episode.rewards = rewards
        return {
            "ot/scale": self.scale,
            "ot/demo": float(best),
            "ot/mean_reward": float(rewards.mean()),
            "ot/return": float(rewards.sum()),
            "ot/refreshes": float(self.num_refreshes),
        }

    def state_dict(self) -> dict:
        return {**super().state_dict(), "scale": self.scale, "scale_set": self.scale_set}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.scale = float(state["scale"])
        self.scale_set = bool(state["scale_set"])
        self._demo_features = None


class StepwiseRewarder(OTRewarder):
    """Step-aligned trajectory matching without OT (the paper's ``cosine``/``euclidean`` reward
    ablation): ``r_t = -scale * C(o_t, e_min(t, T_e))`` against each demo, the closest demo chosen
    as for OT. Same target features, scale and refresh as :class:`OTRewarder`."""

    @torch.no_grad()
    def rewards(self, obs: torch.Tensor) -> torch.Tensor:
        """``(T+1, *obs_shape)`` observations -> ``(N, T+1)`` unscaled rewards per demo."""
        x = self.encode(obs)
        y = self.demo_features()
        cost = self.cost_fn(x.unsqueeze(0).expand(len(y), -1, -1), y)  # (N, T+1, T_e+1)
        aligned = torch.arange(len(x), device=x.device).clamp_max(y.shape[1] - 1)
        index = aligned.view(1, -1, 1).expand(len(y), -1, 1)
        return -cost.gather(-1, index).squeeze(-1)


class EnvRewarder:
    """Keeps the environment reward (DrQ-v2 with task reward). Takes the OTRewarder's arguments
    so that ``rewarder=env`` is a config override; it ignores them."""

    recomputes_rewards = False
    uses_demos = False  # DrQ-v2 with the task reward runs without any demo file

    def __init__(self, **_: object) -> None:
        pass

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        episode.rewards = episode.env_rewards.astype(np.float32)
        return {}

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass
