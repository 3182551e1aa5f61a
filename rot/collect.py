"""Expert demo collection with the suites' scripted experts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot.demos import Demos, save_demos
from rot.envs import make_env
from rot.episode import EpisodeBuilder


def collect_demos(cfg: DictConfig, out: Path) -> Demos:
    """Roll out the scripted expert until ``cfg.num_demos`` successful episodes are recorded.

    Episode ``i`` uses env seed ``cfg.seed + i`` (so the file is reproducible and each demo's seed
    is stored). At most ``cfg.max_attempts`` episodes are tried; then it fails clearly.
    """
    kept: list = []
    seeds: list[int] = []
    for attempt in range(cfg.max_attempts):
        if len(kept) == cfg.num_demos:
            break
        seed = int(cfg.seed + attempt)
        env = make_env(cfg.suite, cfg.task, "features", seed=seed, record_pixels=cfg.record_pixels)
        try:
            builder = EpisodeBuilder()
            ts = env.reset()
            builder.start(ts)
            while not ts.last:
                action = env.suite_env.expert_action()
                ts = env.step(action)
                builder.add(action, ts)
            episode = builder.build()
        finally:
            env.close()
        ok = episode.succeeded(cfg.suite.success_at_end)
        print(
            f"attempt {attempt} seed {seed}: return {episode.env_rewards.sum():.1f} success {ok}",
            flush=True,
        )
        if ok:
            kept.append(episode)
            seeds.append(seed)
    if len(kept) < cfg.num_demos:
        raise RuntimeError(
            f"only {len(kept)} of {cfg.num_demos} successful {cfg.task.name} demos in "
            f"{cfg.max_attempts} attempts; raise max_attempts"
        )
    demos = Demos(
        suite=cfg.suite.name,
        task=cfg.task.name,
        features=np.stack([e.features for e in kept]),
        actions=np.stack([e.actions for e in kept]),
        rewards=np.stack([e.env_rewards for e in kept]),
        successes=np.stack([e.successes for e in kept]),
        seeds=np.asarray(seeds, dtype=np.int64),
        pixels=np.stack([e.pixels for e in kept]) if cfg.record_pixels else None,
    )
    save_demos(out, demos)
    return demos
