"""Sinkhorn OT rewarder: relabels a finished episode against the closest expert demo.

Sits between episode and replay (paper Algorithm 1): it reads the episode's observations through a
*target* copy of the agent's feature processor, computes one batched Sinkhorn over all demos, and
returns the per-step rewards of the demo whose total reward is highest.

The later works' changes are settings of the same rewarder (``benchmarks/RESULTS.md`` 9):
``mask_k`` and ``context_window`` (TemporalOT), ``top_k`` and ``squash`` (OTR).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from rot import ot
from rot.data.episode import Episode
from rot.errors import ConfigError
from rot.rewarders.base import RewarderContext
from rot.rewarders.scale import SCALE_RULES, RewardScale
from rot.rewarders.squash import SQUASHES, RewardSquash
from rot.rewarders.target import DemoFeatureRewarder, TargetSettings
from rot.settings import NON_NEGATIVE, Number, OneOf, integer, positive, setting

COSTS = {"cosine": ot.cosine_cost, "euclidean": ot.euclidean_cost}
# precision: (dtype of the costs and potentials, dtype of the Sinkhorn kernel iterations)
PRECISIONS = {
    "mixed": (torch.float64, torch.float32),
    "float64": (torch.float64, torch.float64),
    "float32": (torch.float32, torch.float32),
}


_BOOL = OneOf((True, False))


@dataclass
class MatchingSettings(TargetSettings):
    """The keys of every trajectory-matching reward (:class:`ClosestDemoRewarder`): the cost,
    the scale rule (``rot/rewarders/scale.py``) and the later works' aggregation and squash."""

    cost: str = setting(
        "cosine", "the cost between features: cosine or euclidean", OneOf(tuple(COSTS))
    )
    scale_rule: str = setting(
        "null_reference",
        "the reward scale: null_reference (scale_factor / |return of a demo's first observation "
        "held still|, the default), first_episode (the paper: scale_factor / |first episode's "
        "return|) or fixed (scale)",
        OneOf(SCALE_RULES),
    )
    scale: float = setting(1.0, "the fixed rule's scale; the other rules' fallback", positive())
    scale_factor: float = setting(
        10.0,
        "c, the magnitude a rule's reference return is mapped to (the suites set it)",
        positive(),
    )
    scale_cap: float | None = setting(
        None, "an upper bound on any rule's scale", positive(nullable=True)
    )
    scale_counts_first_obs: bool = setting(
        False, "first_episode: count o_0's reward too (the 2022 code; method=rot_paper)", _BOOL
    )
    top_k: int = setting(
        1, "OTR: the mean reward over the k closest demos; 1: the closest (ROT)", integer(1)
    )
    squash: str | None = setting(
        None,
        "OTR: exp, r -> squash_alpha * exp(squash_beta * n/d * r), replaces the scale; null: none",
        OneOf(SQUASHES),
    )
    squash_alpha: float = setting(5.0, "the squashed reward's maximum (OTR: 5)", positive())
    squash_beta: float = setting(5.0, "the squash's slope (OTR: 5)", positive())
    squash_per_dim: bool = setting(
        True, "OTR's normalize_by_atom: the slope over the feature dimension d", _BOOL
    )


class ClosestDemoRewarder(DemoFeatureRewarder):
    """Base of the trajectory-matching rewards: each episode is scored against every demo in the
    target features, and the demo with the highest total gives its per-step rewards, scaled by
    a scale rule (``rot/rewarders/scale.py``). Subclasses say how an episode is scored against
    the demos (:meth:`feature_rewards`, :meth:`paired_rewards`).

    Args:
        context: the run's demos ``(N, T_e+1, *obs_shape)`` as the agent sees them (features, or
            frame-stacked uint8 pixels), the agent's online ``f_phi`` (encoder + trunk; a frozen
            target copy is taken now and refreshed every ``target_update_frames`` frames), the
            observations and the device.
        settings: :class:`MatchingSettings` (a subclass's ``settings_class``), default: the
            defaults; overrides: settings by name (what ``_target_`` passes). ``top_k``
            averages the rewards of the ``top_k`` demos with the highest totals; ``squash=exp``
            makes each demo's rewards ``squash_alpha * exp(squash_beta * n / d * r)``
            (``rot/rewarders/squash.py``) before the demos are ranked and replaces the scale
            (the replay's scale is 1).
    """

    settings_class: ClassVar[type[MatchingSettings]] = MatchingSettings
    settings: MatchingSettings

    def __init__(
        self, context: RewarderContext, settings: MatchingSettings | None = None, **overrides: Any
    ) -> None:
        super().__init__(context, settings, **overrides)
        s = self.settings
        num_demos = len(self.demo_obs)
        if not s.top_k <= num_demos:
            raise ConfigError(
                f"rewarder.top_k must be between 1 and the number of demos ({num_demos}), "
                f"got {s.top_k}"
            )
        self.cost_fn = COSTS[s.cost]
        self.squash = RewardSquash(s.squash, s.squash_alpha, s.squash_beta, s.squash_per_dim)
        scale_rule, scale = s.scale_rule, s.scale
        if self.squash.enabled:  # the squash sets the reward's size: no scale on top of it
            scale_rule, scale = "fixed", 1.0
        self.reward_scale = RewardScale(scale_rule, s.scale_factor, scale, s.scale_cap)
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

    def demo_rewards(self, x: torch.Tensor) -> torch.Tensor:
        """``(T+1, f)`` target features of an episode -> ``(N, T+1)`` unscaled rewards against
        each demo, squashed where ``squash`` is set: what :meth:`relabel` ranks the demos by."""
        per_demo = self.feature_rewards(x)
        return self.squash(per_demo, self.demo_features().shape[-1], self.mass_weighted)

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
        in the target features (ADS's progress measure reads it:
        ``rot/training/discount_schedules.py``).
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
        per_demo = self.demo_rewards(self.episode_features(episode))  # (N, T+1)
        totals = per_demo[:, 1:].sum(-1)
        chosen = torch.argsort(totals, descending=True, stable=True)[
            : self.settings.top_k
        ]  # closest 1st
        best = int(chosen[0])
        aggregated = per_demo[chosen, 1:].mean(0)
        raw = aggregated.cpu().numpy().astype(np.float32)
        if not np.all(np.isfinite(raw)):
            bad = int((~np.isfinite(raw)).sum())
            raise FloatingPointError(f"OT rewards are not finite ({bad} of {len(raw)})")
        self._set_scale(
            per_demo[chosen].mean(0) if self.settings.scale_counts_first_obs else aggregated
        )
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


