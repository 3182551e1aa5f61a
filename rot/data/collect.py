"""Expert demo collection: the suites' scripted experts, or a trained state-based expert."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot import paths
from rot.config_check import check_config
from rot.data.demos import DemoError, Demos, save_demos
from rot.data.episode import Episode, EpisodeBuilder
from rot.envs import Env, make_env


def trained_expert(path: str | Path, cfg: DictConfig, env: Env, device="cpu"):
    """The policy mean of an expert saved by ``scripts/train_expert.py`` (state-based), checked
    against ``cfg``'s suite and task. Returns ``act(features (d,)) -> action (A,)``."""
    from omegaconf import OmegaConf

    from rot.training import checkpoint, factory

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
    (``scripts/train_expert.py``; it acts on features).

    Episode ``i`` uses env seed ``cfg.seed + i`` (so the file is reproducible and each demo's seed
    is stored). The simulator state of every step is stored (pixels are rendered from it on
    use, ``rot/data/demo_frames.py``), where the env has one; ``cfg.record_pixels`` also stores
    the frames (an env without a state needs them for pixel runs). At most
    ``cfg.max_attempts`` episodes are tried; then it fails clearly.
    """
    check_config(cfg, "collect_demos")
    kept: list = []
    kept_states: list[np.ndarray | None] = []
    failed = 0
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
            episode, states = _rollout(env, policy)
            if attempt == 0 and env.suite_env.reports_success and not cfg.suite.has_success:
                print(
                    f"note: {cfg.task.name} reports success (info['is_success'] or "
                    f"info['success']), but suite.has_success=false: episodes are kept by "
                    f"return (min_return); suite.has_success=true keeps only successes",
                    file=sys.stderr, flush=True,
                )  # fmt: skip
        finally:
            env.close()
        ok = keep(episode, cfg)
        print(
            f"attempt {attempt} seed {seed}: return {episode.env_rewards.sum():.1f} kept {ok}",
            flush=True,
        )
        failed += not ok
        if ok:
            kept.append(episode)
            kept_states.append(states)
            seeds.append(seed)
    tried = len(kept) + failed
    print(
        f"kept {len(kept)} of {tried} attempts: the expert passed on "
        f"{len(kept) / max(tried, 1):.0%} of them",
        flush=True,
    )
    if len(kept) < cfg.num_demos:
        raise DemoError(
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
        states=None if kept_states[0] is None else np.stack(kept_states),  # type: ignore[arg-type]
        pixels=np.stack([e.pixels for e in kept]) if cfg.record_pixels else None,
    )
    save_demos(out, demos)
    return demos


def replay_states(demos: Demos, suite_cfg: DictConfig, task_cfg: DictConfig) -> np.ndarray:
    """The simulator states ``(N, T+1, S)`` of demos recorded without them (schema version 1):
    each demo's actions replayed from a reset with its collection seed.

    Raises :class:`~rot.data.demos.DemoError` unless every replayed step reproduces the recorded
    features bit for bit (a different simulator build, or demos not made by this collector)."""
    out = []
    for i, (seed, actions) in enumerate(zip(demos.seeds, demos.actions, strict=True)):
        where = f"{demos.suite}/{demos.task} demo {i} (seed {seed})"
        env = make_env(suite_cfg, task_cfg, "features", seed=int(seed))
        try:
            episode, states = _rollout(env, _replayed(actions, where))
        finally:
            env.close()
        if episode.features.shape != demos.features[i].shape:
            raise DemoError(
                f"{where}: the env's episode has {len(episode.features)} observations, the "
                f"demo {len(demos.features[i])}; recollect instead"
            )
        gap = float(np.abs(episode.features - demos.features[i]).max())
        if gap != 0.0:
            raise DemoError(
                f"{where}: replaying its actions does not reproduce its features (max "
                f"difference {gap:.3g}); recollect instead"
            )
        if states is None:
            raise DemoError(f"{where}: the env has no simulator state to replay")
        out.append(states)
    return np.stack(out)


def _replayed(actions: np.ndarray, where: str):
    """A policy that plays ``actions`` ``(T, A)`` in turn, whatever it sees."""
    steps = iter(actions)

    def policy(_features: np.ndarray) -> np.ndarray:
        action = next(steps, None)
        if action is None:
            raise DemoError(f"{where}: the env's episode is longer than the demo; recollect it")
        return action

    return policy


def _rollout(env: Env, policy) -> tuple[Episode, np.ndarray | None]:
    """One episode of ``policy(features) -> action``, and the simulator state ``(T+1, S)`` of
    every step (what its frames are rendered from later; None for an env without one)."""
    builder = EpisodeBuilder()
    ts = env.reset()
    builder.start(ts)
    record = env.suite_env.has_state
    states = [env.suite_env.get_state()] if record else []
    while not ts.last:
        action = policy(ts.features)
        ts = env.step(action)
        builder.add(action, ts)
        if record:
            states.append(env.suite_env.get_state())
    return builder.build(), np.stack(states) if record else None
