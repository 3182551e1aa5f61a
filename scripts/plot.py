"""Learning curves (seed mean with 95% bootstrap CI bands, one panel per task, plus the IQM over
tasks), the frames-to-90%-of-expert table and the ranking table (IQM with stratified-bootstrap
CIs, strict success, handoff drop, probability of improvement), from run directories or the tidy
CSVs of committed results (``rot/analysis/tidy.py``, ``benchmarks/tidy_results.py``).

    python scripts/plot.py runs/multirun/<time> [more runs ...] --out curves.png
    python scripts/plot.py <sweep> --group-by rewarder.scale_rule --reference first_episode
"""

from __future__ import annotations

import argparse
import collections


def main() -> None:
    from rot.analysis import plotting, ranking, tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "paths",
        nargs="+",
        help="run directories, folders holding runs, or tidy CSVs (rot/analysis/tidy.py)",
    )
    parser.add_argument("--metric", default="success_rate", help="an eval.csv column")
    parser.add_argument("--fraction", type=float, default=0.9, help="of expert performance")
    parser.add_argument("--out", default="curves.png", help="the PNG to write")
    parser.add_argument("--ours", default="rot", help="the method the speedups are relative to")
    parser.add_argument(
        "--group-by",
        default="",
        help="comma-separated dotted config keys that name a run's group instead of its method "
        "(e.g. rewarder.scale_rule,regularizer.policy_reg; 'method' is the preset)",
    )
    parser.add_argument(
        "--reference",
        action="append",
        default=None,
        help="P(method > reference) in the table (repeat it for more columns)",
    )
    parser.add_argument("--at-frame", type=int, default=None, help="score the last eval <= this")
    parser.add_argument("--profile", default=None, help="also write performance profiles here")
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap resamples")
    parser.add_argument(
        "--every-task",
        action="store_true",
        help="leave the methods without runs on every task out of the table (partial arms)",
    )
    parser.add_argument(
        "--task-set",
        action="append",
        default=[],
        metavar="NAME=TASK,TASK,...",
        help="one more ranking table on these tasks (repeatable)",
    )
    parser.add_argument(
        "--above-start",
        action="store_true",
        help="a column: the runs whose last-3 score ends above their BC start",
    )
    parser.add_argument(
        "--per-task-ci",
        action="store_true",
        help="the per-task table with IQMs, CIs over seeds and P(improvement), as the ranking's",
    )
    args = parser.parse_args()
    task_sets = {}
    for item in args.task_set:
        name, sep, tasks = item.partition("=")
        if not sep or not name or not tasks:
            parser.error(f"--task-set takes NAME=TASK,TASK,..., got {item!r}")
        task_sets[name] = [t for t in tasks.split(",") if t]
    group_by = [k for k in args.group_by.split(",") if k] or None

    runs = tidy.load_runs(args.paths, args.metric, group_by)
    curves = plotting.aggregate(runs)
    expert = {}
    for r in runs:
        if r.task not in expert:
            expert[r.task] = plotting.expert_performance(r, args.metric)
    iqm = ranking.iqm_curves(runs, args.reps // 2) if len(expert) > 1 else None
    plotting.plot_curves(plotting.aggregate_ci(runs, args.reps), expert, args.out, args.metric, iqm)
    rows = plotting.speedup_table(curves, expert, args.fraction, args.ours)
    print(f"{len(runs)} runs; expert {args.metric}: {expert}; curves: {args.out}")
    if rows:
        print(plotting.table_markdown(rows, args.fraction))
    seeds = collections.Counter((r.task, r.method) for r in runs)
    print()
    print(plotting.method_summary(curves, expert, args.fraction, seeds))
    if ranking.online_runs(runs):
        strict = None
        if args.metric == "success_rate":  # the 2022 code's criterion beside it, if logged
            try:
                strict = tidy.load_runs(args.paths, "success_rate_strict", group_by)
            except ValueError as e:
                print(f"(no strict-success column: {e})")
        print()
        print(
            ranking.summary_markdown(
                runs,
                strict,
                args.reference,
                args.at_frame,
                args.reps,
                args.every_task,
                task_sets,
                args.above_start,
                args.per_task_ci,
            )
        )
        if args.profile:
            ranking.plot_profiles(runs, args.profile, args.metric, args.reps)
            print(f"performance profiles: {args.profile}")


if __name__ == "__main__":
    main()
