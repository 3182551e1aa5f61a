"""Success of a checkpoint per task variation, against how far the variation is from the demo's.

With one demo, the OT reward compares the agent's trajectory with the demo's, which was recorded in
one task variation (one object position). This prints, for each eval episode, the initial object
position (features 4:7 in Meta-World's 39-dim state), its distance to the demo's and the success,
then the success rate of the nearer and the farther half of the episodes.

Usage: python benchmarks/success_by_variation.py <checkpoint> [<checkpoint> ...] [--episodes 50]
"""

from __future__ import annotations

import argparse

import numpy as np
from omegaconf import OmegaConf

from rot import paths
from rot.training import checkpoint, factory
from rot.utils import resolve_device, set_seed

OBJ = slice(4, 7)  # Meta-World v3 state: hand (3), gripper (1), object position (3), ...


def rollouts(ckpt: str, episodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per episode: initial object position ``(E, 3)`` and success ``(E,)``; the demo's ``(3,)``."""
    state = checkpoint.load(paths.resolve(ckpt))
    cfg = OmegaConf.create(state["config"])
    seed = cfg.seed + cfg.eval_seed_offset
    set_seed(seed)
    env = factory.make_eval_env(cfg, seed=seed)
    try:
        demo_obj = factory.load_task_demos(cfg, env).features[0, 0, OBJ]
        agent = factory.make_agent(cfg, env, resolve_device("cpu"))
        agent.load_state_dict(state["agent"])
        agent.train(False)
        step = int(state.get("counters", {}).get("step", 0))
        objs, success = [], []
        for _ in range(episodes):
            ts = env.reset()
            objs.append(ts.features[OBJ].copy())
            ok = False
            while not ts.last:
                ts = env.step(agent.act(ts.observation, step, eval_mode=True))
                ok |= bool(ts.success)
            success.append(ok)
    finally:
        env.close()
    return np.array(objs), np.array(success), demo_obj


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoints", nargs="+")
    parser.add_argument("--episodes", type=int, default=50)
    args = parser.parse_args()
    for ckpt in args.checkpoints:
        objs, success, demo_obj = rollouts(ckpt, args.episodes)
        dist = np.linalg.norm(objs - demo_obj, axis=1)
        order = np.argsort(dist)
        near, far = order[: len(order) // 2], order[len(order) // 2 :]
        print(f"{ckpt}: demo object at {np.round(demo_obj, 3).tolist()}")
        print(
            f"  success {success.mean():.2f} over {len(success)} episodes; nearer half "
            f"(dist <= {dist[near].max():.3f} m) {success[near].mean():.2f}, farther half "
            f"{success[far].mean():.2f}"
        )
        bins = np.array([0.0, 0.05, 0.1, 0.15, 0.2, 1.0])
        which = np.digitize(dist, bins) - 1
        for b in range(len(bins) - 1):
            sel = which == b
            if sel.any():
                print(
                    f"  dist [{bins[b]:.2f}, {bins[b + 1]:.2f}) m: {success[sel].mean():.2f} "
                    f"({sel.sum()} episodes)"
                )


if __name__ == "__main__":
    main()
