"""Demos in and out of Minari, Farama's offline-RL dataset format (the optional ``minari`` extra:
``pip install -e '.[minari]'``; nothing in the training path imports it).

Out (:func:`export_minari`): our demos of a ``suite=gymnasium`` task as a Minari dataset that
``minari.load_dataset`` opens: the features as the observations (a ``Box``: for a ``Dict`` env,
the flattened features this project trains on), the actions on the env's bounds, the env reward,
``infos["success"]`` and, where the demos hold them, ``infos["state"]`` ``(S,)`` per observation
(``T+1``: the reset's first, as Minari's ``DataCollector`` records infos)
(the simulator states pixels are re-rendered from), each episode's collection seed, and the
task's env spec (with its ``make_kwargs``). An episode that terminated early ends there, with
``terminations[-1]`` true: its absorbing tail (:func:`absorbing_from`: the observation, and the
state where there is one, repeated bit for bit with reward 0 to the end) is left out; the others
run the task's ``T`` steps and end truncated. Importing the export pads the tail back, with zero
actions (the env ignored the actions recorded there); every other array comes back identical,
the actions too where the env's bounds are ``[-1, 1]`` (on other bounds the env's float32 action
rounds ``centre + u * half``: within one float32 ulp). Demos of another ``T`` (another
``suite.action_repeat`` or episode length) or of other widths than the task's env are refused.
An episode that terminates on its very step ``T`` cannot be told from one truncated there (the
demo schema keeps no termination flag): it is exported as truncated.

In (:func:`import_minari`): a local dataset (an id under ``MINARI_DATASETS_PATH``, or a path)
into our schema, checked against the task's env: its env id, its observation space (the env's own,
flattened as the suite does; a ``Box`` of the features for a ``Box`` env, or for a ``Dict`` env only
from our own export, whose description names the keys) and its action space, bounds included,
else one :class:`~rot.data.demos.DemoError` line. Actions are mapped back to ``[-1, 1]``. Episodes
must have the task's ``T`` steps: one that terminated earlier is padded with its absorbing state
(the last observation, reward 0, zero action, the success it ended with: what the suite's env
does after a termination); a
shorter one that was truncated is dropped; a longer one is cut to ``T``. Successes come from
``infos["is_success"]`` or ``infos["success"]`` (else none); states from ``infos["state"]``, or
from ``infos["qpos"]`` and ``infos["qvel"]`` of every observation (else none: pixels cannot be
rendered, ``obs_type=features`` only). A goal env, or one whose reset moves parts of its model
(:func:`reset_moves_model`), keeps its states only where a reset of every episode's seed gives
that episode's first observation (the goal, or those parts, are drawn from the reset, not from the
state). Seeds from ``2**63`` on are held as int64 (:func:`_seed`). What an import drops, and a
dataset without an env spec (only its spaces checked), is said in one ``note:`` line on stderr.
Nothing is downloaded.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from rot.data.demos import DemoError, Demos
from rot.envs.gymnasium_suite import GymnasiumEnv, env_action, one_line, unit_action


def _minari():
    """The ``minari`` module, or one :class:`~rot.errors.ConfigError` line saying how to get it."""
    try:
        import minari
    except ImportError:
        from rot.errors import ConfigError

        raise ConfigError(
            "Minari is not installed: pip install -e '.[minari]' (the optional extra)"
        ) from None
    return minari


def _open(dataset: str | Path):
    """A local dataset by path (its folder or its ``data`` folder) or by id."""
    minari = _minari()
    path = Path(dataset)
    if path.exists():
        data = path / "data" if (path / "data").is_dir() else path
        try:
            return minari.MinariDataset(data)
        except Exception as e:
            raise DemoError(f"{path} is not a Minari dataset: {e}") from None
    try:
        return minari.load_dataset(str(dataset), download=False)
    except Exception as e:
        root = os.environ.get("MINARI_DATASETS_PATH", "~/.minari/datasets")
        raise DemoError(f"no local Minari dataset {dataset!r} (under {root}): {e}") from None


_EXPORTED = "expert demos exported by rot: observations are the features rot trains on ({keys})"
"""Our exports' description: it names the Dict keys the features concatenate (None: a Box)."""


