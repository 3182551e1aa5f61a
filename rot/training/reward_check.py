"""Does the trajectory-matching reward rank behaviour the way the task does, at ROT's start?
(``scripts/check_reward.py``)

Before a run, a researcher can ask whether the OT reward against their demos prefers the expert's
behaviour to the BC policy's: ROT can only improve on its BC start where it does. This plays a few
policies on the run's eval env (every policy on the same fixed episodes) and scores each episode
as :meth:`~rot.rewarders.ot.ClosestDemoRewarder.relabel` does at the run's first episode: in the
BC checkpoint's target features, against the closest demo (the ``top_k`` closest with OTR's
``top_k``).

The policies:

- ``bc``: the agent's eval action after loading BC, ROT's frame-0 policy (BC's mean action; with
  a residual or IBRL's selection, what they make of it);
- ``agent``: with ``check_from``, a run's checkpoint: that run's eval action at that frame;
- ``bc_noise``: BC's mean plus Gaussian noise of std ``check_noise``, clipped to [-1, 1];
- ``random``: uniform actions in [-1, 1];
- ``expert``: the suite's scripted expert, where the env has one;
- ``demo_replay``: the demos' recorded actions played open loop (eval episode k plays demo k mod
  N's, holding its last action past its end): what copying the demos' motion, blind to where
  this episode's objects are, is paid;
- ``demos``: each of the run's demos scored against the others (leave-one-out), with 2 demos or
  more: an expert episode that is not among the demos it is scored against (BC was trained on
  it). With ``top_k`` = N it averages the N-1 others.

The OT return is unscaled (transitions 1..T; the scale is one positive number for a whole run, so
it changes no order). :func:`summarize` gives each policy's means, ``P(OT return > bc's)`` over
all pairs of their episodes, and, episode by episode where one of the policy and BC succeeded and
the other did not, how often the OT return is higher for the one that succeeded and by how much
on average (:func:`sides_with_success`); :func:`rank_correlation`, the Spearman correlation of the
OT return with the env return over the rollouts. ``check_policies`` picks the policies
(``bc`` always: every comparison is against it).

``check_from`` asks the same later in a run: the reward is the checkpoint's (its target features
refreshed as at that frame, :meth:`~rot.rewarders.target.DemoFeatureRewarder.load_state_dict`), and
its agent plays beside BC. It must be a run of the same keys (suite, task, seed, demos, agent and
rewarder settings) from the same BC start; else one line names the first that differs.
"""

from __future__ import annotations

import csv
import dataclasses
import zlib
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from rot import paths
from rot.config_check import check_config, component_settings
from rot.data.episode import Episode, EpisodeBuilder, succeeded
from rot.envs import Env
from rot.envs.base import TimeStep
from rot.errors import CheckpointError, ConfigError
from rot.rewarders.ot import ClosestDemoRewarder
from rot.run_settings import CHECK_POLICIES, RewardCheckSettings
from rot.settings import Settings
from rot.training import checkpoint, factory
from rot.utils import resolve_device, set_seed

POLICIES = CHECK_POLICIES
"""The policies in the order they are played and reported (``check_policies`` picks among them)."""


@dataclass(frozen=True)
class EpisodeScore:
    """One scored episode: its policy, index, env return, success (None: the suite reports
    none), unscaled OT return against the closest demo and that demo's index."""

    policy: str
    episode: int
    env_return: float
    success: float | None
    ot_return: float
    demo: int


def closest_return(
    per_demo: torch.Tensor, top_k: int = 1, exclude: int | None = None
) -> tuple[float, int]:
    """``(N, T+1)`` unscaled rewards against each demo -> the return (transitions 1..T) against
    the closest demo (the mean over the ``top_k`` closest), and the closest demo's index, as
    :meth:`~rot.rewarders.ot.ClosestDemoRewarder.relabel` ranks them. ``exclude``: a demo left
    out (the episode is that demo)."""
    totals = per_demo[:, 1:].sum(-1).double()
    if exclude is not None:
        if len(totals) < 2:
            raise ValueError("leave-one-out needs at least 2 demos")
        totals[exclude] = -torch.inf
    k = min(top_k, len(totals) - (exclude is not None))
    chosen = torch.argsort(totals, descending=True, stable=True)[:k]
    return float(totals[chosen].mean()), int(chosen[0])


def superiority(x: np.ndarray, y: np.ndarray) -> float:
    """``P(X > Y)`` over all pairs of a value of ``x`` and one of ``y`` (ties count 1/2): the
    Mann-Whitney U over ``len(x) * len(y)``."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(x) == 0 or len(y) == 0:
        raise ValueError("superiority needs values on both sides")
    diff = x[:, None] - y[None, :]
    return float(((diff > 0) + 0.5 * (diff == 0)).mean())


def rank_correlation(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation of ``x`` and ``y`` (NaN where either is constant)."""
    from scipy.stats import spearmanr

    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    return float(spearmanr(x, y).statistic)


