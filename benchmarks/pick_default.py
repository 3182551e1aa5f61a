"""Issue 27's matrix: the rule of RESULTS 10.5 (written before any matrix result) that decides
what becomes ``method=rot``, as code, and the numbers it reads.

    python benchmarks/pick_default.py benchmarks/results/matrix/evals.csv

For each candidate ``c`` (``--candidates``, default ``layernorm utd2``) against ``--baseline``
(``rot``), over the (task, seed) pairs both have (:func:`pick`):
1. learning: P(c > baseline) on the last-3 score (stratified bootstrap over tasks, the ranking
   table's) has the lower end of its 95% CI above 0.5;
2. handoff: the paired mean of (c's drop - the baseline's) is at most 0.02;
3. the candidates that meet both: the highest last-3 IQM becomes the default; a tie at 2 decimals
   goes to the cheaper arm (``--cost arm=GFLOP``, 10.4);
4. none: the baseline stays.

Nothing is decided, and nothing of the rule's numbers is printed, while the CSV is partial: each
arm, and each of ``--others`` (``rot_paper``: the table reports it), needs ``--runs`` runs (12
tasks x 5 seeds) on the same (task, seed) pairs, each with an eval at ``--frames`` or later
(:func:`incomplete`); until then only the counts are printed.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

P_LOW, DROP_SLACK = 0.5, 0.02
EPS = 1e-9
"""Below the resolution of what the rule reads (an eval is a share of 50 episodes, a bootstrap
probability one of 2000 resamples), above float rounding: a mean drop difference of exactly 0.02,
summed from decimals such as 0.78 - 0.22, comes out as 0.0200000000000001, and must pass rule 2
as 0.02 does; a probability of exactly 0.5 that comes out a hair above must not pass rule 1."""


def candidate_stats(runs, baseline: str, candidates: list[str], reps: int = 2000) -> dict:
    """Per arm (the baseline's and each candidate's): runs, last-3 IQM with its CI; per
    candidate also P(c > baseline) with its CI and the paired drop difference (mean, CI)."""
    from rot.analysis import ranking, stats

    arms = [baseline, *candidates]
    runs = [r for r in ranking.online_runs(runs) if r.method in arms]
    _, last3 = ranking.score_matrices(runs)
    drop = defaultdict(dict)
    for r in runs:
        d = stats.handoff_drop(r.frames, r.values, r.first_update_frame)
        if not np.isfinite(d):
            raise ValueError(f"{r.path}: its handoff drop is {d} (no frame-0 eval?)")
        drop[r.method][(r.task, r.seed)] = d
    iqm = stats.iqm_with_ci({arm: last3[arm] for arm in arms}, reps)  # one seeded bootstrap
    out = {}
    for arm in arms:
        point, low, high = iqm[arm]
        row = {"runs": float(last3[arm].size), "last3": point, "low": low, "high": high}
        if arm != baseline:
            p, p_low, p_high = stats.probability_of_improvement(last3[arm], last3[baseline], reps)
            pairs = sorted(set(drop[arm]) & set(drop[baseline]))
            c = stats.paired_comparison(
                np.array([drop[arm][k] for k in pairs]),
                np.array([drop[baseline][k] for k in pairs]),
                reps=reps,
            )
            row.update(p=p, p_low=p_low, p_high=p_high, drop_diff=c["mean_diff"],
                       drop_low=c["low"], drop_high=c["high"], pairs=c["pairs"])  # fmt: skip
        out[arm] = row
    return out


def passes(row: dict) -> bool:
    """Rules 1 and 2 for one candidate's :func:`candidate_stats` row."""
    return row["p_low"] > P_LOW + EPS and row["drop_diff"] <= DROP_SLACK + EPS


def pick(table: dict, baseline: str, cost: dict[str, float]) -> str:
    """Rules 3-4: the new default (the baseline when no candidate passes)."""
    ok = [a for a in table if a != baseline and passes(table[a])]
    if not ok:
        return baseline
    return min(ok, key=lambda a: (-round(table[a]["last3"], 2), cost.get(a, np.inf)))


def incomplete(runs, arms: list[str], n: int, frames: int = 0) -> list[str]:
    """``"arm (k of n)"`` for each arm short of ``n`` runs that reached ``frames`` (an eval at or
    after it), or not on the pairs every arm has."""
    pairs: dict[str, set] = defaultdict(set)
    for r in runs:
        if len(r.frames) and r.frames[-1] >= frames:
            pairs[r.method].add((r.task, r.seed))
    common = set.intersection(*(pairs[a] for a in arms)) if arms else set()
    return [
        f"{a} ({len(pairs[a])} of {n}{', unpaired runs' if pairs[a] != common else ''})"
        for a in arms
        if len(pairs[a]) < n or pairs[a] != common
    ]


def main(argv: list[str] | None = None) -> None:
    from rot.analysis import tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", help="the matrix's tidy evals.csv")
    parser.add_argument("--baseline", default="rot")
    parser.add_argument("--candidates", nargs="+", default=["layernorm", "utd2"])
    parser.add_argument(
        "--cost",
        nargs="+",
        default=["layernorm=0.91", "utd2=1.82"],
        help="arm=GFLOP per update (10.4), for ties",
    )
    parser.add_argument("--others", nargs="*", default=["rot_paper"],
                        help="arms that must be complete too (the table reports them)")  # fmt: skip
    parser.add_argument("--runs", type=int, default=60, help="runs per arm when complete")
    parser.add_argument("--frames", type=int, default=50000, help="the frames a run must reach")
    parser.add_argument("--reps", type=int, default=2000)
    args = parser.parse_args(argv)
    runs = tidy.load_runs([args.path])
    arms = [args.baseline, *args.candidates]
    short = incomplete(runs, [*arms, *args.others], args.runs, args.frames)
    if short:  # the rule's numbers wait for the whole matrix: nobody reads them before
        print(f"partial, nothing decided (nor shown): {', '.join(short)}")
        return
    table = candidate_stats(runs, args.baseline, args.candidates, args.reps)
    print(f"| arm | runs | last-3 IQM [95% CI] | P(arm > {args.baseline}) [95% CI] | "
          f"paired drop, arm - {args.baseline} [95% CI] | rules 1 and 2 |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for arm in arms:
        s = table[arm]
        row = f"| {arm} | {s['runs']:.0f} | {s['last3']:.2f} [{s['low']:.2f}, {s['high']:.2f}] |"
        if arm == args.baseline:
            row += " - | - | - |"
        else:
            row += (
                f" {s['p']:.2f} [{s['p_low']:.2f}, {s['p_high']:.2f}] | {s['drop_diff']:+.4f} "
                f"[{s['drop_low']:+.4f}, {s['drop_high']:+.4f}] | "
                f"{'pass' if passes(s) else 'fail'} |"
            )
        print(row)
    cost = {k: float(v) for k, v in (c.split("=") for c in args.cost)}
    print(f"\nthe default by the rule: {pick(table, args.baseline, cost)}")


if __name__ == "__main__":
    main()
