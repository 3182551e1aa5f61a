"""Summarize run directories of ROT runs: success per eval frame, frames to 90% success, and
the wall clock and time per update their train.csv logged.

Usage: python benchmarks/summarize.py runs/bench/drawer_close_features/rot_s*
(committed studies keep only their eval curves: benchmarks/results/<study>/evals.csv)
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path


def frames_to(rows: list[dict], threshold: float) -> int | None:
    for r in rows:
        if float(r["success_rate"]) >= threshold:
            return int(r["frame"])
    return None


def main(run_dirs: list[str], threshold: float = 0.9) -> None:
    runs = []
    for d in map(Path, run_dirs):
        with open(d / "eval.csv") as f:
            rows = list(csv.DictReader(f))
        with open(d / "train.csv") as f:
            train = list(csv.DictReader(f))
        wall = float(train[-1]["time/total"]) if train else float("nan")
        runs.append((d, rows, wall, train))
    frames = sorted({int(r["frame"]) for _, rows, _, _ in runs for r in rows})
    print("| eval frame | " + " | ".join(d.name for d, *_ in runs) + " |")
    print("|---|" + "---|" * len(runs))
    for fr in frames:
        cells = []
        for _, rows, _, _ in runs:
            match = [r for r in rows if int(r["frame"]) == fr]
            cells.append(f"{float(match[0]['success_rate']):.2f}" if match else "")
        label = f"{fr} (BC)" if fr == 0 else str(fr)
        print(f"| {label} | " + " | ".join(cells) + " |")
    print()
    print(
        "| run | BC success (frame 0) | frames to >= 90% | best | final | wall-clock (s) "
        "| ms / update | frames/s (whole run) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for d, rows, wall, train in runs:
        f90 = frames_to(rows, threshold)
        succ = [float(r["success_rate"]) for r in rows]
        cfg = _config(d)
        # updates start critic_warmup_frames before the seed frames end (critic-only until then)
        seed_steps = (cfg["num_seed_frames"] - cfg["critic_warmup_frames"]) // cfg["action_repeat"]
        steps = int(train[-1]["step"])
        n_updates = max(0, (steps - seed_steps + 1) // cfg["update_every"])
        upd = float(train[-1].get("time/update") or 0.0)
        ms = f"{1000 * upd / n_updates:.0f}" if n_updates else "-"
        fps = int(train[-1]["frame"]) / wall
        print(
            f"| {d.name} | {succ[0]:.2f} | {f90 if f90 is not None else 'not reached'} | "
            f"{max(succ):.2f} | {succ[-1]:.2f} | {wall:.0f} | {ms} | {fps:.0f} |"
        )


def _config(run_dir: Path) -> dict:
    """The few config values needed, from Hydra's saved config."""
    import yaml

    path = run_dir / ".hydra" / "config.yaml"
    if not path.is_file():  # a copied result folder (benchmarks/results/...)
        path = run_dir / "config.yaml"
    with open(path) as f:
        cfg = yaml.safe_load(f)
    return {
        "num_seed_frames": int(cfg["num_seed_frames"]),
        "action_repeat": int(cfg["suite"]["action_repeat"]),
        "update_every": int(cfg["agent_update_every_steps"]),
        "critic_warmup_frames": int(cfg.get("critic_warmup_frames", 0)),
    }


if __name__ == "__main__":
    main(sys.argv[1:])
