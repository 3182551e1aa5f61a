"""The paper's Fig. 2: BC, BC+OT and ROT trajectories on the particle task, from the demo's start
and from starts off the demo.

    python scripts/plot_particle.py bc=<bc.pt> bc_ot=<run>/checkpoints/last \\
        rot=<run>/checkpoints/last --out particle.png
"""

from __future__ import annotations

import argparse


def main() -> None:
    from rot.utils import setup_rendering

    setup_rendering()
    from omegaconf import OmegaConf

    from rot.data import particle_trajectories
    from rot.data.demos import load_demos
    from rot.paths import demo_file
    from rot.training import checkpoint

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="+", help="method=checkpoint pairs")
    parser.add_argument(
        "--starts",
        default="0.1,0.9;0.3,0.95;0.05,0.6",
        help="panels' starts 'x,y;x,y;...' (the first is the demo's)",
    )
    parser.add_argument("--out", default="particle.png")
    args = parser.parse_args()
    starts = [tuple(float(v) for v in s.split(",")) for s in args.starts.split(";")]
    ckpts = dict(p.split("=", 1) for p in args.policies)
    cfg = OmegaConf.create(checkpoint.load(next(iter(ckpts.values())))["config"])
    demo = load_demos(demo_file(cfg), num_demos=1).features[0]
    paths = {"demo": [demo[:, :2]]}
    for method, ckpt in ckpts.items():
        paths[method] = [particle_trajectories.rollout(ckpt, s) for s in starts]
    particle_trajectories.plot(paths, cfg.task, starts, args.out)
    goal = cfg.task.goal
    for method, per_start in paths.items():
        if method == "demo":
            continue
        ends = [float(((p[-1] - goal) ** 2).sum() ** 0.5) for p in per_start]
        print(
            f"{method}: final distance to the goal per start " + " ".join(f"{d:.3f}" for d in ends)
        )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
