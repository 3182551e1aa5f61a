"""The DMC expert table: each task's state-based expert (its committed curve), its shipped demos,
and the DrQ-v2 pixel reference at the frames the expert stopped at.

    python benchmarks/dmc_experts.py --out benchmarks/results/dmc_experts.md

An expert's curve is ``benchmarks/results/expert_<task>/evals.csv`` (made from its run with
``benchmarks/tidy_results.py``, see ``benchmarks/dmc_experts.sh``); tasks without one say so.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from drqv2_reference import returns_at  # noqa: E402


def expert_curve(task: str) -> list[tuple[int, float]] | None:
    """``(frame, eval return)`` of the committed expert curve in file order (the run's final
    eval, on more episodes, after the periodic one at the same frame), or None."""
    path = HERE / "results" / f"expert_{task}" / "evals.csv"
    if not path.is_file():
        return None
    with path.open() as f:
        points = [(int(float(r["frame"])), float(r["episode_reward"])) for r in csv.DictReader(f)]
    return sorted(points, key=lambda p: p[0])  # stable: the final eval stays last at its frame


# Experts trained before curves were committed: their last eval, as benchmarks/RESULTS.md section 5
# quotes it from the run's log (the run directories were not kept).
QUOTED = {"walker_walk": (300_000, 929.9), "finger_spin": (1_000_000, 801.6)}


def frames_to_reach(task: str, value: float, step: int = 10_000, last: int = 3_000_000) -> str:
    """The first multiple of ``step`` frames at which the reference's seed mean reaches
    ``value`` (how far behind the pixel reference an expert below it is), up to ``last``."""
    for frame in range(step, last + 1, step):
        if statistics.mean(returns_at(task, frame).values()) >= value:
            return f"~{frame:,}"
    return f"> {last:,}"


def rows() -> list[str]:
    from omegaconf import OmegaConf

    from rot.data.demos import load_demos
    from rot.paths import REPO_ROOT, demo_path

    out = []
    for cfg_path in sorted((REPO_ROOT / "cfgs" / "task").glob("*.yaml")):
        cfg = OmegaConf.load(cfg_path)
        if cfg.get("suite") != "dmc":
            continue
        task = cfg.name
        curve = expert_curve(task)
        if curve or task in QUOTED:
            frames, final = curve[-1] if curve else QUOTED[task]
            ref = list(returns_at(task, frames).values())
            mean = statistics.mean(ref)
            verdict = (
                "at or above"
                if final >= mean
                else (
                    f"**below** by {mean - final:.0f}; the mean reaches {final:.0f} at "
                    f"{frames_to_reach(task, final)} frames"
                )
            )
            if curve:
                expert = f"{final:.1f} (best {max(r for _, r in curve):.1f})"
            else:
                expert = f"{final:.1f} (RESULTS 5; curve not kept)"
            reference = f"{mean:.0f} ({min(ref):.0f}-{max(ref):.0f}, {len(ref)} seeds): {verdict}"
            at = f"{frames:,}"
        else:
            expert, reference, at = "no committed curve", "-", "-"
        demos_file = demo_path("expert_demos", "dmc", task)
        if demos_file.is_file():
            returns = load_demos(demos_file).rewards.sum(1)
            demos = f"{len(returns)}: mean {returns.mean():.1f} (min {returns.min():.1f})"
        else:
            demos = "none"
        out.append(f"| {task} | {at} | {expert} | {reference} | {demos} |")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    lines = [
        "| task | expert frames | expert eval return (last) | DrQ-v2 pixel reference mean "
        "(range) at those frames | shipped demos (return) |",
        "|---|---|---|---|---|",
        *rows(),
    ]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
