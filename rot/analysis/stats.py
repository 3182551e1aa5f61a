"""Statistics that can rank methods from a handful of runs (Agarwal et al., NeurIPS 2021, through
the ``rliable`` package) and the BC -> RL handoff metric.

- Interquartile mean (IQM) over all runs of all tasks, with a 95% stratified-bootstrap confidence
  interval (runs resampled within each task).
- Probability of improvement ``P(X > Y)`` of one method over another (Mann-Whitney per task,
  averaged over tasks), with its bootstrap CI.
- Performance profiles: the fraction of runs scoring above ``tau``, for every ``tau``.
- The handoff drop of one run: ``max over evals after the first actor update of (BC score - eval
  score)``, where the BC score is the run's frame-0 eval (the BC checkpoint before any update).
  Negative: the run never fell below its BC start.

Scores are arrays ``(num_runs, num_tasks)``: one row per seed, one column per task.
"""

from __future__ import annotations

import contextlib
import warnings

import numpy as np

CONFIDENCE = 0.95


def handoff_drop(frames: np.ndarray, values: np.ndarray, first_update_frame: int) -> float:
    """``max_{k: frames[k] > first_update_frame} (values[frame 0] - values[k])``.

    Args:
        frames: ``(K,)`` eval frames, the first one 0 (the BC start).
        values: ``(K,)`` eval scores.
        first_update_frame: the frame of the first actor update (``num_seed_frames``).
    Returns:
        the largest drop below the BC start (NaN if the curve has no frame-0 eval or no eval
        after the first update).
    """
    frames, values = np.asarray(frames), np.asarray(values, dtype=np.float64)
    start = np.flatnonzero(frames == 0)
    after = frames > first_update_frame
    if len(start) == 0 or not after.any():
        return float("nan")
    return float(np.max(values[start[0]] - values[after]))


