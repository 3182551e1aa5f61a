"""The discount of the n-step returns: fixed (the paper) or scheduled on the agent's progress (ADS).

``discount_schedule=constant`` (default): ``discount`` for the whole run.

``discount_schedule=ads``: Automatic Discount Scheduling (Liu et al., ICLR 2024; their code
``IL_ADS``, ``modules/ads.py``). Early in training, rewards for matching the demo's later steps
pull the agent away from learning its first steps; ADS shortens the horizon until the agent
follows the demo's beginning. With a progress ``p`` (how many of the demo's first observations
the agent is judged to follow), the discount is

    gamma(p) = alpha ** (1 / p)        (the reward p steps ahead is weighted alpha; ADS: 0.2)

``p`` starts at ``progress_start * horizon`` (horizon: the demo's ``T_e+1`` observations) and
grows by one, at most ``max_progress_delta`` times per update, while the agent's match score on
its first ``p`` observations reaches ``int(threshold * reference score)`` (ADS: 0.9).

The progress measure (ADS's "progress recognizer"), of an episode against a demo at progress
``p``: for each of the episode's first ``p`` observations, the index of the cheapest of the
demo's first ``p`` observations (the rewarder's cost on its target features); the score is the
length of the longest strictly increasing subsequence of these indices (how many of the first
``p`` steps visit the demo's steps in the demo's order). Here:

- an episode scores against its best-matching demo; the agent's score is the
  ``agent_score_percentile`` percentile (ADS: 90) over its last ``window_episodes`` training
  episodes, updated every ``update_every_episodes`` episodes. ADS scores its eval episodes at each
  eval instead; here the evaluation stays a measurement that training never reads.
- the reference score at ``p`` is the ``ref_score_percentile`` percentile (ADS: 50) of the same
  score of every demo against every other demo, in the current target features (recomputed at
  each refresh). ADS needs two demos for it; with one, the demo against itself: ``p`` (a
  perfect match), so the agent must follow ``int(threshold * p)`` of the first ``p`` steps.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch

from rot.data.episode import Episode
from rot.errors import ConfigError
from rot.settings import Number, Settings, integer, setting

_UNIT = Number(low=0.0, high=1.0)
_PERCENTILE = Number(low=0.0, high=100.0)


def longest_increasing_subsequence(seq: Sequence[int]) -> int:
    """Length of the longest strictly increasing subsequence of ``seq`` (0 if empty);
    ``O(n log n)`` patience sorting."""
    tails: list[int] = []  # tails[k]: the smallest last element of an increasing run of k+1
    for x in seq:
        k = bisect.bisect_left(tails, x)
        if k == len(tails):
            tails.append(x)
        else:
            tails[k] = x
    return len(tails)


def match_score(cost: torch.Tensor, progress: int) -> int:
    """ADS's progress recognizer on one ``(T, T_e)`` cost matrix (agent steps x demo steps):
    the LIS of ``argmin_j cost[i, j]`` over ``i, j < progress`` (both clipped to their length)."""
    p_agent, p_demo = min(progress, cost.shape[0]), min(progress, cost.shape[1])
    nearest = cost[:p_agent, :p_demo].argmin(dim=1)
    return longest_increasing_subsequence(nearest.tolist())


class ConstantDiscount:
    """The paper's fixed ``discount`` (nothing to observe, nothing to save).

    Args:
        discount: the run's ``discount``.
        horizon: unused (every schedule takes the demos' length; see :class:`ProgressDiscount`).
    """

    def __init__(self, discount: float, horizon: int | None = None) -> None:
        self.value = float(discount)

    def observe(self, episode: Episode, rewarder) -> dict[str, float]:
        return {}

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


@dataclass
class ADSSettings(Settings):
    """ADS's constants (Liu et al. 2024), and the two of ours that score training episodes."""

    alpha: float = setting(
        0.2, "the weight of the reward p steps ahead (ADS: 0.2)", Number(0.0, 1.0, open_low=True)
    )
    threshold: float = setting(
        0.9, "advance once the agent scores int(threshold * reference) (ADS: 0.9)", _UNIT
    )
    progress_start: float = setting(
        0.2, "the first progress, as a fraction of the demo's length (ADS: 0.2)", _UNIT
    )
    max_progress_delta: int = setting(
        5, "the most steps progress advances per update (ADS: 5)", integer(1)
    )
    agent_score_percentile: float = setting(
        90.0, "the percentile over the recent episodes' scores (ADS: 90)", _PERCENTILE
    )
    ref_score_percentile: float = setting(
        50.0, "the percentile over the demo-vs-demo scores (ADS: 50)", _PERCENTILE
    )
    window_episodes: int = setting(
        10, "ours: the recent training episodes scored (ADS scores its evals)", integer(1)
    )
    update_every_episodes: int = setting(
        10, "ours: progress is updated after this many training episodes", integer(1)
    )

    prefix: ClassVar[str] = "discount_schedule"


class ProgressDiscount:
    """ADS's discount ``alpha ** (1 / p)`` on the agent's progress ``p`` (module docstring).

    Args:
        discount: the run's ``discount``, unused: ADS sets its own.
        horizon: the most demo observations progress can reach (``T_e + 1``); None when the
            rewarder matches no demo trajectory (ADS cannot measure progress then).
        settings: ADS's constants (:class:`ADSSettings`), default: ADS's;
        overrides: settings by name (what ``_target_`` passes from
            ``cfgs/discount_schedule/ads.yaml``).
    """

    settings_class = ADSSettings

    def __init__(
        self,
        discount: float,
        horizon: int | None,
        settings: ADSSettings | None = None,
        **overrides: Any,
    ) -> None:
        s = self.settings = ADSSettings.of(settings, **overrides)
        if horizon is None:
            raise ConfigError(
                "discount_schedule=ads measures progress in the rewarder's cost against the "
                "demos: it needs a trajectory-matching rewarder (sinkhorn_*, temporal_*, "
                "context_cost, cosine, euclidean, otr)"
            )
        if horizon < 1:
            raise ConfigError(f"ADS needs demos of at least one observation, got {horizon}")
        self.horizon = int(horizon)
        self.progress = max(1, min(self.horizon, int(s.progress_start * self.horizon)))
        self.costs: deque[torch.Tensor] = deque(maxlen=s.window_episodes)  # (N, T+1, T_e+1)
        self.episodes_since_update = 0
        self._reference: np.ndarray | None = None  # (horizon,) score per progress, 1-based
        self._reference_refreshes = -1  # the target refresh it was computed for
        self.last_metrics: dict[str, float] = {}

    @property
    def value(self) -> float:
        """The discount now: ``alpha ** (1 / progress)``."""
        return math.exp(math.log(self.settings.alpha) / self.progress)

    def agent_score(self, progress: int) -> float:
        """The percentile over the window's episodes of each one's best score over the demos."""
        best = [max(match_score(c, progress) for c in per_demo) for per_demo in self.costs]
        return float(np.percentile(best, self.settings.agent_score_percentile))

    def reference_scores(self, demo_costs: torch.Tensor) -> np.ndarray:
        """``(horizon,)``: at index ``p - 1``, the percentile over ordered demo pairs ``(a, b)``,
        ``a != b``, of ``match_score(demo_costs[a, b], p)``; ``p`` itself with one demo.

        Args:
            demo_costs: ``(N, N, T_e+1, T_e+1)`` cost of demo ``a``'s steps against demo ``b``'s.
        """
        n = demo_costs.shape[0]
        progress = np.arange(1, self.horizon + 1)
        if n == 1:
            return progress.astype(np.float64)
        scores = [
            [match_score(demo_costs[a, b], int(p)) for p in progress]
            for a in range(n)
            for b in range(n)
            if a != b
        ]
        return np.percentile(
            np.asarray(scores, np.float64), self.settings.ref_score_percentile, axis=0
        )

    def observe(self, episode: Episode, rewarder) -> dict[str, float]:
        """Score a finished training episode (after the rewarder relabelled it); every
        ``update_every_episodes`` episodes, advance the progress. Returns ``ads/`` metrics."""
        self.costs.append(rewarder.episode_costs(episode).float().cpu())
        if self._reference is None or self._reference_refreshes != rewarder.num_refreshes:
            self._reference = self.reference_scores(rewarder.demo_pair_costs().float().cpu())
            self._reference_refreshes = rewarder.num_refreshes
        self.episodes_since_update += 1
        if self.episodes_since_update >= self.settings.update_every_episodes:
            self.episodes_since_update = 0
            self.last_metrics = self._advance()
        return {
            "ads/progress": float(self.progress),
            "ads/discount": self.value,
            **self.last_metrics,
        }

    def _advance(self) -> dict[str, float]:
        """ADS's update: one step at a time, at most ``max_progress_delta`` steps, each while
        the agent's score at the current progress reaches the bar."""
        assert self._reference is not None  # set by observe
        for _ in range(self.settings.max_progress_delta):
            score = self.agent_score(self.progress)
            reference = float(self._reference[self.progress - 1])
            if self.progress < self.horizon and score >= int(self.settings.threshold * reference):
                self.progress += 1
            else:
                break
        return {"ads/match_score": score, "ads/ref_score": reference}

    def state_dict(self) -> dict:
        return {
            "progress": self.progress,
            "episodes_since_update": self.episodes_since_update,
            "costs": list(self.costs),
            "last_metrics": dict(self.last_metrics),
        }

    def load_state_dict(self, state: dict) -> None:
        self.progress = int(state["progress"])
        self.episodes_since_update = int(state["episodes_since_update"])
        self.costs.clear()
        self.costs.extend(state["costs"])
        self.last_metrics = dict(state["last_metrics"])
        self._reference = None  # recomputed from the restored target at the next episode


@dataclass
class ConstantNode:
    """The Hydra schema of ``cfgs/discount_schedule/constant.yaml``."""

    _target_: str = "rot.training.discount_schedules.ConstantDiscount"


@dataclass
class ADSNode(ADSSettings):
    """The Hydra schema of ``cfgs/discount_schedule/ads.yaml``."""

    _target_: str = "rot.training.discount_schedules.ProgressDiscount"


SCHEMAS = {"constant": ConstantNode, "ads": ADSNode}
"""``cfgs/discount_schedule/<name>.yaml``'s schema, stored as ``<name>_schema``."""