def _description(ds) -> str | None:
    return ds.storage.metadata.get("description")


def _make_kwargs(spec, defaults: dict) -> dict:
    """An env spec's ``gymnasium.make`` kwargs over its constructor's ``defaults``, as JSON values
    (a dataset's spec went through JSON), without ``render_mode`` (how frames are drawn, not the
    env): two specs that make the same env give the same dict, whether a default was passed or
    left out."""
    import json

    kwargs = {k: v for k, v in {**defaults, **(spec.kwargs or {})}.items() if k != "render_mode"}
    return json.loads(json.dumps(kwargs, default=str))


def _defaults(spec) -> dict:
    """The keyword defaults of the constructor behind ``spec``'s entry point (``{}`` where they
    cannot be read)."""
    import inspect

    from gymnasium.envs.registration import load_env_creator

    try:
        entry = spec.entry_point
        creator = load_env_creator(entry) if isinstance(entry, str) else entry
        params = inspect.signature(creator).parameters.values()
    except Exception:  # an entry point that does not load, or has no signature
        return {}
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}


def _seed(meta: dict) -> int | None:
    """An episode's reset seed as our demos hold it, an int64: Minari's ``DataCollector`` draws
    unsigned 64-bit seeds, and those from ``2**63`` on are held as ``seed - 2**64`` (two's
    complement; :class:`GymnasiumEnv` and :func:`export_minari` take them back). None: no seed,
    or one outside 64 bits."""
    seed = meta.get("seed")
    if seed is None or not -(2**63) <= int(seed) < 2**64:
        return None
    seed = int(seed)
    return seed - 2**64 if seed >= 2**63 else seed


def _lengths(lengths: list[int]) -> str:
    """Episode lengths for a one-line message: all of them where there are a few, else a range."""
    values = sorted(set(lengths))
    return (
        str(values)
        if len(values) <= 8
        else f"{len(values)} lengths from {values[0]} to {values[-1]}"
    )


def _note(where: str, what: str) -> None:
    """One line on stderr: what an import kept or dropped, and why."""
    print(f"note: {where}: {what}", file=sys.stderr, flush=True)