@dataclass
class OTSettings(MatchingSettings):
    """The Sinkhorn plan's keys (paper Table 1) and TemporalOT's (Fu et al. 2024)."""

    epsilon: float = setting(0.01, "the entropic regularizer (paper Table 1: 0.01)", positive())
    num_iters: int = setting(100, "Sinkhorn iterations (paper: 100)", integer(1))
    tol: float = setting(
        0.0, "> 0: stop once the column marginals are within tol (relative)", NON_NEGATIVE
    )
    precision: str = setting(
        "mixed",
        "mixed (float64 costs, float32 kernel iterations: ~1e-7 from float64), float64 or float32",
        OneOf(tuple(PRECISIONS)),
    )
    mask_k: float | None = setting(
        None,
        "TemporalOT: the plan restricted to |i T_e/T - j| <= mask_k (theirs: 10); null: none",
        Number(low=0.0, nullable=True),
    )
    context_window: int = setting(
        1,
        "TemporalOT: the cost averaged over the next w step pairs (theirs: 3); 1: none",
        integer(1),
    )


class OTRewarder(ClosestDemoRewarder):
    """Entropic-OT trajectory matching reward (paper Eq. 4): per demo, one Sinkhorn plan between
    the episode's and the demo's target features, ``r_t = -sum_j C_tj P_tj``.

    Its settings (:class:`OTSettings`), besides :class:`ClosestDemoRewarder`'s: ``epsilon``,
    ``num_iters`` (Sinkhorn); ``tol`` stops the iterations early once the column marginals are
    within ``tol`` (relative; 0 runs all ``num_iters``); ``precision`` ``mixed`` (costs and
    potentials in float64, iterations on a float32 kernel: rewards within ~1e-7 of all-float64),
    ``float64``, or ``float32`` (costs rounded before the exponential: ~1e-4 off on unconverged
    plans); ``mask_k``, TemporalOT's temporal mask: the plan restricted, exactly, to
    ``|i T_e/T - j| <= mask_k`` (:func:`rot.ot.band_mask`; None: no mask, ROT; theirs: 10);
    ``context_window``, TemporalOT's context cost: a pair's cost averaged over the
    ``context_window`` pairs that follow (:func:`rot.ot.context_cost`), for the plan and the
    reward (1: the plain cost, ROT; theirs: 3).
    """

    settings_class = OTSettings
    settings: OTSettings

    def __init__(
        self, context: RewarderContext, settings: OTSettings | None = None, **overrides: Any
    ) -> None:
        super().__init__(context, settings, **overrides)
        self.cost_dtype, self.kernel_dtype = PRECISIONS[self.settings.precision]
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
        s = self.settings
        cost = ot.context_cost(cost, s.context_window)
        rewards = ot.sinkhorn_rewards(
            cost,
            s.epsilon,
            s.num_iters,
            tol=s.tol,
            kernel_dtype=self.kernel_dtype,
            mask=self._mask(cost.shape[-2], cost.shape[-1]),
        )
        return rewards.float()

    def _mask(self, n: int, m: int) -> torch.Tensor | None:
        """The ``(n, m)`` temporal mask (cached per shape), or None without one."""
        k = self.settings.mask_k
        if k is None:
            return None
        if (n, m) not in self._masks:
            try:
                self._masks[n, m] = ot.band_mask(n, m, k, device=self.device)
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


@dataclass
class OTNode(OTSettings):
    """The Hydra schema of ``cfgs/rewarder/sinkhorn_*.yaml`` (and the presets built on them)."""

    _target_: str = "rot.rewarders.OTRewarder"


@dataclass
class StepwiseNode(MatchingSettings):
    """The Hydra schema of ``cfgs/rewarder/cosine.yaml`` and ``euclidean.yaml``."""

    _target_: str = "rot.rewarders.StepwiseRewarder"
