"""Policy trajectories on the particle toy task, drawn over its map (the paper's Fig. 2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from rot.envs import make_env
from rot.training import checkpoint, factory
from rot.utils import resolve_device

COLOURS = {"demo": "black", "bc": "tab:blue", "bc_ot": "tab:cyan", "rot": "tab:green"}


def rollout(ckpt: str | Path, start: tuple[float, float], device="cpu") -> np.ndarray:
    """Positions ``(T+1, 2)`` of the checkpoint's policy mean from ``start`` (no start noise)."""
    state = checkpoint.load(ckpt)
    cfg = OmegaConf.create(state["config"])
    if cfg.suite.name != "particle":
        raise ValueError(f"{ckpt}: a {cfg.suite.name} checkpoint, not a particle one")
    task = OmegaConf.merge(cfg.task, {"start": list(start), "start_noise": 0.0})
    env = make_env(cfg.suite, task, "features", seed=0)
    try:
        agent = factory.make_agent(cfg, env, resolve_device(device))
        agent.load_state_dict(state["agent"])
        agent.train(False)
        ts = env.reset()
        path = [ts.features]
        while not ts.last:
            ts = env.step(agent.act(ts.observation, step=0, eval_mode=True))
            path.append(ts.features)
    finally:
        env.close()
    return np.array(path)


def plot(
    paths: dict[str, list[np.ndarray]],
    task_cfg,
    starts: list[tuple[float, float]],
    out_png: str | Path,
) -> None:
    """One panel per start: the obstacle, the goal, and each method's trajectory from it.

    Args:
        paths: ``{method: [positions (T+1, 2) per start]}``; ``demo`` is drawn dashed.
        task_cfg: the particle task config (obstacle, goal, goal_radius).
        starts: the start of each panel.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(starts), figsize=(4 * len(starts), 4), squeeze=False)
    ox, oy, r = task_cfg.obstacle
    for i, (ax, start) in enumerate(zip(axes[0], starts, strict=True)):
        ax.add_patch(plt.Circle((ox, oy), r, color="0.6"))
        ax.add_patch(plt.Circle(tuple(task_cfg.goal), task_cfg.goal_radius, color="tab:red"))
        for method, per_start in paths.items():
            if i >= len(per_start) or per_start[i] is None:
                continue
            p = per_start[i]
            style = "--" if method == "demo" else "-"
            ax.plot(p[:, 0], p[:, 1], style, color=COLOURS.get(method), label=method, lw=2)
        ax.plot(*start, "o", color="k")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_title(f"start ({start[0]:.2f}, {start[1]:.2f})")
        ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