def import_minari(
    dataset: str | Path, env: GymnasiumEnv, suite: str, task: str, steps: int
) -> Demos:
    """The episodes of ``dataset`` as demos of ``suite``/``task`` (module docstring).

    Args:
        dataset: a local dataset id or path.
        env: the task's env (its spec, spaces and feature flattening are the reference).
        suite, task: the names the demos get.
        steps: ``T``, the task's agent steps per episode.
    """
    ds = _open(dataset)
    where = f"Minari dataset {dataset}"
    spec, task_spec = ds.spec.env_spec, env._env.spec
    if spec is None:
        _note(where, "it records no env spec: only its spaces are checked against the task's env")
    if spec is not None and task_spec is not None:
        if spec.id != task_spec.id:  # the registered id (a task's `module:id` imports module)
            raise DemoError(f"{where} is of env {spec.id}, the task's is {task_spec.id}")
        defaults = _defaults(task_spec)  # the same id: the same constructor
        theirs, ours_kw = _make_kwargs(spec, defaults), _make_kwargs(task_spec, defaults)
        differ = sorted(
            k for k in theirs.keys() | ours_kw.keys() if theirs.get(k) != ours_kw.get(k)
        )
        if differ:  # another env behind the id (Hopper's termination, a maze's goal)
            raise DemoError(
                f"{where} was made with {spec.id} kwargs { ({k: theirs.get(k) for k in differ}) }, "
                f"the task's are { ({k: ours_kw.get(k) for k in differ}) } (task.make_kwargs)"
            )
    obs_space, act_space = ds.observation_space, ds.action_space
    env_obs, env_act = env._env.observation_space, env._env.action_space
    # the env's own space, or a Box of the features only from our own export, whose description
    # names its keys (another tool's flattening, bounds or dtype are unknown)
    ours = (
        obs_space != env_obs
        and getattr(obs_space, "shape", None) == (env.features_dim,)
        and _description(ds) == _EXPORTED.format(keys=env._keys)
    )
    if obs_space != env_obs and not ours:
        raise DemoError(
            f"{where}: observation space {one_line(obs_space)} differs from the env's "
            f"{one_line(env_obs)}"
        )
    same_bounds = getattr(act_space, "shape", None) == env_act.shape and all(
        np.array_equal(getattr(act_space, b), getattr(env_act, b)) for b in ("low", "high")
    )
    if not same_bounds:  # actions on other bounds (a rescaling wrapper) would be mis-mapped
        raise DemoError(
            f"{where}: action space {one_line(act_space)} differs from the env's "
            f"{one_line(env_act)}"
        )
    low, high = np.asarray(env_act.low, np.float64), np.asarray(env_act.high, np.float64)
    # a goal env draws its goal at reset, and some envs move parts of the model there (Adroit's
    # door, object or target): the frames, drawn after a reset of the seed, hold the episode's
    # scene only where that reset gives the episode's first observation
    check_start = env._keys is not None or reset_moves_model(env)
    metadata = ds.storage.get_episode_metadata(ds.episode_indices)
    kept: dict[str, list] = {k: [] for k in ("features", "actions", "rewards", "successes")}
    seeds, states, lengths = [], [], []
    unseeded, other_start = 0, 0  # goal-env episodes whose goal a reset cannot give back
    short, cut = 0, 0  # episodes dropped (truncated before T steps), cut to T steps
    for episode, meta in zip(ds.iterate_episodes(), metadata, strict=True):
        n = len(episode.actions)
        lengths.append(n)
        ended = bool(np.asarray(episode.terminations)[-1])
        if n < steps and not ended:
            short += 1
            continue  # truncated short: no absorbing state to pad with
        cut += n > steps
        obs = episode.observations
        feats = (
            np.asarray(obs, np.float32).reshape(n + 1, -1)
            if ours
            else np.stack([env._features(_at(obs, t)) for t in range(n + 1)])
        )
        infos = episode.infos or {}
        success = infos.get("is_success", infos.get("success"))
        success = np.zeros(n, bool) if success is None else np.asarray(success, bool)[-n:]
        actions = unit_action(episode.actions, low, high)
        rewards = np.asarray(episode.rewards, np.float32)
        state = _states(infos, env, n)
        pad = max(0, steps - n)
        if pad:  # the absorbing state: the last observation, no reward, no action, and the
            # success the episode ended with (the suite's env holds it too)
            feats = np.concatenate([feats, np.repeat(feats[-1:], pad, 0)])
            actions = np.concatenate([actions, np.zeros((pad, actions.shape[1]), np.float32)])
            rewards = np.concatenate([rewards, np.zeros(pad, np.float32)])
            success = np.concatenate([success, np.full(pad, bool(n and success[-1]))])
            if state is not None:
                state = np.concatenate([state, np.repeat(np.asarray(state)[-1:], pad, 0)])
        seed = _seed(meta)
        if state is not None and check_start:  # the goal, or the moved parts, are not in the
            # state: the frames draw those of a reset of the seed, which must give this start
            if seed is None:
                state, unseeded = None, unseeded + 1
            else:
                first, _ = env._env.reset(seed=seed % 2**64)
                if not np.allclose(env._features(first), feats[0], rtol=1e-5, atol=1e-6):
                    state, other_start = None, other_start + 1
        kept["features"].append(feats[: steps + 1])
        kept["actions"].append(actions[:steps])
        kept["rewards"].append(rewards[:steps])
        kept["successes"].append(success[:steps])
        seeds.append(seed if seed is not None else int(meta["id"]))
        states.append(None if state is None else np.asarray(state, np.float64)[: steps + 1])
    if not seeds:
        raise DemoError(
            f"{where}: no episode has the task's {steps} steps (or terminated earlier); its "
            f"lengths: {_lengths(lengths)}"
        )
    if short or cut:
        said = [f"{short} dropped (truncated before {steps} steps)"] if short else []
        said += [f"{cut} cut to {steps} steps"] if cut else []
        _note(where, f"of {len(lengths)} episodes, {' and '.join(said)}")
    has_states = all(s is not None for s in states)
    if not has_states and any(s is not None for s in states):
        why = []
        if unseeded:
            why.append(f"{unseeded} have no reset seed")
        if other_start:
            why.append(
                f"{other_start} start elsewhere when reset with their seed (another goal or scene)"
            )
        why.append(f"{sum(s is None for s in states)} of {len(states)} hold no states in all")
        _note(where, f"pixels cannot be rendered ({'; '.join(why)}): obs_type=features only")
    return Demos(
        suite=suite,
        task=task,
        **{k: np.stack(v) for k, v in kept.items()},
        seeds=np.asarray(seeds, np.int64),
        states=np.stack(states) if has_states else None,  # type: ignore[arg-type]
    )


