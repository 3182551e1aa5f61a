"""Two groups of a study on the same (task, seed) pairs: wins, losses, ties, mean difference
with its 95% bootstrap CI, and a Wilcoxon signed-rank test
(``rot.analysis.stats.paired_comparison``).

    python benchmarks/paired.py benchmarks/results/handoff_matrix/evals.csv rot rot_paper \\
        --score drop

``--score``: ``drop`` (the handoff drop: lower is better, so ``a`` wins where its drop is
smaller), ``last3`` or ``final``. Pairs both groups lack are left out and counted.
"""

from __future__ import annotations

import argparse


def main() -> None:
    import numpy as np

    from rot.analysis import ranking, stats, tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", help="a tidy evals.csv")
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--score", default="last3", choices=["drop", "last3", "final"])
    parser.add_argument("--tie", type=float, default=0.005)
    args = parser.parse_args()
    runs = tidy.load_runs([args.path])

    def score(r):
        if args.score == "drop":  # negated: higher is better, as for the other scores
            return -stats.handoff_drop(r.frames, r.values, r.first_update_frame)
        return ranking.run_score(r, args.score)

    by = {g: {(r.task, r.seed): score(r) for r in runs if r.method == g} for g in (args.a, args.b)}
    pairs = sorted(set(by[args.a]) & set(by[args.b]))
    unpaired = len(set(by[args.a]) ^ set(by[args.b]))
    print(f"| task | pairs | {args.a} wins | losses | ties | mean {args.a} - {args.b} "
          f"[95% CI] | Wilcoxon p |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    sign = -1 if args.score == "drop" else 1  # report drops as drops
    for task in [*sorted({t for t, _ in pairs}), "all"]:
        keys = [k for k in pairs if task in ("all", k[0])]
        a = np.array([by[args.a][k] for k in keys])
        b = np.array([by[args.b][k] for k in keys])
        c = stats.paired_comparison(a, b, args.tie)
        lo, hi = sorted((sign * c["low"], sign * c["high"]))
        print(
            f"| {task} | {len(keys)} | {c['wins']:.0f} | {c['losses']:.0f} | {c['ties']:.0f} | "
            f"{sign * c['mean_diff']:+.3f} [{lo:+.3f}, {hi:+.3f}] | {c['wilcoxon_p']:.3g} |"
        )
    print(f"\n{args.score}{' (the worst drop per run)' if args.score == 'drop' else ''}; "
          f"{unpaired} runs without a partner left out")  # fmt: skip


if __name__ == "__main__":
    main()