@dataclass(frozen=True)
class PolicySummary:
    """A policy's episodes: how many, mean env return, success rate (None: no success flag),
    mean OT return, ``P(OT return > bc's)`` (None for ``bc`` itself), ``P(OT return > the
    expert's)`` (None for the expert itself, or without one: is a policy paid more than the
    behaviour the demos show?) and, paired with BC's episodes, :func:`sides_with_success` (None
    for ``bc``, the demos and suites without success)."""

    policy: str
    episodes: int
    env_return: float
    success: float | None
    ot_return: float
    above_bc: float | None
    sides_with_success: tuple[int, int, float] | None = None
    above_expert: float | None = None


def sides_with_success(
    scores: list[EpisodeScore], bc: list[EpisodeScore]
) -> tuple[int, int, float] | None:
    """Paired by episode (every policy plays the same fixed episodes): of the ``n`` episodes on
    which exactly one of the policy and BC succeeded, the ``k`` on which the successful one has
    the higher OT return, and the mean over the ``n`` of its OT return minus the other's (NaN
    for ``n = 0``): ``(k, n, margin)``. None without success flags."""
    if not any(s.success is not None for s in scores):
        return None
    bc_by_episode = {s.episode: s for s in bc}
    differences = []
    for s in scores:
        other = bc_by_episode.get(s.episode)
        if other is None or s.success is None or other.success is None:
            continue
        if s.success == other.success:
            continue
        winner, loser = (s, other) if s.success > other.success else (other, s)
        differences.append(winner.ot_return - loser.ot_return)
    k = sum(d > 0 for d in differences)
    margin = float(np.mean(differences)) if differences else float("nan")
    return k, len(differences), margin


def format_sides(sides: tuple[int, int, float] | None) -> str:
    """``k of n (+margin)``; blank for None."""
    if sides is None:
        return ""
    k, n, margin = sides
    return f"{k} of {n}" + (f" ({margin:+.3f})" if n else "")


def summarize(scores: list[EpisodeScore]) -> list[PolicySummary]:
    """One row per policy, in :data:`POLICIES` order (the demos are other episodes than the
    rollouts': no pairing for them)."""
    by_policy = {p: [s for s in scores if s.policy == p] for p in POLICIES}
    bc_ot = np.array([s.ot_return for s in by_policy["bc"]])
    expert_ot = np.array([s.ot_return for s in by_policy["expert"]])
    rows = []
    for policy, group in by_policy.items():
        if not group:
            continue
        ot_returns = np.array([s.ot_return for s in group])
        flags = [s.success for s in group if s.success is not None]
        rows.append(
            PolicySummary(
                policy=policy,
                episodes=len(group),
                env_return=float(np.mean([s.env_return for s in group])),
                success=float(np.mean(flags)) if flags else None,
                ot_return=float(ot_returns.mean()),
                above_bc=None
                if policy == "bc" or not len(bc_ot)
                else superiority(ot_returns, bc_ot),
                sides_with_success=None
                if policy in ("bc", "demos")
                else sides_with_success(group, by_policy["bc"]),
                above_expert=None
                if policy == "expert" or not len(expert_ot)
                else superiority(ot_returns, expert_ot),
            )
        )
    return rows