MODEL_FIELDS = (
    "body_pos", "body_quat", "geom_pos", "geom_quat", "geom_size", "site_pos", "site_quat",
)  # fmt: skip
"""The MuJoCo model's fields that a reset may change beside the state (``qpos``, ``qvel``)."""


def reset_moves_model(env: GymnasiumEnv, seeds: tuple[int, int] = (1, 2)) -> bool:
    """Whether resets of two seeds leave the MuJoCo model's :data:`MODEL_FIELDS` different (an
    env that places parts of its scene at reset: a state alone does not draw its frames); False
    for an env with no MuJoCo model. Resets ``env``'s inner env."""
    model = getattr(env._u, "model", None)
    if model is None:
        return False
    after = []
    for seed in seeds:
        env._env.reset(seed=seed)
        after.append(np.concatenate([np.ravel(getattr(model, f)) for f in MODEL_FIELDS]))
    return not np.array_equal(after[0], after[1])


def _states(infos: dict, env: GymnasiumEnv, n: int) -> np.ndarray | None:
    """The episode's simulator states ``(n+1, S)``: ``infos["state"]`` (ours), or MuJoCo's
    ``qpos`` and ``qvel`` where a dataset records them (D4RL's MuJoCo datasets do) and the model
    has no actuator or mocap state beyond them; None otherwise."""
    if "state" in infos:
        state = np.asarray(infos["state"], np.float64)
        if len(state) != n + 1:
            raise DemoError(
                f"infos['state'] holds {len(state)} states for an episode of {n} steps "
                f"(want {n + 1})"
            )
        return state
    model = getattr(env._u, "model", None)
    if model is None or "qpos" not in infos or "qvel" not in infos:
        return None
    if model.na or model.nmocap:  # the state vector has more than qpos and qvel
        return None
    qpos, qvel = np.asarray(infos["qpos"], np.float64), np.asarray(infos["qvel"], np.float64)
    if len(qpos) != n + 1 or qpos.shape[1] != model.nq or qvel.shape[1] != model.nv:
        return None  # per transition, or another model: not the states of these observations
    return np.concatenate([qpos, qvel], axis=1)


def _at(obs: Any, t: int) -> Any:
    """Step ``t`` of an episode's observations (an array, or a dict of arrays)."""
    if isinstance(obs, dict):
        return {k: _at(v, t) for k, v in obs.items()}
    return obs[t]


def absorbing_from(
    features: np.ndarray, rewards: np.ndarray, states: np.ndarray | None = None
) -> int | None:
    """The step ``k`` (``1 <= k < T``) from which an episode is the suite's absorbing state, or
    None: ``features[k:]`` ``(T+1-k, d)`` all equal ``features[k]`` bit for bit, ``rewards[k:]``
    ``(T-k,)`` all 0, and, given ``states`` ``(T+1, S)``, ``states[k:]`` all equal ``states[k]``.
    That is what :class:`GymnasiumEnv` returns after a termination at step ``k``; a live
    simulation does not repeat its state exactly with no reward."""
    t = len(rewards)
    k = t
    while (
        k > 1
        and rewards[k - 1] == 0
        and np.array_equal(features[k - 1], features[k])
        and (states is None or np.array_equal(states[k - 1], states[k]))
    ):
        k -= 1
    return k if k < t else None


