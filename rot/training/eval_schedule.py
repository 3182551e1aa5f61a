"""When a run evaluates, when it may stop early, and the scores read off its eval curve.

Every eval of a run plays the same fixed episodes (``num_eval_episodes`` of them, the eval env's
RNG restored each time), so a curve is flat until the first update by construction.

- **Regular evals** every ``eval_every_frames`` frames from frame 0.
- **Dense evals** around the handoff: every ``dense_eval_every_frames`` frames for the first
  ``dense_eval_frames`` frames after ``num_seed_frames`` (the first update). An update is every
  ``agent_update_every_steps`` agent steps, i.e. every 4 frames with action repeat 2, so a
  1000-frame spacing resolves 250 updates (500 with ``update_repeat=2``: the clock is frames,
  not updates); the collapses of RESULTS 7.1 happen near update 125.
  Dense evals are flagged (``eval/dense``); the early stop and the last-k score read regular ones.
- **Early stop** (``early_stop_threshold``): once ``early_stop_evals`` consecutive regular evals
  have ``early_stop_metric >= threshold`` (the evals before the first update count once: they
  play the same policy; a dense eval below it breaks the streak), the run ends at the next
  episode boundary; the streak's first eval is the run's *frames to target* (the paper's Table 3
  "frames to 90%"). :func:`first_sustained` reads the same off a logged curve.
- **Last-k score**: the mean of the last ``k`` evals, taken backwards from the last one, each at
  least ``min_gap`` frames before the one after it (so the final eval, a few frames after the
  regular one at ``num_train_frames``, does not count twice).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rot.errors import ConfigError


@dataclass(frozen=True)
class EvalSchedule:
    """The frames at which a run evaluates.

    Args:
        every_frames: regular spacing (frame 0 included).
        dense_start: the first update's frame (``num_seed_frames``).
        dense_every: the dense spacing; 0: no dense evals.
        dense_frames: how many frames after ``dense_start`` the dense evals cover.
    """

    every_frames: int
    dense_start: int = 0
    dense_every: int = 0
    dense_frames: int = 0

    def __post_init__(self) -> None:
        if self.every_frames < 1:
            raise ConfigError(f"eval_every_frames must be an integer >= 1, got {self.every_frames}")
        if self.dense_every < 0 or self.dense_frames < 0:
            raise ConfigError(
                "dense_eval_every_frames and dense_eval_frames must be >= 0, got "
                f"{self.dense_every} and {self.dense_frames}"
            )

    def is_dense(self, frame: int) -> bool:
        """Whether ``frame`` (a scheduled frame) is a dense eval, not a regular one."""
        return frame % self.every_frames != 0

    def next_after(self, frame: int) -> int:
        """The first scheduled frame strictly after ``frame``."""
        regular = (frame // self.every_frames + 1) * self.every_frames
        if self.dense_every <= 0 or self.dense_frames <= 0:
            return regular
        k = max(1, (frame - self.dense_start) // self.dense_every + 1)
        dense = self.dense_start + k * self.dense_every
        if dense > self.dense_start + self.dense_frames:
            return regular
        return min(regular, dense)

    def frames_until(self, end: int) -> list[int]:
        """Every scheduled frame in ``[0, end]`` (for tests and plans)."""
        frames, frame = [0], 0
        while (frame := self.next_after(frame)) <= end:
            frames.append(frame)
        return frames


Curve = Sequence[float] | np.ndarray  # an eval curve's frames or values, (K,)


def first_sustained(
    frames: Curve,
    values: Curve,
    threshold: float,
    count: int,
    dense: Sequence[bool] | np.ndarray | None = None,
    seed_frames: float = 0,
) -> float | None:
    """A run's frames to target from its eval curve, by :class:`EarlyStop`'s rule: the first
    frame of the first streak of evals ``>= threshold`` holding ``count`` counted evals; None if
    none. ``dense``: which evals are dense (default: none); ``seed_frames``: the first update."""
    stop = EarlyStop("value", threshold, count)
    for i, (frame, value) in enumerate(zip(frames, values, strict=True)):
        is_dense = bool(dense[i]) if dense is not None else False
        if stop.observe(int(frame), {"value": float(value)}, is_dense, frame <= seed_frames):
            assert stop.target_frame is not None
            return float(stop.target_frame)
    return None


def last_k_score(frames: Curve, values: Curve, k: int = 3, min_gap: float = 2500) -> float:
    """Mean of the last ``k`` evals, each at least ``min_gap`` frames before the next one taken
    (walking back from the last eval); fewer than ``k`` if the run has fewer such evals."""
    if len(values) == 0:
        return math.nan
    taken = [len(values) - 1]
    for i in range(len(values) - 2, -1, -1):
        if len(taken) == k:
            break
        if frames[taken[-1]] - frames[i] >= min_gap:
            taken.append(i)
    return float(sum(values[i] for i in taken) / len(taken))


class EarlyStop:
    """Stops a run once its policy has held ``threshold`` on ``metric`` over ``count`` evals.

    A streak is a run of consecutive evals (dense ones too) at or above the threshold; any eval
    below it ends the streak. Counted in it: regular evals, where the evals before the first
    update count once (they evaluate the same BC policy, so they are one measurement). The run
    stops when a streak holds ``count`` counted evals; its first frame is the frames to target.

    Args:
        metric: the eval metric (e.g. ``eval/success_rate``).
        threshold: the target; None: never stop.
        count: how many counted evals the streak needs.
    """

    def __init__(self, metric: str, threshold: float | None, count: int = 3) -> None:
        if count < 1:
            raise ConfigError(f"early_stop_evals must be an integer >= 1, got {count}")
        self.metric, self.threshold, self.count = metric, threshold, int(count)
        self.streak = 0  # counted evals in the current streak
        self.first_frame: int | None = None  # the current streak's first eval
        self.counted_start = False  # the streak counted a before-the-updates eval already
        self.target_frame: int | None = None  # set once a streak reached ``count``

    @property
    def stopped(self) -> bool:
        return self.target_frame is not None

    def observe(
        self, frame: int, metrics: dict[str, float], dense: bool, before_updates: bool
    ) -> bool:
        """Read one eval at ``frame``; True once the run should stop."""
        if self.threshold is None or self.stopped:
            return self.stopped
        if self.metric not in metrics:
            raise ConfigError(
                f"early_stop_metric={self.metric!r} is not an eval metric of this run; "
                f"it has {sorted(metrics)}"
            )
        if not metrics[self.metric] >= self.threshold:  # NaN ends a streak too
            self.streak, self.first_frame, self.counted_start = 0, None, False
            return False
        if self.first_frame is None:
            self.first_frame = int(frame)
        if dense or (before_updates and self.counted_start):
            return False
        self.streak += 1
        self.counted_start |= before_updates
        if self.streak >= self.count:
            self.target_frame = self.first_frame
        return self.stopped

    def state_dict(self) -> dict:
        return {
            "streak": self.streak,
            "first_frame": self.first_frame,
            "counted_start": self.counted_start,
            "target_frame": self.target_frame,
        }

    def load_state_dict(self, state: dict) -> None:
        self.streak = int(state["streak"])
        self.first_frame = state["first_frame"]
        self.counted_start = bool(state["counted_start"])
        self.target_frame = state["target_frame"]