def paired_comparison(
    a: np.ndarray, b: np.ndarray, tie: float = 0.005, reps: int = 2000, seed: int = 0
) -> dict[str, float]:
    """Two methods on the same (task, seed) pairs (the same BC start): wins, losses and ties of
    ``a`` over ``b`` (``|a - b| <= tie`` is a tie), the mean difference ``a - b`` with its 95%
    bootstrap CI over pairs, and the two-sided Wilcoxon signed-rank p-value (ties dropped).

    Args:
        a, b: ``(num_pairs,)`` scores, pair ``i`` of ``a`` against pair ``i`` of ``b``.
    """
    from scipy.stats import wilcoxon

    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 1 or len(a) == 0:
        raise ValueError(
            f"paired scores need the same non-empty (pairs,) shape: {a.shape}, {b.shape}"
        )
    d = a - b
    means = _rng(seed).choice(d, size=(reps, len(d)), replace=True).mean(1)
    low, high = np.quantile(means, [(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2])
    untied = d[np.abs(d) > tie]
    p = float(wilcoxon(untied).pvalue) if len(untied) else 1.0
    return {
        "pairs": float(len(d)),
        "wins": float((d > tie).sum()),
        "losses": float((d < -tie).sum()),
        "ties": float((np.abs(d) <= tie).sum()),
        "mean_diff": float(d.mean()),
        "low": float(low),
        "high": float(high),
        "wilcoxon_p": p,
    }


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean of every entry of ``scores`` ``(num_runs, num_tasks)``."""
    from rliable import metrics

    return float(metrics.aggregate_iqm(np.asarray(scores, dtype=np.float64)))


def _rng(seed: int):
    return np.random.RandomState(seed)


@contextlib.contextmanager
def _seeded_bootstrap(seed: int):
    """rliable 1.2's stratified bootstrap draws its resamples from numpy's *global* RNG
    (``np.random.choice`` in ``StratifiedBootstrap.update_indices``), whatever ``random_state``
    it is given: seed the global RNG for the call (and restore it after), so that the tables are
    reproducible. arch's warning that ``random_state`` will change is silenced."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=FutureWarning, module="arch")
            yield
    finally:
        np.random.set_state(state)


def mean_ci(values: np.ndarray, reps: int = 2000, seed: int = 0) -> tuple[np.ndarray, ...]:
    """Mean over runs and its 95% percentile-bootstrap CI, per column.

    Args:
        values: ``(num_runs, F)``.
    Returns:
        ``(mean (F,), low (F,), high (F,))``; with one run the CI is the value itself.
    """
    values = np.asarray(values, dtype=np.float64)
    rng = np.random.default_rng(seed)
    idx = rng.integers(len(values), size=(reps, len(values)))
    boot = values[idx].mean(1)  # (reps, F)
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(boot, [tail, 100 - tail], axis=0)
    return values.mean(0), low, high


def iqm_with_ci(
    score_dict: dict[str, np.ndarray], reps: int = 2000, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """``{method: (IQM, CI low, CI high)}``, 95% stratified bootstrap over runs within tasks.

    Args:
        score_dict: ``{method: (num_runs, num_tasks)}`` (runs may differ between methods).
        reps: bootstrap resamples; seed: the bootstrap's RNG seed (tables are reproducible).
    """
    from rliable import library as rly
    from rliable import metrics

    def aggregate(x):
        return np.array([metrics.aggregate_iqm(x)])

    scores = {k: np.asarray(v, dtype=np.float64) for k, v in score_dict.items()}
    with _seeded_bootstrap(seed):
        points, cis = rly.get_interval_estimates(
            scores,
            aggregate,
            reps=reps,
            confidence_interval_size=CONFIDENCE,
            random_state=_rng(seed),
        )
    return {k: (float(points[k][0]), float(cis[k][0, 0]), float(cis[k][1, 0])) for k in scores}


def probability_of_improvement(
    x: np.ndarray, y: np.ndarray, reps: int = 2000, seed: int = 0
) -> tuple[float, float, float]:
    """``P(X > Y)`` (ties count 1/2) with its 95% bootstrap CI: ``(p, low, high)``.

    Args:
        x, y: ``(runs_x, num_tasks)`` and ``(runs_y, num_tasks)``, the same tasks in the same
            column order.
    """
    from rliable import library as rly
    from rliable import metrics

    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"x has {x.shape[1]} tasks, y {y.shape[1]}: compare on the same tasks")
    with _seeded_bootstrap(seed):
        points, cis = rly.get_interval_estimates(
            {"pair": (x, y)},
            metrics.probability_of_improvement,
            reps=reps,
            confidence_interval_size=CONFIDENCE,
            random_state=_rng(seed),
        )
    point, ci = np.ravel(points["pair"]), np.ravel(cis["pair"])
    return float(point[0]), float(ci[0]), float(ci[1])


def performance_profile(
    score_dict: dict[str, np.ndarray], taus: np.ndarray, reps: int = 2000, seed: int = 0
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Fraction of runs with score > tau for each tau ``(len(taus),)``, and its 95% CI
    ``(2, len(taus))``, per method."""
    from rliable import library as rly

    scores = {k: np.asarray(v, dtype=np.float64) for k, v in score_dict.items()}
    with _seeded_bootstrap(seed):  # rliable's profile bootstrap draws from numpy's global RNG
        return rly.create_performance_profile(scores, np.asarray(taus), reps=reps)


def iqm_curve(
    stacked: np.ndarray, reps: int = 1000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IQM and its 95% CI at every eval frame.

    Args:
        stacked: ``(num_runs, num_tasks, num_frames)`` scores.
    Returns:
        ``(iqm (F,), low (F,), high (F,))``.
    """
    from rliable import library as rly
    from rliable import metrics

    stacked = np.asarray(stacked, dtype=np.float64)

    def per_frame(x):
        return np.array([metrics.aggregate_iqm(x[..., f]) for f in range(x.shape[-1])])

    with _seeded_bootstrap(seed):
        points, cis = rly.get_interval_estimates(
            {"m": stacked},
            per_frame,
            reps=reps,
            confidence_interval_size=CONFIDENCE,
            random_state=_rng(seed),
        )
    return points["m"], cis["m"][0], cis["m"][1]
