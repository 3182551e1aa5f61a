"""Expert demo collection: the suites' scripted experts, or a trained state-based expert."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot import paths
from rot.config_check import check_config
from rot.demos import Demos, save_demos
from rot.envs import Env, make_env
from rot.episode import Episode, EpisodeBuilder


def trained_expert(path: str | Path, cfg: DictConfig, env: Env, device="cpu"):
    """The policy mean of an expert saved by ``scripts/train_expert.py`` (state-based), checked
    against ``cfg``'s suite and task. Returns ``act(features (d,)) -> action (A,)``."""
    from omegaconf import OmegaConf

    from rot import checkpoint, factory

    state = checkpoint.load(path)
    want = {"suite": cfg.suite.name, "task": cfg.task.name, "obs_type": "features"}
    checkpoint.check_meta(state, want, f"expert {path}")
    agent = factory.make_agent(OmegaConf.create(state["config"]), env, device)
    agent.load_state_dict(state["agent"])
    agent.train(False)
    return lambda features: agent.act(features, step=0, eval_mode=True)


def _scripted(env: Env):
    return lambda _features: env.suite_env.expert_action()


def keep(episode: Episode, cfg: DictConfig) -> bool:
    """Success (suites that have it) and return >= ``cfg.min_return`` (when set)."""
    if cfg.suite.has_success and not episode.succeeded(cfg.suite.success_at_end):
        return False
    return cfg.min_return is None or float(episode.env_rewards.sum()) >= cfg.min_return


def collect_demos(cfg: DictConfig, out: Path) -> Demos:
    """Roll out the expert until ``cfg.num_demos`` episodes pass :func:`keep`.

    ``cfg.expert``: ``scripted`` (the suite's controller) or the path of a trained expert
    (``scripts/train_expert.py``; it acts on features while pixels are recorded).

    Episode ``i`` uses env seed ``cfg.seed + i`` (so the file is reproducible and each demo's seed
    is stored). At most ``cfg.max_attempts`` episodes are tried; then it fails clearly.
    """
    check_config(cfg)
    kept: list = []
    seeds: list[int] = []
    trained = None  # the loaded expert, when not scripted
    for attempt in range(cfg.max_attempts):
        if len(kept) == cfg.num_demos:
            break
        seed = int(cfg.seed + attempt)
        env = make_env(cfg.suite, cfg.task, "features", seed=seed, record_pixels=cfg.record_pixels)
        try:
            if cfg.expert == "scripted":
                policy = _scripted(env)
            else:
                if trained is None:
                    where = cfg.expert_path if cfg.expert == "trained" else cfg.expert
                    trained = trained_expert(paths.resolve(where), cfg, env)
                policy = trained
            builder = EpisodeBuilder()
            ts = env.reset()
            builder.start(ts)
            while not ts.last:
                action = policy(ts.features)
                ts = env.step(action)
                builder.add(action, ts)
            episode = builder.build()
        finally:
            env.close()
        ok = keep(episode, cfg)
        print(
            f"attempt {attempt} seed {seed}: return {episode.env_rewards.sum():.1f} kept {ok}",
            flush=True,
        )
        if ok:
            kept.append(episode)
            seeds.append(seed)
    if len(kept) < cfg.num_demos:
        raise RuntimeError(
            f"only {len(kept)} of {cfg.num_demos} {cfg.task.name} demos passed (success, "
            f"min_return={cfg.min_return}) in {cfg.max_attempts} attempts; raise max_attempts "
            f"or lower min_return, or train a better expert"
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
