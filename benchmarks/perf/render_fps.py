"""Rendering and env stepping: frames/s per suite at 84x84, our settings vs the libraries' defaults.

Ours: the suite adapters' ``render()`` (one reused renderer or camera, shadows, reflections and
MSAA off). Defaults, each on its own env instance so our settings never leak into it: Meta-World's
and Fetch's gymnasium ``render()`` (``render_mode='rgb_array'``, 84x84, same camera) and
dm_control's ``physics.render(84, 84, camera_id)``. Stepping: physics steps/s of our adapter
without rendering.

    python benchmarks/perf/render_fps.py [--frames 300]

Reports the median of 3 rounds (and the range) per scene. Set MUJOCO_GL=egl (the default here).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

CFGS = Path(__file__).resolve().parents[2] / "cfgs"
SCENES = [
    ("metaworld", "drawer_close"),
    ("fetch", "fetch_push"),
    ("dmc", "walker_walk"),
    ("dmc", "cheetah_run"),
    ("dmc", "quadruped_run"),
    ("particle", "particle_around"),
]


def _rate(fn, n: int, rounds: int = 3) -> tuple[float, float, float]:
    fn()
    rates = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        rates.append(n / (time.perf_counter() - t0))
    return statistics.median(rates), min(rates), max(rates)


def _default_renderer(suite: str, task):
    """A render() callable with the library defaults, on a fresh env (or None: no default)."""
    if suite == "metaworld":
        import gymnasium as gym
        import metaworld  # noqa: F401 - registers the Meta-World ids

        env = gym.make(
            "Meta-World/MT1",
            env_name=task.env_name,
            seed=0,
            render_mode="rgb_array",
            width=84,
            height=84,
            camera_name=task.camera,
            disable_env_checker=True,
        )
        env.reset()
        return env.render, env.close
    if suite == "fetch":
        import gymnasium as gym
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
        cam = dict(task.camera)
        cam["lookat"] = np.asarray(cam["lookat"])
        env = gym.make(
            task.env_id,
            render_mode="rgb_array",
            width=84,
            height=84,
            default_camera_config=cam,
            disable_env_checker=True,
        )
        env.reset(seed=0)
        return env.render, env.close
    if suite == "dmc":
        from dm_control import suite as dmc_suite

        env = dmc_suite.load(task.domain, task.task, task_kwargs={"random": 0})
        env.reset()
        return (lambda: env.physics.render(84, 84, camera_id=task.camera)), env.close
    return None


def row(suite: str, task_name: str, frames: int) -> str:
    from rot.envs import make_env

    suite_cfg = OmegaConf.load(CFGS / "suite" / f"{suite}.yaml")
    del suite_cfg["defaults"]  # the schema (rot/envs/suites.py) is Hydra's; the values are here
    task = OmegaConf.load(CFGS / "task" / f"{task_name}.yaml")
    env = make_env(suite_cfg, task, "pixels", seed=0)
    try:
        env.reset()
        inner = env.suite_env
        rng = np.random.default_rng(0)
        action = rng.uniform(-1, 1, env.action_shape).astype(np.float32)
        inner.render()
        ours = _rate(inner.render, frames)
        count = [0]

        def step() -> None:  # reset every 400 steps (Meta-World raises past 500)
            count[0] += 1
            if count[0] % 400 == 0:
                inner.reset()
            inner.step(action)

        steps = _rate(step, 10 * frames)
    finally:
        env.close()
    made = _default_renderer(suite, task)
    if made is None:
        return (
            f"| {suite} {task_name} | {ours[0]:.0f} ({ours[1]:.0f}-{ours[2]:.0f}) | — | — | "
            f"{steps[0]:.0f} |"
        )
    render, close = made
    try:
        default = _rate(render, max(20, frames // 5))
    finally:
        close()
    return (
        f"| {suite} {task_name} | {ours[0]:.0f} ({ours[1]:.0f}-{ours[2]:.0f}) | "
        f"{default[0]:.0f} ({default[1]:.0f}-{default[2]:.0f}) | {ours[0] / default[0]:.1f}x | "
        f"{steps[0]:.0f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--only", default=None, help="a suite or task name")
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    print(f"MUJOCO_GL={os.environ['MUJOCO_GL']}, 84x84")
    print("| scene | ours frames/s | default frames/s | speedup | physics steps/s (no render) |")
    print("|---|---|---|---|---|")
    for suite, task in SCENES:
        if args.only and args.only not in (suite, task):
            continue
        print(row(suite, task, args.frames), flush=True)


if __name__ == "__main__":
    main()
