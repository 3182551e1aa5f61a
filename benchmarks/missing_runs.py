"""The runs of a sweep matrix that a study's tidy CSV does not hold finished yet, as batches for
``handoff_sweep.sh`` (one multirun each): what to run when ``runs/`` was lost between sessions.

    python benchmarks/missing_runs.py benchmarks/results/successor_rewards/evals.csv \\
        --seeds 1,2,3,4,5 --tasks door_lock,door_open --values sinkhorn_cosine,pwil \\
        --rename sinkhorn_cosine=rot --frames 50000

Prints one line per batch, ``<seeds> <tasks> <values>`` (comma-separated): every combination of
the line's seeds, tasks and values is missing. A value is what the sweep passes (a rewarder); its
run's group in the CSV is the value, or ``--rename``'s name for it. Seeds whose whole matrix is
missing share one line; a seed with some runs done gets one line per set of missing values (the
tasks missing the same ones together).
Nothing printed: the CSV holds every run.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rot.tidy import load_tidy


def finished_runs(path: Path, frames: int) -> set[tuple[str, str, str]]:
    """(group, task, seed) of the runs in a tidy CSV whose last eval is at frame >= ``frames``."""
    if not path.exists():
        return set()
    return {
        (run.method, run.task, str(run.seed))
        for run in load_tidy(path, metric=None)
        if run.frames.max() >= frames
    }


def batches(
    done: set[tuple[str, str, str]],
    seeds: list[str],
    tasks: list[str],
    values: list[str],
    rename: dict[str, str],
) -> list[tuple[list[str], list[str], list[str]]]:
    """Missing (seeds, tasks, values) batches, in seed order."""
    out: list[tuple[list[str], list[str], list[str]]] = []
    for seed in seeds:
        missing = {
            task: [v for v in values if (rename.get(v, v), task, seed) not in done]
            for task in tasks
        }
        if all(missing[t] == values for t in tasks):  # nothing of this seed is done
            if out and out[-1][1:] == (tasks, values):
                out[-1][0].append(seed)  # joins the previous whole-matrix seed
            else:
                out.append(([seed], tasks, values))
            continue
        same: dict[tuple[str, ...], list[str]] = {}  # tasks missing the same values: one batch
        for t in tasks:
            if missing[t]:
                same.setdefault(tuple(missing[t]), []).append(t)
        out += [([seed], ts, list(vs)) for vs, ts in same.items()]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", type=Path, help="the study's tidy CSV (may not exist yet)")
    parser.add_argument("--seeds", required=True)
    parser.add_argument("--tasks", required=True)
    parser.add_argument("--values", required=True, help="the swept values, e.g. rewarders")
    parser.add_argument("--rename", nargs="*", default=[], help="value=group in the CSV")
    parser.add_argument("--frames", type=int, required=True, help="a finished run's last eval")
    args = parser.parse_args()
    rename = dict(r.split("=", 1) for r in args.rename)
    done = finished_runs(args.csv, args.frames)
    split = [s.split(",") for s in (args.seeds, args.tasks, args.values)]
    for seeds, tasks, values in batches(done, *split, rename):
        print(",".join(seeds), ",".join(tasks), ",".join(values))


if __name__ == "__main__":
    main()
