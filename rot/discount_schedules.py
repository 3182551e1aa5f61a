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

import numpy as np
import torch

from rot.episode import Episode
from rot.errors import ConfigError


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
    """The paper's fixed ``discount`` (nothing to observe, nothing to save)."""

    def __init__(self, discount: float) -> None:
        self.value = float(discount)

    def observe(self, episode: Episode, rewarder) -> dict[str, float]:
        return {}

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class ProgressDiscount:
    """ADS's discount ``alpha ** (1 / p)`` on the agent's progress ``p`` (module docstring).

    Args:
        horizon: the most demo observations progress can reach (``T_e + 1``).
        alpha: the weight of the reward ``p`` steps ahead (ADS: 0.2).
        threshold: the agent advances once it scores ``int(threshold * reference)`` (ADS: 0.9).
        progress_start: the first progress, as a fraction of ``horizon`` (ADS: 0.2).
        max_progress_delta: the most steps progress advances per update (ADS: 5).
        agent_score_percentile: the percentile over recent episodes of their scores (ADS: 90).
        ref_score_percentile: the percentile over demo pairs of their scores (ADS: 50).
        window_episodes: how many recent training episodes are scored.
        update_every_episodes: progress is updated after this many episodes.
    """

    def __init__(
        self,
        horizon: int,
        alpha: float,
        threshold: float,
        progress_start: float,
        max_progress_delta: int,
        agent_score_percentile: float,
        ref_score_percentile: float,
        window_episodes: int,
        update_every_episodes: int,
    ) -> None:
        if horizon < 1:
            raise ConfigError(f"ADS needs demos of at least one observation, got {horizon}")
        self.horizon = int(horizon)
        self.alpha, self.threshold = float(alpha), float(threshold)
        self.max_progress_delta = int(max_progress_delta)
        self.agent_score_percentile = float(agent_score_percentile)
        self.ref_score_percentile = float(ref_score_percentile)
        self.update_every_episodes = int(update_every_episodes)
        self.progress = max(1, min(self.horizon, int(progress_start * self.horizon)))
        self.costs: deque[torch.Tensor] = deque(maxlen=int(window_episodes))  # (N, T+1, T_e+1)
        self.episodes_since_update = 0
        self._reference: np.ndarray | None = None  # (horizon,) score per progress, 1-based
        self._reference_refreshes = -1  # the target refresh it was computed for
        self.last_metrics: dict[str, float] = {}

    @property
    def value(self) -> float:
        """The discount now: ``alpha ** (1 / progress)``."""
        return math.exp(math.log(self.alpha) / self.progress)

    def agent_score(self, progress: int) -> float:
        """The percentile over the window's episodes of each one's best score over the demos."""
        best = [max(match_score(c, progress) for c in per_demo) for per_demo in self.costs]
        return float(np.percentile(best, self.agent_score_percentile))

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
        return np.percentile(np.asarray(scores, np.float64), self.ref_score_percentile, axis=0)

    def observe(self, episode: Episode, rewarder) -> dict[str, float]:
        """Score a finished training episode (after the rewarder relabelled it); every
        ``update_every_episodes`` episodes, advance the progress. Returns ``ads/`` metrics."""
        self.costs.append(rewarder.episode_costs(episode).float().cpu())
        if self._reference is None or self._reference_refreshes != rewarder.num_refreshes:
            self._reference = self.reference_scores(rewarder.demo_pair_costs().float().cpu())
            self._reference_refreshes = rewarder.num_refreshes
        self.episodes_since_update += 1
        if self.episodes_since_update >= self.update_every_episodes:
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
        for _ in range(self.max_progress_delta):
            score = self.agent_score(self.progress)
            reference = float(self._reference[self.progress - 1])
            if self.progress < self.horizon and score >= int(self.threshold * reference):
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


DISCOUNT_SCHEDULES = ("constant", "ads")
