"""End to end: frames/s of ``train_rot.py`` (ROT, paper-sized agent) and where the time goes.

Runs BC pretraining (short) then ROT for each case, then reads the run's ``train.csv``: the
trainer times every stage (``time/*``: env = physics + render, render, act, sample, update,
rewarder = OT on the finished episode, store = replay insert + episode file, eval, save, log).

    python benchmarks/perf/end_to_end.py [--cases drawer_features,drawer_pixels,cartpole_features]
        [--device cpu] [--out runs/bench/end_to_end] [--scale 1.0] [override ...]

Each case is short (a few thousand frames, updates from the 2000th frame); frames/s is over the
whole run, updates included. The GPU script (benchmarks/gpu.sh) runs it with ``--device cuda``.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# name: (suite, task, obs_type, num_demos, train frames, seed frames, eval episodes)
CASES = {
    "drawer_features": ("metaworld", "drawer_close", "features", 1, 8000, 2000, 5),
    "drawer_pixels": ("metaworld", "drawer_close", "pixels", 1, 1300, 1000, 2),
    "cartpole_features": ("dmc", "cartpole_swingup", "features", 10, 8000, 2000, 2),
}
STAGES = ["env", "render", "act", "sample", "update", "rewarder", "store", "eval", "save", "log"]


def run_case(name: str, device: str, out: Path, scale: float = 1.0, extra=()) -> str:
    """One table row. ``scale`` shrinks the case's frames (a dry run: 0.1); ``extra``: overrides
    for both scripts (a dry run's tiny networks)."""
    suite, task, obs, demos, frames, seed_frames, episodes = CASES[name]
    frames, seed_frames = int(frames * scale), int(seed_frames * scale)
    py = sys.executable
    common = [f"suite={suite}", f"task={task}", f"obs_type={obs}", f"num_demos={demos}"]
    common += [f"device={device}", "seed=1", f"weights_dir={out / 'weights'}", *extra]
    bc_dir, rot_dir = out / f"{name}_bc", out / f"{name}_rot"
    subprocess.run(
        [py, "scripts/pretrain_bc.py", *common, f"bc_steps={max(10, int(100 * scale))}",
         "num_eval_episodes=1",
         f"hydra.run.dir={bc_dir}"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
    )  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(
        [py, "scripts/train_rot.py", *common, "load_bc=true", f"num_train_frames={frames}",
         f"num_seed_frames={seed_frames}", f"eval_every_frames={frames // 2}",
         f"num_eval_episodes={episodes}", "resume=false", f"hydra.run.dir={rot_dir}"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    with open(rot_dir / "train.csv") as f:
        last = list(csv.DictReader(f))[-1]
    total = float(last["time/total"])
    t = {k: float(last.get(f"time/{k}") or 0.0) for k in STAGES}
    t["env"] -= t["render"]  # env stepping without rendering
    other = total - sum(t.values())
    frame = float(last["frame"])
    cells = " | ".join(f"{100 * t[k] / total:.0f}%" for k in STAGES)
    return (
        f"| {name} | {int(frame)} | {frame / total:.0f} | {total:.0f} ({wall:.0f}) | {cells} | "
        f"{100 * other / total:.0f}% |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default=str(ROOT / "runs" / "bench" / "end_to_end"))
    parser.add_argument("--scale", type=float, default=1.0, help="frames x scale (a dry run)")
    parser.add_argument("overrides", nargs="*", help="more overrides for both scripts")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    stages = " | ".join(STAGES)
    print(f"device {args.device}; env = physics without rendering; % of the trainer's time")
    print(f"| case | frames | frames/s | trainer s (process s) | {stages} | other |")
    print("|---" * (5 + len(STAGES)) + "|")
    for name in args.cases.split(","):
        if name not in CASES:
            raise SystemExit(f"unknown case {name!r}; known: {sorted(CASES)}")
        print(
            run_case(name, args.device, out / args.device, args.scale, args.overrides), flush=True
        )


if __name__ == "__main__":
    main()
