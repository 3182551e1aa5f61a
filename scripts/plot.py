"""Learning curves (mean +- std over seeds, one panel per task) and the frames-to-90%-of-expert
table, from run directories or sweep folders.

    python scripts/plot.py runs/multirun/<time> [more runs ...] --out curves.png
"""

from __future__ import annotations

import argparse
import collections


def main() -> None:
    from rot import plotting

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", help="run directories or folders holding runs")
    parser.add_argument("--metric", default="success_rate", help="an eval.csv column")
    parser.add_argument("--fraction", type=float, default=0.9, help="of expert performance")
    parser.add_argument("--out", default="curves.png", help="the PNG to write")
    parser.add_argument("--ours", default="rot", help="the method the speedups are relative to")
    args = parser.parse_args()

    runs = [plotting.load_run(p, args.metric) for p in plotting.find_runs(args.paths)]
    curves = plotting.aggregate(runs)
    expert = {}
    for r in runs:
        if r.task not in expert:
            expert[r.task] = plotting.expert_performance(r, args.metric)
    plotting.plot_curves(curves, expert, args.out, args.metric)
    rows = plotting.speedup_table(curves, expert, args.fraction, args.ours)
    print(f"{len(runs)} runs; expert {args.metric}: {expert}; curves: {args.out}")
    if rows:
        print(plotting.table_markdown(rows, args.fraction))
    else:
        print(f"no {args.ours!r} runs, so no speedup table (--ours picks the reference method)")
    seeds = collections.Counter((r.task, r.method) for r in runs)
    print()
    print(plotting.method_summary(curves, expert, args.fraction, seeds))


if __name__ == "__main__":
    main()