def summary_table(scores: list[EpisodeScore]) -> str:
    """The printed report: a markdown table of :func:`summarize` and the rank correlation."""
    lines = [
        "| policy | episodes | env return | success | OT return | P(OT return > bc's) "
        "| OT sides with success, vs bc (mean margin) | P(OT return > expert's) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in summarize(scores):
        success = "" if r.success is None else f"{r.success:.2f}"
        above = "" if r.above_bc is None else f"{r.above_bc:.2f}"
        sides = format_sides(r.sides_with_success)
        over = "" if r.above_expert is None else f"{r.above_expert:.2f}"
        lines.append(
            f"| {r.policy} | {r.episodes} | {r.env_return:.2f} | {success} | "
            f"{r.ot_return:.3f} | {above} | {sides} | {over} |"
        )
    rollouts = [s for s in scores if s.policy != "demos"]
    rho = rank_correlation(
        np.array([s.ot_return for s in rollouts]), np.array([s.env_return for s in rollouts])
    )
    lines.append("")
    lines.append(
        f"Spearman correlation of the OT return with the env return over the "
        f"{len(rollouts)} rollouts: {rho:.2f}"
    )
    return "\n".join(lines)


def play(env: Env, act: Callable[[TimeStep], np.ndarray]) -> Episode:
    """One episode of ``act`` (a time step -> an action ``(A,)``) on ``env``."""
    builder = EpisodeBuilder()
    ts = env.reset()
    builder.start(ts)
    while not ts.last:
        action = act(ts)
        ts = env.step(action)
        builder.add(action, ts)
    return builder.build()


class DemoReplay:
    """Open-loop playback of recorded actions ``(N, T, A)``: episode k (counted by its first time
    step) plays demo k mod N's actions in order, then repeats its last one."""

    def __init__(self, actions: np.ndarray) -> None:
        self.actions = np.asarray(actions, dtype=np.float32)
        self.episode, self.t = -1, 0

    def __call__(self, ts: TimeStep) -> np.ndarray:
        if ts.first:
            self.episode, self.t = self.episode + 1, 0
        demo = self.actions[self.episode % len(self.actions)]
        action = demo[min(self.t, len(demo) - 1)]
        self.t += 1
        return action


def _settings(node: DictConfig, key: str, where: str) -> tuple[str, Settings | None]:
    """A component node's ``_target_`` and its settings, every key the node lacks at its default
    (a checkpoint saved before a key existed compares as that default)."""
    try:
        return str(node._target_), component_settings(node, key)
    except ConfigError as e:
        raise ConfigError(f"{where}: the run's settings do not load in this code: {e}") from None


def _first_difference(here: Settings | None, there: Settings | None) -> str | None:
    """The first field of two settings dataclasses that differs (None: all equal)."""
    if here is None or there is None:
        return None
    for field in dataclasses.fields(here):  # type: ignore[arg-type]
        if getattr(here, field.name) != getattr(there, field.name):
            return field.name
    return None


def run_checkpoint(cfg: DictConfig, path: str, agent, bc_path: Path) -> dict:
    """A ``train_rot`` checkpoint (``check_from``), checked against the check's own keys: the same
    suite, task, observations, shapes and seed (:func:`~rot.training.checkpoint.check_meta`),
    demos, agent and rewarder settings, and, where the run kept its frozen BC policy, the same BC
    start as ``agent`` (loaded from ``bc_path``)."""
    state = checkpoint.load(paths.resolve(path))
    where = f"check_from={path}"
    if state.get("kind") != "run":
        raise CheckpointError(
            f"{where} is a {state.get('kind')!r} checkpoint, not a train_rot run's "
            "(<run>/checkpoints/last)"
        )
    checkpoint.check_meta(state, checkpoint.meta(cfg, agent), where)
    saved = OmegaConf.create(state["config"])
    hint = "(pass the run's own keys, method= included)"
    for key, want, got in [
        ("num_demos", saved.num_demos, cfg.num_demos),
        ("the demo file", str(paths.demo_file(saved)), str(paths.demo_file(cfg))),
    ]:
        if want != got:
            raise ConfigError(
                f"{where}: the run had {key} {want!r}, these keys give {got!r} {hint}"
            )
    for node in ("agent", "rewarder"):
        (target, here), (was, there) = (_settings(c[node], node, where) for c in (cfg, saved))
        if target != was:
            raise ConfigError(f"{where}: the run's {node} was {was}, these keys give {target}")
        field = _first_difference(here, there)
        if field is not None:
            raise ConfigError(
                f"{where}: the run had {node}.{field}={getattr(there, field)!r}, these keys give "
                f"{getattr(here, field)!r} {hint}"
            )
    frozen = state["agent"].get("bc_actor")
    if frozen is not None and any(
        not torch.equal(v, frozen[k]) for k, v in agent.actor.state_dict().items()
    ):
        raise CheckpointError(f"{where}: the run started from another BC checkpoint than {bc_path}")
    return state


def _has_expert(env: Env) -> bool:
    env.reset()
    try:
        env.suite_env.expert_action()
    except NotImplementedError:
        return False
    return True


def check_reward(cfg: DictConfig, out_dir: str | Path) -> list[EpisodeScore]:
    """Play and score the policies (module docstring) with the run config ``cfg`` (a
    ``train_rot`` config and the ``check_*`` keys), write ``reward_check.csv`` and
    ``reward_check.md`` to ``out_dir``; returns the scored episodes."""
    s = check_config(cfg, "check_reward")
    assert isinstance(s, RewardCheckSettings)
    if not s.load_bc:
        raise ConfigError(
            "check_reward scores ROT's start from the BC checkpoint: it needs load_bc=true"
        )
    set_seed(s.seed)
    device = resolve_device(s.device)
    env = factory.make_eval_env(cfg)
    try:
        demos = factory.load_task_demos(cfg, env)
        agent = factory.make_agent(cfg, env, device)
        bc_path = factory.load_bc_into(agent, cfg)
        rewarder = factory.make_rewarder(cfg, demos, agent, env.obs_spec, device)
        if not isinstance(rewarder, ClosestDemoRewarder):
            raise ConfigError(
                f"check_reward scores trajectory-matching rewards (OT, stepwise); "
                f"{cfg.rewarder._target_} is not one"
            )
        top_k = rewarder.settings.top_k
        # one generator per policy, from the seed and its name: a policy's draws do not depend
        # on which others check_policies plays
        rngs = {p: np.random.default_rng([s.seed, zlib.crc32(p.encode())]) for p in POLICIES}
        noise, num_episodes = s.check_noise, s.check_episodes
        agent.train(False)

        def bc(ts: TimeStep) -> np.ndarray:
            return agent.act(ts.observation, 0, eval_mode=True)

        wanted = set(s.check_policies)
        policies: dict[str, Callable[[TimeStep], np.ndarray]] = {
            "bc": bc,
            "bc_noise": lambda ts: np.clip(
                bc(ts) + rngs["bc_noise"].normal(0.0, noise, env.action_shape), -1.0, 1.0
            ).astype(np.float32),
            "random": lambda ts: (
                rngs["random"].uniform(-1.0, 1.0, env.action_shape).astype(np.float32)
            ),
        }
        if s.check_from is not None:  # a later point of a run: its reward and its agent
            state = run_checkpoint(cfg, s.check_from, agent, bc_path)
            rewarder.load_state_dict(state["rewarder"])
            run_agent = factory.make_agent(cfg, env, device)
            run_agent.load_state_dict(state["agent"])
            run_agent.train(False)
            step = int(state["counters"]["step"])
            policies["agent"] = lambda ts: run_agent.act(ts.observation, step, eval_mode=True)
        episodes_rng = env.suite_env.get_rng_state()  # the run's eval episodes, from the first
        if "expert" in wanted and _has_expert(env):  # (its probe reset draws an episode: the
            policies["expert"] = lambda ts: env.suite_env.expert_action()  # state is restored)
        policies["demo_replay"] = DemoReplay(demos.actions)
        policies = {
            name: policies[name] for name in POLICIES if name in wanted and name in policies
        }
        has_success = bool(cfg.suite.get("has_success", True))
        at_end = bool(cfg.suite.get("success_at_end", False))
        scores: list[EpisodeScore] = []
        with torch.no_grad():
            for name, act in policies.items():
                env.suite_env.set_rng_state(episodes_rng)  # every policy on the same episodes
                for i in range(num_episodes):
                    episode = play(env, act)
                    per_demo = rewarder.demo_rewards(rewarder.episode_features(episode))
                    ot_return, demo = closest_return(per_demo, top_k)
                    success = float(episode.succeeded(at_end)) if has_success else None
                    scores.append(
                        EpisodeScore(
                            name, i, float(episode.env_rewards.sum()), success, ot_return, demo
                        )
                    )
            demo_features = rewarder.demo_features()
            if "demos" in wanted and len(demo_features) >= 2:
                for i in range(len(demo_features)):
                    per_demo = rewarder.demo_rewards(demo_features[i])
                    ot_return, demo = closest_return(per_demo, top_k, exclude=i)
                    success = float(succeeded(demos.successes[i], at_end)) if has_success else None
                    scores.append(
                        EpisodeScore(
                            "demos", i, float(demos.rewards[i].sum()), success, ot_return, demo
                        )
                    )
    finally:
        env.close()
    write(scores, Path(out_dir))
    return scores


def write_csv(path: Path, groups: list[tuple[dict[str, object], list[EpisodeScore]]]) -> None:
    """One row per episode: each group's leading columns (say ``task`` and ``seed``; the same
    names in every group), then the :class:`EpisodeScore` fields (``success`` empty for None)."""
    leading = list(groups[0][0]) if groups else []
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*leading, *EpisodeScore.__dataclass_fields__])
        writer.writeheader()
        for columns, scores in groups:
            writer.writerows({**columns, **asdict(score)} for score in scores)


def write(scores: list[EpisodeScore], out_dir: Path) -> None:
    """``reward_check.csv`` (one row per episode) and ``reward_check.md`` (the summary)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(out_dir / "reward_check.csv", [({}, scores)])
    (out_dir / "reward_check.md").write_text(summary_table(scores) + "\n")


def score_of(row: dict[str, str]) -> EpisodeScore:
    """One row of a ``reward_check.csv`` (:func:`write`) as an :class:`EpisodeScore`."""
    return EpisodeScore(
        policy=row["policy"],
        episode=int(row["episode"]),
        env_return=float(row["env_return"]),
        success=None if row["success"] == "" else float(row["success"]),
        ot_return=float(row["ot_return"]),
        demo=int(row["demo"]),
    )


def read(path: str | Path) -> list[EpisodeScore]:
    """A ``reward_check.csv`` (:func:`write`) back as :class:`EpisodeScore` rows."""
    with open(path) as f:
        return [score_of(r) for r in csv.DictReader(f)]