def export_minari(demos: Demos, dataset_id: str, env: GymnasiumEnv, steps: int):
    """Write ``demos`` as the Minari dataset ``dataset_id`` (module docstring); returns it.

    Args:
        demos: demos of the task, ``T = steps`` actions per episode.
        dataset_id: the new dataset's id.
        env: the task's env, made as the dataset's spec records it (``action_repeat`` 1).
        steps: ``T``, the task's agent steps per episode: demos of another length (collected with
            another ``suite.action_repeat`` or ``task.episode_frames``) are refused, as are demos
            whose features or actions are not the env's width.
    """
    import gymnasium as gym

    minari = _minari()
    from minari.data_collector import EpisodeBuffer

    n, t = demos.actions.shape[:2]
    where = f"demos of {demos.suite}/{demos.task}"
    if t != steps:
        raise DemoError(
            f"{where} have {t} steps per episode, the task's env runs {steps} with one env step "
            "each: collect them with suite.action_repeat=1 and this task's episode_frames"
        )
    widths = (demos.features.shape[-1], demos.actions.shape[-1])
    if widths != (env.features_dim, env.action_dim):
        raise DemoError(
            f"{where} have {widths[0]} features and {widths[1]} action dims, the env "
            f"{env.env_id} has {env.features_dim} and {env.action_dim}"
        )
    if dataset_id in minari.list_local_datasets():
        raise DemoError(
            f"a local Minari dataset {dataset_id!r} exists already: pick another id, or "
            f"remove it (minari delete {dataset_id})"
        )

    if demos.pixels is not None and demos.states is None:
        _note(where, "their recorded frames are not exported (only observations, actions, "
              "rewards and infos are): the dataset is for obs_type=features")  # fmt: skip
    act_space = env._env.action_space
    low, high = np.asarray(act_space.low, np.float64), np.asarray(act_space.high, np.float64)
    buffers = []
    for i in range(n):
        states = None if demos.states is None else demos.states[i]
        k = absorbing_from(demos.features[i], demos.rewards[i], states)
        ended = k is not None
        k = t if k is None else k  # the steps the env ran
        # infos per observation, the reset's first (as Minari's DataCollector records them)
        success = np.concatenate([[False], demos.successes[i, :k]]).astype(bool)
        infos: dict[str, np.ndarray] = {"success": success}
        if states is not None:
            infos["state"] = states[: k + 1]
        actions = env_action(demos.actions[i, :k], low, high)
        buffers.append(
            EpisodeBuffer(
                id=i,
                seed=int(demos.seeds[i]) % 2**64,  # a negative one is a 64-bit seed
                observations=demos.features[i, : k + 1].astype(np.float32),
                actions=actions.astype(act_space.dtype),
                rewards=list(demos.rewards[i, :k].astype(np.float64)),
                terminations=[False] * (k - 1) + [ended],
                truncations=[False] * (k - 1) + [not ended],
                infos=infos,
            )
        )
    spec = env._env.spec  # the env as the task makes it (its make_kwargs included)
    features = gym.spaces.Box(-np.inf, np.inf, (demos.features.shape[-1],), np.float32)
    return minari.create_dataset_from_buffers(
        dataset_id,
        buffers,
        env=spec,
        observation_space=features,
        action_space=act_space,
        algorithm_name="rot expert demos",
        author="rot",
        author_email="n/a",
        code_permalink="https://github.com/ (the rot repository)",
        description=_EXPORTED.format(keys=env._keys),
        data_format="hdf5",
    )


def task_env(cfg) -> tuple[GymnasiumEnv, int]:
    """The task's raw gymnasium env and its agent steps per episode ``T``, from a config with
    ``suite`` (the gymnasium suite) and ``task``."""
    from rot.envs import make_env
    from rot.errors import ConfigError

    if cfg.suite.name != "gymnasium":
        raise ConfigError(
            f"Minari datasets pair with gymnasium envs: suite=gymnasium, not {cfg.suite.name}"
        )
    if cfg.suite.action_repeat != 1:
        raise ConfigError(
            "suite.action_repeat must be 1 for a Minari dataset (one agent step per recorded "
            f"env step), got {cfg.suite.action_repeat}"
        )
    env = make_env(cfg.suite, cfg.task, "features", seed=0)
    suite_env = env.suite_env
    assert isinstance(suite_env, GymnasiumEnv)
    return suite_env, -(-env.episode_frames // env.action_repeat)
