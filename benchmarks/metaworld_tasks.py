"""Every Meta-World v3 task's scripted expert over the 50 variations of MT1: when it first
succeeds, and so how long an episode the task needs (issue 13's table and task configs).

    python benchmarks/metaworld_tasks.py --out benchmarks/results/metaworld_tasks/scripted.csv
    python benchmarks/metaworld_tasks.py --tasks hammer-v3,assembly-v3 --variations 5   # a few

One row per (task, variation): the physics step of the first success (empty: none within
``--max-frames``, Meta-World's own limit 500). Variations are ``metaworld.MT1(task, seed=0)``'s
50 training tasks, in order; the policy is ``metaworld.policies.ENV_POLICY_MAP[task]``.
``--montage`` also writes one upright 84x84 frame per task (its first variation at the middle of
the scripted episode) from each corner camera, to choose the cameras.

``--write-configs cfgs/task`` (with ``--from-csv``) writes the task config of every task that has
none, with the episode length of :func:`episode_frames`; the paper's seven keep theirs.

    python benchmarks/metaworld_tasks.py --write-configs cfgs/task \
        --from-csv benchmarks/results/metaworld_tasks/scripted.csv

``--table`` writes the markdown table of every task: its config's episode length and camera, the
scripted success within that length and within 500 steps, and the shipped demo file's size.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path


def first_successes(env_name: str, variations: int, max_frames: int) -> list[int | None]:
    """Physics step of the scripted policy's first success on each of the first ``variations``
    variations (None where it does not succeed within ``max_frames``)."""
    import metaworld
    import numpy as np
    from metaworld.policies import ENV_POLICY_MAP

    bench = metaworld.MT1(env_name, seed=0)
    env = bench.train_classes[env_name]()
    env.seed(0)
    env.max_path_length = max_frames
    policy = ENV_POLICY_MAP[env_name]()
    out: list[int | None] = []
    for task in bench.train_tasks[:variations]:
        env.set_task(task)
        obs, _ = env.reset()
        first = None
        for t in range(max_frames):
            action = np.clip(policy.get_action(obs), -1.0, 1.0)
            obs, _, _, truncated, info = env.step(action)
            if info["success"]:
                first = t + 1
                break
            if truncated:
                break
        out.append(first)
    env.close()
    return out


LENGTHS = (125, 150, 175, 200, 250, 300, 400, 500)  # candidate episode lengths (physics steps)


def episode_frames(firsts: list[int | None], share: float = 0.9) -> int:
    """The shortest of :data:`LENGTHS` (the paper's 125 first) within which the scripted expert
    succeeds on at least ``share`` of the variations it succeeds on within 500 steps."""
    ok = [f for f in firsts if f is not None]
    for length in LENGTHS:
        if sum(f <= length for f in ok) >= share * len(ok):
            return length
    return LENGTHS[-1]


CONFIG = """name: {name}
suite: metaworld
env_name: {env_name}
episode_frames: {frames}   # physics steps: {rule}
camera: corner
num_train_frames: 1000000   # the paper's Meta-World budget
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (2022 code: Meta-World)
"""


def write_configs(results: dict[str, list[int | None]], folder: Path) -> None:
    """A task config per env that has none (``hand-insert-v3`` -> ``hand_insert.yaml``)."""
    for env_name, firsts in results.items():
        name = env_name.removesuffix("-v3").replace("-", "_")
        path = folder / f"{name}.yaml"
        if path.exists():
            continue
        frames = episode_frames(firsts)
        within = sum(f is not None and f <= frames for f in firsts)
        rule = (
            f"the scripted expert succeeds within it on {within}/{len(firsts)} variations "
            f"(benchmarks/metaworld_tasks.py)"
        )
        path.write_text(CONFIG.format(name=name, env_name=env_name, frames=frames, rule=rule))
        print(f"wrote {path} (episode_frames {frames})")


def read_csv(path: Path) -> dict[str, list[int | None]]:
    out: dict[str, list[int | None]] = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            v = row["first_success_frame"]
            out.setdefault(row["env_name"], []).append(int(v) if v else None)
    return out


def write_table(results: dict[str, list[int | None]], path: Path) -> None:
    """Markdown: one row per task (configs from ``cfgs/task``, demo files from ``expert_demos``)."""
    from omegaconf import OmegaConf

    from rot.paths import REPO_ROOT, demo_path

    lines = [
        "| task | episode (physics steps) | camera | scripted success within it | "
        "within 500 | shipped demos |",
        "|---|---|---|---|---|---|",
    ]
    total = 0
    for env_name, firsts in sorted(results.items()):
        name = env_name.removesuffix("-v3").replace("-", "_")
        cfg = OmegaConf.load(REPO_ROOT / "cfgs" / "task" / f"{name}.yaml")
        n = len(firsts)
        within = sum(f is not None and f <= cfg.episode_frames for f in firsts)
        anywhere = sum(f is not None for f in firsts)
        demos = demo_path("expert_demos", "metaworld", name)
        size = "-"
        if demos.is_file():
            total += demos.stat().st_size
            size = f"{demos.stat().st_size / 1e3:.0f} kB"
        lines.append(
            f"| {name} | {cfg.episode_frames} | {cfg.camera} | {within / n:.2f} ({within}/{n}) "
            f"| {anywhere / n:.2f} | {size} |"
        )
    lines.append(f"\nShipped Meta-World demo files: {total / 1e6:.2f} MB in all.")
    path.write_text("\n".join(lines) + "\n")
    print(f"wrote {path}")


def montage(env_names: list[str], path: Path, cameras=("corner", "corner2", "corner3")) -> None:
    """One row per task, one column per camera: the scripted episode's middle frame."""
    import cv2
    import metaworld
    import numpy as np
    from metaworld.policies import ENV_POLICY_MAP

    from rot.envs.render import FastRenderer

    rows = []
    for name in env_names:
        bench = metaworld.MT1(name, seed=0)
        env = bench.train_classes[name]()
        env.seed(0)
        env.set_task(bench.train_tasks[0])
        obs, _ = env.reset()
        policy = ENV_POLICY_MAP[name]()
        for _ in range(60):
            obs, *_ = env.step(np.clip(policy.get_action(obs), -1.0, 1.0))
        frames = []
        for cam in cameras:
            r = FastRenderer(env.model, 84, cam, rotate_180=True)
            frames.append(r.render(env.data).transpose(1, 2, 0))
            r.close()
        env.close()
        row = np.concatenate(frames, axis=1)
        label = np.full((12, row.shape[1], 3), 255, np.uint8)
        cv2.putText(label, name, (2, 10), cv2.FONT_HERSHEY_PLAIN, 0.7, (0, 0, 0), 1)
        rows.append(np.concatenate([label, row], axis=0))
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.concatenate(rows, axis=0)[..., ::-1])


