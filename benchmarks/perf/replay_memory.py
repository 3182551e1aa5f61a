"""Resident memory of the pixel replay at capacity 150000 (uint8, unstacked frames).

Two measurements:

- ``--synthetic``: fill :class:`rot.data.replay.ReplayBuffer` (capacity 150000, 3x84x84 uint8, frame
  stack 3) with 500-step episodes in this process; report VmRSS before/after against the payload
  (150000 x 3x84x84 bytes = 3.18 GB) and what frame-stacked storage would take (3x that).
- ``--run``: a real ``train_rot.py`` pixel run on DMC cartpole_swingup (method ot, no updates:
  every frame is a seed frame) until the ring has wrapped; report the child's peak RSS
  (``getrusage``) and the final buffer size from ``train.csv``.

    python benchmarks/perf/replay_memory.py --synthetic
    python benchmarks/perf/replay_memory.py --run [--frames 320000]
"""

from __future__ import annotations

import argparse
import csv
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CAPACITY = 150_000
FRAME_BYTES = 3 * 84 * 84


def _rss_gb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024 / 1e9  # kB (KiB) -> GB
    return float("nan")


def synthetic() -> None:
    from rot.data.episode import Episode
    from rot.data.replay import ReplayBuffer
    from rot.obs_spec import ObsSpec

    before = _rss_gb()
    replay = ReplayBuffer(CAPACITY, ObsSpec.pixels(84, 3), 1, nstep=3, discount=0.99)
    allocated = _rss_gb()
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, (501, 3, 84, 84), dtype=np.uint8)
    episodes = 0
    while replay.size < CAPACITY or episodes < CAPACITY // 501 + 5:  # full, then wrapped
        ep = Episode(
            features=np.zeros((501, 5), np.float32),
            pixels=np.roll(frames, episodes, axis=0),
            actions=np.zeros((500, 1), np.float32),
            env_rewards=np.zeros(500, np.float32),
            successes=np.zeros(500, bool),
            rewards=np.zeros(500, np.float32),
        )
        replay.add_episode(ep)
        episodes += 1
    full = _rss_gb()
    replay.sample(256)
    payload = CAPACITY * FRAME_BYTES / 1e9
    print(f"episodes added {episodes}, slots {replay.size}, transitions {len(replay)}")
    print(f"RSS: before {before:.2f} GB, after allocation {allocated:.2f} GB, full {full:.2f} GB")
    print(f"frames payload {payload:.2f} GB; replay growth {full - before:.2f} GB "
          f"({(full - before) / payload:.3f}x payload); frame-stacked storage would be "
          f"{3 * payload:.2f} GB")  # fmt: skip


def real_run(frames: int) -> None:
    out = ROOT / "runs" / "bench" / "replay_memory"
    cmd = [
        sys.executable, "scripts/train_rot.py", "suite=dmc", "task=cartpole_swingup",
        "obs_type=pixels", "method=ot", "num_demos=10", "device=cpu", "seed=1",
        f"num_train_frames={frames}", f"num_seed_frames={frames + 2}",
        f"eval_every_frames={frames}", "num_eval_episodes=1", "save_every_frames=0",
        f"replay_buffer_size={CAPACITY}", "resume=false", "use_tensorboard=false",
        f"hydra.run.dir={out}",
    ]  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024 / 1e9  # KiB -> GB
    with open(out / "train.csv") as f:
        last = list(csv.DictReader(f))[-1]
    payload = CAPACITY * FRAME_BYTES / 1e9
    print(f"train_rot pixels, {frames} frames in {wall:.0f} s: episodes {last['episode']}, "
          f"buffer transitions {last['buffer_size']}")  # fmt: skip
    print(f"peak RSS {peak:.2f} GB (frames payload {payload:.2f} GB)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--synthetic", action="store_true")
    parser.add_argument("--run", action="store_true")
    parser.add_argument("--frames", type=int, default=320_000)
    args = parser.parse_args()
    if not (args.synthetic or args.run):
        parser.error("pass --synthetic and/or --run")
    if args.synthetic:
        synthetic()
    if args.run:
        real_run(args.frames)


if __name__ == "__main__":
    main()
