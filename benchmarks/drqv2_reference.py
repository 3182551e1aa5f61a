"""The DrQ-v2 pixel reference return of a DMC task at given frames (benchmarks/reference/).

    python benchmarks/drqv2_reference.py cartpole_swingup --frames 100000 300000

Prints, per frame, the seeds' min-max and mean of the eval return at the closest logged frame.
"""

from __future__ import annotations

import argparse
import csv
import statistics
from collections import defaultdict
from pathlib import Path

CURVES = Path(__file__).resolve().parent / "reference" / "drqv2_curves"


def returns_at(task: str, frame: int) -> dict[int, float]:
    """Seed -> eval return at the logged frame closest to ``frame``."""
    path = CURVES / f"dmc_{task}.csv"
    if not path.is_file():
        known = sorted(p.stem.removeprefix("dmc_") for p in CURVES.glob("dmc_*.csv"))
        raise SystemExit(f"no DrQ-v2 reference for {task!r}; known: {known}")
    rows: dict[int, list[tuple[int, float]]] = defaultdict(list)
    with path.open() as f:
        for row in csv.DictReader(f):
            rows[int(row["seed"])].append((int(row["frame"]), float(row["episode_reward"])))
    return {seed: min(points, key=lambda p: abs(p[0] - frame))[1] for seed, points in rows.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task")
    parser.add_argument("--frames", type=int, nargs="+", default=[100000, 500000, 1000000])
    args = parser.parse_args()
    for frame in args.frames:
        r = list(returns_at(args.task, frame).values())
        print(
            f"{args.task} at {frame} frames: {min(r):.0f}-{max(r):.0f} "
            f"(mean {statistics.mean(r):.0f}, {len(r)} seeds)"
        )


if __name__ == "__main__":
    main()
