"""One 84x84 pixel observation per suite (after a few expert or random steps), saved as PNGs plus
a 4x upscaled montage, to check by eye that frames are upright and recognizable.

    python benchmarks/suite_frames.py --out benchmarks/results/frames
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

TASKS = [
    ("metaworld", "drawer_close"),
    ("metaworld", "hammer"),
    ("dmc", "cartpole_swingup"),
    ("dmc", "walker_walk"),
    ("dmc", "quadruped_run"),
    ("fetch", "fetch_push"),
    ("fetch", "fetch_pick_and_place"),
    ("particle", "particle_around"),
]


def main() -> None:
    from rot.utils import setup_rendering

    setup_rendering()
    import cv2
    from hydra import compose, initialize_config_dir

    from rot.schemas import register_configs

    register_configs()

    from rot.envs import make_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="benchmarks/results/frames")
    parser.add_argument("--steps", type=int, default=10, help="steps before the frame")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfgs = str(Path(__file__).resolve().parents[1] / "cfgs")
    tiles = []
    for suite, task in TASKS:
        with initialize_config_dir(config_dir=cfgs, version_base="1.3"):
            cfg = compose("train_rot", [f"suite={suite}", f"task={task}"])
        env = make_env(cfg.suite, cfg.task, "pixels", seed=0)
        try:
            env.reset()
            rng = np.random.default_rng(0)
            for _ in range(args.steps):
                try:
                    action = env.suite_env.expert_action()
                except NotImplementedError:  # DMC: no scripted expert
                    action = rng.uniform(-1, 1, env.action_shape).astype(np.float32)
                env.step(action)
            frame = env.render().transpose(1, 2, 0)[:, :, ::-1]  # RGB -> BGR for cv2
        finally:
            env.close()
        cv2.imwrite(str(out / f"{suite}_{task}.png"), frame)
        big = cv2.resize(frame, (336, 336), interpolation=cv2.INTER_NEAREST)
        cv2.putText(big, task, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 255), 1)
        tiles.append(big)
        print(f"{suite}/{task}: {frame.shape}")
    rows = [np.concatenate(tiles[i : i + 4], axis=1) for i in range(0, len(tiles), 4)]
    cv2.imwrite(str(out / "montage.png"), np.concatenate(rows, axis=0))
    print(f"wrote {out / 'montage.png'}")


if __name__ == "__main__":
    main()
