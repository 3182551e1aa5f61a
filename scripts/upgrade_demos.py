"""Upgrade demo files to schema version 2: add the simulator states (replayed from each demo's
seed and actions, checked against its features bit for bit) and drop the pixels, which runs then
render from the states (``rot/data/demo_frames.py``).

    python scripts/upgrade_demos.py expert_demos/metaworld/hammer/demos.npz [...] [--keep-pixels]
    # demos collected with overrides replay under the same ones:
    python scripts/upgrade_demos.py expert_demos/particle/particle_around/demos.npz \
        --set task.start_noise=0
"""

from __future__ import annotations

import argparse
import dataclasses


def main() -> None:
    from rot import paths
    from rot.data.collect import replay_states
    from rot.data.demo_frames import render_frames, task_config
    from rot.data.demos import load_demos, save_demos
    from rot.utils import setup_rendering

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--keep-pixels", action="store_true", help="keep the recorded frames")
    parser.add_argument(
        "--check-pixels",
        action="store_true",
        help="render the recorded frames from the states and compare them with the file's pixels",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a config override the demos were collected with (repeatable)",
    )
    args = parser.parse_args()
    setup_rendering()
    for name in args.files:
        path = paths.resolve(name)
        demos = load_demos(path)
        cfg = task_config(demos.suite, demos.task, tuple(args.set))
        before = path.stat().st_size
        states = demos.states
        if states is None:
            states = replay_states(demos, cfg.suite, cfg.task)
        if args.check_pixels and demos.pixels is not None:
            frames = render_frames(dataclasses.replace(demos, states=states), cfg.suite, cfg.task)
            differ = int((frames != demos.pixels).sum())
            print(f"{path}: frames rendered from states: {differ} of {frames.size} values differ")
        pixels = demos.pixels if args.keep_pixels else None
        save_demos(path, dataclasses.replace(demos, states=states, pixels=pixels))
        print(
            f"{path}: {len(demos)} demos, states {states.shape[-1]}-dim, "
            f"{before / 1e6:.2f} -> {path.stat().st_size / 1e6:.2f} MB"
        )


if __name__ == "__main__":
    main()
