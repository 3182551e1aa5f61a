"""Sinkhorn OT rewarder: relabels a finished episode against the closest expert demo.

Sits between episode and replay (paper Algorithm 1): it reads the episode's observations through a
*target* copy of the agent's feature processor, computes one batched Sinkhorn over all demos, and
returns the per-step rewards of the demo whose total reward is highest.

The later works' changes are settings of the same rewarder (``benchmarks/RESULTS.md`` 9):
``mask_k`` and ``context_window`` (TemporalOT), ``top_k`` and ``squash`` (OTR).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from rot import ot
from rot.episode import Episode
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec
from rot.rewarders.scale import RewardScale
from rot.rewarders.squash import RewardSquash
from rot.rewarders.target import DemoFeatureRewarder

COSTS = {"cosine": ot.cosine_cost, "euclidean": ot.euclidean_cost}
# precision: (dtype of the costs and potentials, dtype of the Sinkhorn kernel iterations)
PRECISIONS = {
    "mixed": (torch.float64, torch.float32),
    "float64": (torch.float64, torch.float64),
    "float32": (torch.float32, torch.float32),
}


class ClosestDemoRewarder(DemoFeatureRewarder):
    """Base of the trajectory-matching rewards: each episode is scored against every demo in the
    target features, and the demo with the highest total gives its per-step rewards, scaled by
    a scale rule (``rot/rewarders/scale.py``). Subclasses say how an episode is scored against
    the demos (:meth:`feature_rewards`, :meth:`paired_rewards`).

    Args:
        demo_obs: ``(N, T_e+1, *obs_shape)`` expert observations as the agent sees them
            (features, or frame-stacked uint8 pixels).
        feature_processor: the agent's online ``f_phi`` (encoder + trunk); a frozen target copy
            is taken now and refreshed every ``target_update_frames`` frames.
        obs_spec: the run's observations (:class:`~rot.obs_spec.ObsSpec`).
        device: where the features and costs are computed.
        cost: ``cosine`` or ``euclidean``.
        scale_rule: how the reward scale is set (``rot/rewarders/scale.py``): ``first_episode``
            (the paper: ``scale_factor / |first episode's return|``), ``null_reference``
            (``scale_factor / |return of the demo's first observation held still|``, from the
            demos alone, recomputed at each target refresh) or ``fixed`` (``scale``).
        scale: the ``fixed`` rule's value and the other rules' fallback.
        scale_factor: ``c``, the magnitude the rule's reference return is mapped to.
        scale_cap: upper bound on the scale of any rule (None: none).
        scale_counts_first_obs: the ``first_episode`` rule's reference return also counts the
            reward of ``o_0`` (no transition earns it): the 2022 code's sum over all ``T+1``
            steps (``method=rot_paper``); False: the transitions' ``T`` rewards.
        target_update_frames: refresh the target feature processor after this many frames
            (None: never, the BC features for the whole run).
        encode_batch_size: chunk size when encoding observations.
        top_k: the episode's rewards are the mean of the per-step rewards against the ``top_k``
            demos with the highest totals (OTR's top-k aggregation); 1: the closest demo (ROT).
        squash: None, or ``exp``: each demo's per-step rewards become ``squash_alpha *
            exp(squash_beta * n / d * r)`` (OTR, ``rot/rewarders/squash.py``), before the demos
            are ranked; the squashed reward replaces the scale (the replay's scale is 1).
        squash_alpha, squash_beta, squash_per_dim: the squash's constants (OTR: 5, 5, true).
    """

    def __init__(
        self,
        demo_obs: np.ndarray,
        feature_processor: nn.Module,
        obs_spec: ObsSpec,
        device,
        cost: str = "cosine",
        scale_rule: str = "null_reference",
        scale: float = 1.0,
        scale_factor: float = 10.0,
        scale_cap: float | None = None,
        scale_counts_first_obs: bool = False,
        target_update_frames: int | None = 20000,
        encode_batch_size: int = 512,
        top_k: int = 1,
        squash: str | None = None,
        squash_alpha: float = 5.0,
        squash_beta: float = 5.0,
        squash_per_dim: bool = True,
    ) -> None:
        if cost not in COSTS:
            raise ConfigError(f"unknown OT cost {cost!r}; known: {sorted(COSTS)}")
        num_demos = len(demo_obs)
        if not 1 <= top_k <= num_demos:
            raise ConfigError(
                f"rewarder.top_k must be between 1 and the number of demos ({num_demos}), "
                f"got {top_k}"
            )
        super().__init__(
            demo_obs, feature_processor, obs_spec, device, target_update_frames, encode_batch_size
        )
        self.cost_fn = COSTS[cost]
        self.top_k = top_k
        self.squash = RewardSquash(squash, squash_alpha, squash_beta, squash_per_dim)
        if self.squash.enabled:  # the squash sets the reward's size: no scale on top of it
            scale_rule, scale = "fixed", 1.0
        self.reward_scale = RewardScale(scale_rule, scale_factor, scale, scale_cap)
        self.scale_counts_first_obs = bool(scale_counts_first_obs)
        self._encoded: tuple[Episode, int, torch.Tensor] | None = None  # episode_features' cache

    # each step's reward carries its mass 1/(T+1) of the plan (OT), or is a whole step's cost
    mass_weighted = True

    def rewards(self, obs: torch.Tensor) -> torch.Tensor:
        """``(T+1, *obs_shape)`` observations -> ``(N, T+1)`` unscaled rewards per demo."""
        return self.feature_rewards(self.encode(obs))

    def feature_rewards(self, x: torch.Tensor) -> torch.Tensor:
        """``(T+1, f)`` target features of an episode -> ``(N, T+1)`` unscaled rewards per
        demo."""
        raise NotImplementedError

    def episode_features(self, episode: Episode) -> torch.Tensor:
        """``(T+1, f)`` target features of the episode's observations, encoded once per episode
        and target: :meth:`relabel` and ADS's progress (:meth:`episode_costs`) read the same."""
        cached = self._encoded
        if cached is None or cached[0] is not episode or cached[1] != self.num_refreshes:
            features = self.encode(self.episode_observations(episode))
            self._encoded = cached = (episode, self.num_refreshes, features)
        return cached[2]

    def paired_rewards(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Unscaled rewards ``(N, T+1)`` of feature sequence ``x[n]`` ``(N, T+1, f)`` against
        demo features ``y[n]`` ``(N, T_e+1, f)``."""
        raise NotImplementedError

    def refresh(self, feature_processor: nn.Module) -> None:
        """Copy the online weights into the target, drop the cached demo features, and have
        the ``null_reference`` scale scored anew."""
        super().refresh(feature_processor)
        if self.reward_scale.needs_reference:  # the reference is scored anew in the new features
            self.reward_scale.set = False

    @property
    def scale(self) -> float:
        """The current reward scale (what the replay multiplies stored rewards by)."""
        return self.reward_scale.value

    @property
    def replay_scale(self) -> float:
        return self.reward_scale.value

    @torch.no_grad()
    def episode_costs(self, episode: Episode) -> torch.Tensor:
        """``(N, T+1, T_e+1)`` cost of each of the episode's observations against each demo's,
        in the target features (ADS's progress measure reads it: ``rot/discount_schedules.py``).
        """
        x = self.episode_features(episode)
        y = self.demo_features()
        return self.cost_fn(x.unsqueeze(0).expand(len(y), -1, -1), y)

    @torch.no_grad()
    def demo_pair_costs(self) -> torch.Tensor:
        """``(N, N, T_e+1, T_e+1)``: at ``[a, b]``, the cost of demo ``a``'s observations against
        demo ``b``'s in the target features."""
        y = self.demo_features()
        n, t, f = y.shape
        a = y.unsqueeze(1).expand(n, n, t, f).reshape(n * n, t, f)
        b = y.unsqueeze(0).expand(n, n, t, f).reshape(n * n, t, f)
        return self.cost_fn(a, b).view(n, n, t, t)

    @torch.no_grad()
    def null_returns(self) -> torch.Tensor:
        """``(N,)`` unscaled return (transitions 1..T_e) of each demo's null trajectory, its
        first observation held for all ``T_e+1`` steps, against that demo (the
        ``null_reference`` scale rule)."""
        y = self.demo_features()
        null = y[:, :1].expand_as(y)
        return self.paired_rewards(null, y)[:, 1:].sum(-1)

    def _set_scale(self, raw: torch.Tensor) -> None:
        """Apply the scale rule once its reference is known (``raw``: this episode's rewards,
        ``(T,)``, or ``(T+1,)`` with ``o_0``'s first with ``scale_counts_first_obs``)."""
        rule = self.reward_scale
        if rule.set:
            return
        if rule.needs_reference:
            rule.from_return(float(self.null_returns().abs().mean()), "null reference")
        else:
            rule.observe_first_episode(float(raw.sum()))

    def relabel(
        self, episode: Episode, feature_processor: nn.Module, frames: int
    ) -> dict[str, float]:
        """Set ``episode.rewards`` ``(T,)``, unscaled (transition t earns the reward of
        ``o_{t+1}``); the replay applies :attr:`replay_scale` when it draws a batch.

        ``frames``: the episode's frames, counted since the last target refresh; once
        ``target_update_frames`` are reached the target is refreshed from ``feature_processor``
        before this episode is scored. Returns ``ot/`` metrics.
        """
        self.count_frames(frames, feature_processor)
        per_demo = self.feature_rewards(self.episode_features(episode))  # (N, T+1)
        per_demo = self.squash(per_demo, self.demo_features().shape[-1], self.mass_weighted)
        totals = per_demo[:, 1:].sum(-1)
        chosen = torch.argsort(totals, descending=True, stable=True)[: self.top_k]  # closest 1st
        best = int(chosen[0])
        aggregated = per_demo[chosen, 1:].mean(0)
        raw = aggregated.cpu().numpy().astype(np.float32)
        if not np.all(np.isfinite(raw)):
            bad = int((~np.isfinite(raw)).sum())
            raise FloatingPointError(f"OT rewards are not finite ({bad} of {len(raw)})")
        self._set_scale(per_demo[chosen].mean(0) if self.scale_counts_first_obs else aggregated)
        scaled = raw * np.float32(self.scale)  # what the replay's batches see
        episode.rewards = raw
        return {
            "ot/scale": self.scale,
            "ot/scale_fallback": float(self.reward_scale.fell_back),
            "ot/demo": float(best),
            "ot/mean_reward": float(scaled.mean()),
            "ot/return": float(scaled.sum()),
            "ot/raw_return": float(raw.sum()),
            "ot/refreshes": float(self.num_refreshes),
        }

    def state_dict(self) -> dict:
        return {**super().state_dict(), **self.reward_scale.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.reward_scale.load_state_dict(state)


class OTRewarder(ClosestDemoRewarder):
    """Entropic-OT trajectory matching reward (paper Eq. 4): per demo, one Sinkhorn plan between
    the episode's and the demo's target features, ``r_t = -sum_j C_tj P_tj``.

    Args:
        demo_obs, feature_processor, obs_spec, device, cost, scale_rule, scale,
            scale_factor, scale_cap, scale_counts_first_obs, target_update_frames,
            encode_batch_size: as
            :class:`ClosestDemoRewarder`.
        epsilon, num_iters: Sinkhorn settings.
        tol: stop the Sinkhorn iterations early once the column marginals are within ``tol``
            (relative); 0 runs all ``num_iters``.
        precision: ``mixed`` (costs and potentials in float64, iterations on a float32 kernel:
            rewards within ~1e-7 of all-float64), ``float64``, or ``float32`` (costs rounded
            before the exponential: ~1e-4 off on unconverged plans).
        mask_k: TemporalOT's temporal mask (Fu et al. 2024): the plan is restricted, exactly, to
            ``|i T_e/T - j| <= mask_k`` (:func:`rot.ot.band_mask`); None: no mask (ROT). Their
            value: 10.
        context_window: TemporalOT's context cost: the cost of a pair of steps averaged over the
            ``context_window`` pairs that follow (:func:`rot.ot.context_cost`), for the plan and
            the reward; 1: the plain cost (ROT). Their value: 3.
    """

    def __init__(
        self,
        demo_obs: np.ndarray,
        feature_processor: nn.Module,
        obs_spec: ObsSpec,
        device,
        epsilon: float = 0.01,
        num_iters: int = 100,
        tol: float = 0.0,
        precision: str = "mixed",
        mask_k: float | None = None,
        context_window: int = 1,
        **matching,
    ) -> None:
        super().__init__(demo_obs, feature_processor, obs_spec, device, **matching)
        if precision not in PRECISIONS:
            raise ConfigError(f"OT precision {precision!r} unknown; known: {sorted(PRECISIONS)}")
        if mask_k is not None and mask_k < 0:
            raise ConfigError(f"rewarder.mask_k must be >= 0 or null, got {mask_k}")
        if context_window < 1:
            raise ConfigError(f"rewarder.context_window must be >= 1, got {context_window}")
        self.epsilon, self.num_iters, self.tol = epsilon, num_iters, tol
        self.cost_dtype, self.kernel_dtype = PRECISIONS[precision]
        self.mask_k, self.context_window = mask_k, context_window
        self._masks: dict[tuple[int, int], torch.Tensor] = {}

    @torch.no_grad()
    def feature_rewards(self, x: torch.Tensor) -> torch.Tensor:
        """Unscaled OT rewards of each observation against each demo.

        Args:
            x: ``(T+1, f)`` target features of the agent's observations.
        Returns:
            ``(N, T+1)`` rewards ``-sum_j C_tj P_tj`` per demo.
        """
        x = x.to(self.cost_dtype)  # encoded once, not once per demo
        y = self.demo_features().to(self.cost_dtype)  # (N, T_e+1, f)
        n_demos, t_e = y.shape[:2]
        # one matrix product against every demo step, viewed as (N, T+1, T_e+1)
        cost = self.cost_fn(x, y.reshape(n_demos * t_e, -1)).view(len(x), n_demos, t_e)
        return self._sinkhorn_rewards(cost.transpose(0, 1))

    def _sinkhorn_rewards(self, cost: torch.Tensor) -> torch.Tensor:
        """``(N, T+1, T_e+1)`` costs -> ``(N, T+1)`` float32 rewards ``-sum_j C_tj P_tj``, with
        the context cost and the temporal mask where configured."""
        cost = ot.context_cost(cost, self.context_window)
        rewards = ot.sinkhorn_rewards(
            cost,
            self.epsilon,
            self.num_iters,
            tol=self.tol,
            kernel_dtype=self.kernel_dtype,
            mask=self._mask(cost.shape[-2], cost.shape[-1]),
        )
        return rewards.float()

    def _mask(self, n: int, m: int) -> torch.Tensor | None:
        """The ``(n, m)`` temporal mask (cached per shape), or None without one."""
        if self.mask_k is None:
            return None
        if (n, m) not in self._masks:
            try:
                self._masks[n, m] = ot.band_mask(n, m, self.mask_k, device=self.device)
            except ValueError as e:
                raise ConfigError(f"rewarder.mask_k: {e}") from None
        return self._masks[n, m]

    @torch.no_grad()
    def paired_rewards(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Unscaled rewards of feature sequence ``x[n]`` against demo features ``y[n]``.

        Args:
            x: ``(N, T+1, f)``; y: ``(N, T_e+1, f)``.
        Returns:
            ``(N, T+1)``.
        """
        return self._sinkhorn_rewards(self.cost_fn(x.to(self.cost_dtype), y.to(self.cost_dtype)))


class StepwiseRewarder(ClosestDemoRewarder):
    """Step-aligned trajectory matching without OT (the paper's ``cosine``/``euclidean`` reward
    ablation): ``r_t = -scale * C(o_t, e_min(t, T_e))`` against each demo, the closest demo chosen
    as for OT. Same target features, scale and refresh as :class:`OTRewarder`; no Sinkhorn."""

    mass_weighted = False  # r_t is a whole step's cost: the squash takes n = 1

    @torch.no_grad()
    def feature_rewards(self, x: torch.Tensor) -> torch.Tensor:
        """``(T+1, f)`` target features -> ``(N, T+1)`` unscaled rewards per demo."""
        y = self.demo_features()
        return self.paired_rewards(x.unsqueeze(0).expand(len(y), -1, -1), y)

    @torch.no_grad()
    def paired_rewards(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """``x[n]`` ``(N, T+1, f)`` against ``y[n]`` ``(N, T_e+1, f)``, step-aligned ->
        ``(N, T+1)``."""
        cost = self.cost_fn(x, y)
        aligned = torch.arange(x.shape[1], device=x.device).clamp_max(y.shape[1] - 1)
        index = aligned.view(1, -1, 1).expand(len(y), -1, 1)
        return -cost.gather(-1, index).squeeze(-1)
