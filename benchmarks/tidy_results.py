"""Write a study's runs as one tidy CSV (``rot/analysis/tidy.py``): what benchmarks/results commits.

    python benchmarks/tidy_results.py runs/bench/handoff_matrix/sweep --only '*_rot_s?' \\
        '*_rot_paper_s?' --out benchmarks/results/handoff_matrix/evals.csv
    python benchmarks/tidy_results.py <sweep> --group-by method,regularizer.margin --out ...
    python scripts/plot.py benchmarks/results/handoff_matrix/evals.csv --reference rot_paper

``--only`` keeps run directories whose name matches one of the globs; ``--group-from-dirname``
names groups after the run directories (``hammer_rot_margin0.05_s1`` -> ``rot_margin0.05``);
``--rename rot=rot_paper`` relabels runs made before the default changed; ``--finished N`` keeps
only runs whose last eval is at frame >= N (a sweep still running), ``--done`` those that
reached their own ``num_train_frames`` or stopped early (``rot/training/eval_schedule.py``);
``--keep <earlier evals.csv>`` keeps that file's runs that the run directories no longer hold
(``runs/`` lost between sessions); ``--min-runs N`` keeps only the groups with N runs (a study
still running: its complete arms).
"""

from __future__ import annotations

import argparse
import fnmatch
from pathlib import Path


def main() -> None:
    from rot.analysis import plotting, tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", help="run directories or folders of runs")
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--only", nargs="+", default=None, help="run-directory name globs")
    parser.add_argument("--group-by", default="", help="as scripts/plot.py --group-by")
    parser.add_argument(
        "--group-from-dirname",
        action="store_true",
        help="group = the run directory's name without the task and _s<seed> "
        "(rot/analysis/tidy.py)",
    )
    parser.add_argument("--rename", nargs="+", default=[], help="old=new group/method names")
    parser.add_argument("--finished", type=int, default=None, help="last eval frame >= this")
    parser.add_argument(
        "--done", action="store_true", help="runs at their own budget or stopped early"
    )
    parser.add_argument(
        "--keep", type=Path, default=None, help="an earlier tidy CSV: its runs not found here"
    )
    parser.add_argument(
        "--min-runs",
        type=int,
        default=None,
        help="keep only the groups with at least this many runs (a study's complete arms)",
    )
    parser.add_argument(
        "--split",
        nargs="+",
        default=[],
        help="GROUP=PREFIX:OTHER: GROUP's eval/PREFIX* columns become GROUP, its logged headline "
        "OTHER (rot=live_:rot_ema: the live actor as rot, the EMA actor as rot_ema)",
    )
    args = parser.parse_args()
    dirs = plotting.find_runs(args.paths)
    if args.only:
        dirs = [d for d in dirs if any(fnmatch.fnmatch(d.name, g) for g in args.only)]
    if args.finished is not None:
        dirs = [d for d in dirs if _last_frame(d) >= args.finished]
    if args.done:
        dirs = [d for d in dirs if _done(d)]
    group_by = [k for k in args.group_by.split(",") if k] or None
    label = tidy.dirname_group if args.group_from_dirname else None
    rename = dict(r.split("=", 1) for r in args.rename)
    split = {}
    for item in args.split:
        group, rest = item.split("=", 1)
        prefix, other = rest.split(":", 1)
        split[group] = (prefix, other)
    n = tidy.write_tidy(dirs, args.out, group_by, label, rename, args.keep, split)
    if args.min_runs is not None:
        kept, dropped = keep_complete_groups(args.out, args.min_runs)
        n = kept
        if dropped:
            print(f"dropped groups with fewer than {args.min_runs} runs: {dropped}")
    print(f"{n} runs -> {args.out}")


def keep_complete_groups(path: Path, min_runs: int) -> tuple[int, dict[str, int]]:
    """Rewrite the tidy CSV at ``path`` without the groups that have fewer than ``min_runs``
    (task, seed) runs; returns (runs kept, {dropped group: its runs})."""
    import csv
    from collections import defaultdict

    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        fields, rows = reader.fieldnames, list(reader)
    runs: dict[str, set] = defaultdict(set)
    for row in rows:
        runs[row["group"]].add((row["task"], row["seed"]))
    dropped = {g: len(r) for g, r in sorted(runs.items()) if len(r) < min_runs}
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields or [])
        writer.writeheader()
        writer.writerows(row for row in rows if row["group"] not in dropped)
    return sum(len(r) for g, r in runs.items() if g not in dropped), dropped


def _last_frame(run_dir: Path) -> int:
    """The frame of a run's last eval (0 without one)."""
    import csv

    with open(run_dir / "eval.csv") as f:
        rows = list(csv.DictReader(f))
    return int(float(rows[-1]["frame"])) if rows else 0


def _done(run_dir: Path) -> bool:
    """Whether a run reached its ``num_train_frames`` or stopped early
    (``rot.launch.study.finished``)."""
    from rot.launch.study import finished

    return finished(run_dir)


if __name__ == "__main__":
    main()
