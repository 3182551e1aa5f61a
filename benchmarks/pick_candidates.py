"""Issue 27's pilot: every arm's worst and median handoff drop and last-3 IQM, and the 1-2
candidates the rule of RESULTS 10.3 (written before the pilot ran) names for the matrix.

    python benchmarks/pick_candidates.py benchmarks/results/levers_pilot/evals.csv --baseline rot

The rule, as code (:func:`pick`):
1. eligible: worst drop <= 0.1;
2. fewer than 2 eligible: fill with the arms whose worst drop is below the baseline's, in
   increasing order of worst drop, while their last-3 IQM >= the baseline's - 0.05;
3. candidates: the eligible arms with the two highest last-3 IQMs;
4. ties (to 2 decimals), in step 2's order and in step 3's, go to the cheaper arm
   (``--cost arm=c``: RESULTS 10.4's GFLOP per update; an arm without one: last).

No candidate is named while the CSV is partial: every arm of ``--arms`` must be in it with
``--runs`` runs (the pilot commits its finished runs as they come, so ``runs/`` can be lost
between sessions; :func:`partial`). The table holds the complete arms only.

With ``--ema GROUP_EMA`` also the EMA eval actor's effect on the same runs (``tidy_results.py
--split rot=live_:rot_ema``): the jitter (mean |change| between consecutive regular evals after
the first update) and the lag (mean EMA - live over those evals) of each.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

WORST_DROP, SLACK = 0.1, 0.05


def arm_stats(runs, reps: int = 2000) -> dict[str, dict[str, float]]:
    """Per arm: runs, worst and median drop, last-3 IQM with its CI, final IQM."""
    from rot.analysis import ranking, stats

    _, last3 = ranking.score_matrices(runs)
    _, final = ranking.score_matrices(runs, score="final")
    drops: dict[str, list[float]] = defaultdict(list)
    for r in ranking.online_runs(runs):
        drops[r.method].append(stats.handoff_drop(r.frames, r.values, r.first_update_frame))
    out = {}
    for arm, scores in last3.items():
        point, low, high = stats.iqm_with_ci({arm: scores}, reps)[arm]
        d = np.array(drops[arm])
        out[arm] = {
            "runs": float(scores.size),
            "worst_drop": float(np.nanmax(d)),
            "median_drop": float(np.nanmedian(d)),
            "last3": point,
            "last3_low": low,
            "last3_high": high,
            "final": stats.iqm(final[arm]),
        }
    return out


def pick(table: dict[str, dict[str, float]], baseline: str, cost: dict[str, float]) -> list[str]:
    """The rule of the module docstring: up to two candidate arms (never the baseline)."""
    arms = [a for a in table if a != baseline]
    eligible = [a for a in arms if table[a]["worst_drop"] <= WORST_DROP]
    if len(eligible) < 2:
        base = table[baseline]
        fill = sorted(  # rule 4 here too: a drop equal to 2 decimals goes to the cheaper arm
            (a for a in arms if a not in eligible and table[a]["worst_drop"] < base["worst_drop"]),
            key=lambda a: (round(table[a]["worst_drop"], 2), cost.get(a, np.inf)),
        )
        for a in fill:
            if len(eligible) >= 2:
                break
            if table[a]["last3"] >= base["last3"] - SLACK:
                eligible.append(a)

    def key(a: str) -> tuple[float, float]:
        return (-round(table[a]["last3"], 2), cost.get(a, np.inf))

    return sorted(eligible, key=key)[:2]


def run_counts(runs) -> dict[str, int]:
    """Runs per arm: its distinct (task, seed) pairs."""
    pairs: dict[str, set] = defaultdict(set)
    for r in runs:
        pairs[r.method].add((r.task, r.seed))
    return {a: len(p) for a, p in pairs.items()}


def partial(counts: dict[str, int], arms: list[str], runs: int) -> list[str]:
    """The arms of ``arms`` with fewer than ``runs`` runs in ``counts`` (:func:`run_counts`), as
    ``"arm (k of runs)"``; empty when the pilot is complete."""
    return [f"{a} ({counts.get(a, 0)} of {runs})" for a in arms if counts.get(a, 0) < runs]


def ema_effect(runs, live: str, ema: str) -> str:
    """Jitter and lag of the EMA actor against the live one, on the same runs."""
    by = {(r.method, r.task, r.seed): r for r in runs}
    jit = {live: [], ema: []}
    lag = []
    for (method, task, seed), r in by.items():
        if method != live or (ema, task, seed) not in by:
            continue
        for group in (live, ema):
            frames, values = by[(group, task, seed)].regular()
            after = values[frames > r.first_update_frame]
            jit[group].append(np.abs(np.diff(after)).mean() if len(after) > 1 else np.nan)
        f_live, v_live = r.regular()
        _, v_ema = by[(ema, task, seed)].regular()
        keep = f_live > r.first_update_frame
        lag.append((v_ema[keep] - v_live[keep]).mean())
    return (
        f"EMA eval actor on {len(lag)} runs: jitter (mean |change| between consecutive regular "
        f"evals after the first update) live {np.nanmean(jit[live]):.3f}, EMA "
        f"{np.nanmean(jit[ema]):.3f}; EMA - live over those evals {np.mean(lag):+.3f} "
        f"(range {np.min(lag):+.3f} to {np.max(lag):+.3f})"
    )


def main() -> None:
    from rot.analysis import tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", help="the pilot's tidy evals.csv")
    parser.add_argument("--baseline", default="rot")
    parser.add_argument(
        "--cost", nargs="+", default=[], help="arm=GFLOP per update (10.4), for ties"
    )
    parser.add_argument("--ema", default=None, help="the EMA group of the baseline's runs")
    parser.add_argument("--reps", type=int, default=2000)
    parser.add_argument("--arms", nargs="+", default=[], help="every arm of the pilot")
    parser.add_argument("--runs", type=int, default=9, help="runs per arm when complete")
    args = parser.parse_args()
    runs = tidy.load_runs([args.path])
    ema_runs = [r for r in runs if r.method == args.ema]
    arm_runs = [r for r in runs if r.method != args.ema]
    counts = run_counts(arm_runs)
    complete = {a for a, n in counts.items() if n >= args.runs}
    # only complete arms are scored: the bootstrap scores the tasks every arm has, so one partial
    # arm would narrow every arm's scores to its tasks
    table = arm_stats([r for r in arm_runs if r.method in complete], args.reps) if complete else {}
    cost = {k: float(v) for k, v in (c.split("=") for c in args.cost)}
    print("| arm | runs | worst drop | median drop | last-3 IQM [95% CI] | final IQM |")
    print("|---|---|---|---|---|---|")
    for arm, s in sorted(table.items(), key=lambda kv: -kv[1]["last3"]):
        print(
            f"| {arm} | {s['runs']:.0f} | {s['worst_drop']:.2f} | {s['median_drop']:.2f} | "
            f"{s['last3']:.2f} [{s['last3_low']:.2f}, {s['last3_high']:.2f}] | {s['final']:.2f} |"
        )
    missing = partial(counts, sorted(set(args.arms) | set(counts)), args.runs)
    if missing:
        print(f"\npartial, no candidate named: {', '.join(missing)}")
    else:
        chosen = pick(table, args.baseline, cost)
        print(f"\ncandidates by the rule: {', '.join(chosen) if chosen else 'none'}")
    if ema_runs:
        print(ema_effect(runs, args.baseline, args.ema))


if __name__ == "__main__":
    main()
