"""Summarize the per-update traces (``trace.csv``, written with ``trace_updates=N``) of runs:
the mean of each handoff quantity over windows of the first updates, beside the run's evals.

    python benchmarks/handoff_traces.py runs/bench/handoff_pilot/sweep --windows 0,50,250,1000,2000
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

KEYS = {
    "bc/lambda": "lambda",
    "bc/loss": "BC loss",
    "bc/q_gap": "Q(pi)-Q(pi_BC)",
    "train/critic_loss": "TD loss",
    "train/critic_q1": "Q",
    "train/actor_step": "actor step",
}


def summarize(run: Path, windows: list[int]) -> list[str]:
    with open(run / "trace.csv") as f:
        rows = list(csv.DictReader(f))
    with open(run / "eval.csv") as f:
        evals = [(int(r["frame"]), float(r["success_rate"])) for r in csv.DictReader(f)]
    lines = []
    for lo, hi in zip(windows[:-1], windows[1:], strict=True):
        part = [r for r in rows[lo:hi] if r.get("bc/lambda", "") != ""]
        if not part:
            continue
        cells = []
        for key in KEYS:
            vals = [float(r[key]) for r in part if r.get(key, "") != ""]
            cells.append(f"{np.mean(vals):.3g}" if vals else "-")
        frames = f"{part[0]['frame']}-{part[-1]['frame']}"
        lines.append(f"| {run.name} | {lo}-{hi} | {frames} | " + " | ".join(cells) + " |")
    evals_txt = ", ".join(f"{fr / 1000:g}k: {v:.2f}" for fr, v in evals if fr % 2500 == 0)
    lines.append(f"| {run.name} | evals | {evals_txt} |" + " |" * len(KEYS))
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+")
    parser.add_argument("--windows", default="0,50,250,1000,2000", help="update-index edges")
    args = parser.parse_args()
    windows = [int(w) for w in args.windows.split(",")]
    runs = sorted(
        {t.parent for p in map(Path, args.paths) for t in p.rglob("trace.csv")}
        | {p for p in map(Path, args.paths) if (p / "trace.csv").is_file()}
    )
    print("| run | updates | frames | " + " | ".join(KEYS.values()) + " |")
    print("|---|---|---|" + "---|" * len(KEYS))
    for run in runs:
        print("\n".join(summarize(run, windows)))


if __name__ == "__main__":
    main()
