"""Every Meta-World v3 task's scripted expert over the 50 variations of MT1: when it first
succeeds, and so how long an episode the task needs (issue 13's table and task configs).

    python benchmarks/metaworld_tasks.py --out benchmarks/results/metaworld_tasks/scripted.csv
    python benchmarks/metaworld_tasks.py --tasks hammer-v3,assembly-v3 --variations 5   # a few

One row per (task, variation): the physics step of the first success (empty: none within
``--max-frames``, Meta-World's own limit 500). Variations are ``metaworld.MT1(task, seed=0)``'s
50 training tasks, in order; the policy is ``metaworld.policies.ENV_POLICY_MAP[task]``.
``--montage`` also writes one upright 84x84 frame per task (its first variation at the middle of
the scripted episode) from each corner camera, to choose the cameras.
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
    args = parser.parse_args()
    names = args.tasks.split(",") if args.tasks else sorted(metaworld.ALL_V3_ENVIRONMENTS)
    if args.montage:
        montage(names, args.montage)
        print(f"wrote {args.montage}")
    rows = []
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
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["env_name", "variation", "first_success_frame"])
            w.writerows(rows)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