def main() -> None:
    from rot.utils import setup_rendering

    setup_rendering()  # before mujoco is imported
    import metaworld

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=None, help="comma-separated env names (default all)")
    parser.add_argument("--variations", type=int, default=50)
    parser.add_argument("--max-frames", type=int, default=500)
    parser.add_argument("--out", type=Path, default=None, help="CSV (default: print only)")
    parser.add_argument("--montage", type=Path, default=None, help="PNG of every task's cameras")
    parser.add_argument("--from-csv", type=Path, default=None, help="read results, run nothing")
    parser.add_argument("--write-configs", type=Path, default=None, help="e.g. cfgs/task")
    parser.add_argument("--table", type=Path, default=None, help="markdown table of every task")
    args = parser.parse_args()
    if args.from_csv:
        results = read_csv(args.from_csv)
        if args.write_configs:
            write_configs(results, args.write_configs)
        if args.table:
            write_table(results, args.table)
        return
    names = args.tasks.split(",") if args.tasks else sorted(metaworld.ALL_V3_ENVIRONMENTS)
    if args.montage:
        montage(names, args.montage)
        print(f"wrote {args.montage}")
    rows, results = [], {}
    for name in names:
        t0 = time.perf_counter()
        firsts = first_successes(name, args.variations, args.max_frames)
        ok = [f for f in firsts if f is not None]
        print(
            f"{name}: {len(ok)}/{len(firsts)} succeed; first success at "
            f"{min(ok, default='-')}-{max(ok, default='-')} frames "
            f"({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
        rows += [(name, i, "" if f is None else f) for i, f in enumerate(firsts)]
        results[name] = firsts
    if args.write_configs:
        write_configs(results, args.write_configs)
    if args.table:
        write_table(results, args.table)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["env_name", "variation", "first_success_frame"])
            w.writerows(rows)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
