"""Demos in and out of Minari (rot/data/minari_io.py): our demos -> Minari -> our demos with
identical arrays, read back with Minari's own API; a foreign dataset of Dict observations
flattened as the suite does; refusals of mismatched envs and spaces in one line; BC then ROT on an
imported dataset; and a training path that never imports Minari. Datasets are made here, under a
temporary MINARI_DATASETS_PATH: nothing is downloaded. Foreign datasets are written as Minari's
``DataCollector`` writes them, by ``EpisodeBuffer``s and ``create_dataset_from_buffers`` (the
collector itself needs jax, ``minari[create]``, which is no dependency here); ours from the
shipped demos."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from tiny import TINY

from rot.data.demos import DemoError, Demos, load_demos, save_demos
from rot.envs.gymnasium_suite import GymnasiumEnv

ROOT = Path(__file__).resolve().parents[1]
CFGS = str(ROOT / "cfgs")
UMAZE = {"continuing_task": False}


@pytest.fixture(autouse=True)
def _datasets(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))


def _demos(env: GymnasiumEnv, n=2, t=12, seed=0, states=True) -> Demos:
    """Rollouts of random actions: their features, actions in [-1, 1], rewards, states."""
    rng = np.random.default_rng(seed)
    feats, acts, rews, succ, sts = [], [], [], [], []
    for _ in range(n):
        f, s = [env.reset()], [env.get_state()] if states else None
        a = rng.uniform(-1, 1, (t, env.action_dim)).astype(np.float32)
        r, ok = [], []
        for x in a:
            obs, reward, success = env.step(x)
            f.append(obs)
            r.append(reward)
            ok.append(success)
            if states:
                s.append(env.get_state())
        feats.append(f), acts.append(a), rews.append(r), succ.append(ok), sts.append(s)
    return Demos(
        suite="gymnasium", task="hopper", features=np.array(feats, np.float32),
        actions=np.array(acts), rewards=np.array(rews, np.float32),
        successes=np.array(succ, bool), seeds=np.arange(n, dtype=np.int64) + 7,
        states=np.array(sts, np.float64) if states else None,
    )  # fmt: skip


def test_round_trip_gives_identical_arrays_and_minari_reads_it():
    import minari

    from rot.data.minari_io import export_minari, import_minari

    env = GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"terminate_when_unhealthy": False})
    try:
        demos = _demos(env)
        export_minari(demos, "rot/hopper-test-v0", env, 12)
        ds = minari.load_dataset("rot/hopper-test-v0")  # Minari's own API
        assert ds.total_episodes == 2 and ds.spec.env_spec.id == "Hopper-v5"
        assert ds.spec.env_spec.kwargs["terminate_when_unhealthy"] is False
        episode = next(ds.iterate_episodes())
        np.testing.assert_array_equal(episode.observations, demos.features[0])
        np.testing.assert_array_equal(episode.infos["state"], demos.states[0])
        back = import_minari("rot/hopper-test-v0", env, "gymnasium", "hopper", steps=12)
    finally:
        env.close()
    for name in ("features", "actions", "rewards", "successes", "seeds", "states"):
        np.testing.assert_array_equal(getattr(back, name), getattr(demos, name), err_msg=name)


def test_an_export_of_recorded_frames_without_states_says_they_are_left_out(capsys):
    import dataclasses

    from rot.data.minari_io import export_minari

    env = GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"terminate_when_unhealthy": False})
    try:
        demos = _demos(env, n=1, t=4, states=False)
        framed = dataclasses.replace(demos, pixels=np.zeros((1, 5, 3, 8, 8), np.uint8))
        export_minari(demos, "rot/hopper-bare-v0", env, 4)
        assert _notes(capsys) == []
        export_minari(framed, "rot/hopper-framed-v0", env, 4)
    finally:
        env.close()
    assert _notes(capsys) == [
        "note: demos of gymnasium/hopper: their recorded frames are not exported (only "
        "observations, actions, rewards and infos are): the dataset is for obs_type=features"
    ]


def test_an_episode_that_terminated_ends_there_and_comes_back_padded():
    """Hopper with its early termination: the absorbing tail the suite pads with is left out of the
    export (the episode ends terminated, the others truncated at T), and comes back on import with
    zero actions (the env ignored the ones recorded there); everything else is identical."""
    import minari

    from rot.data.minari_io import absorbing_from, export_minari, import_minari

    env = GymnasiumEnv("Hopper-v5", seed=0)  # terminate_when_unhealthy: the default, true
    try:
        demos = _demos(env, n=2, t=80)
        ends = [absorbing_from(f, r, st) for f, r, st in zip(*demos_arrays(demos), strict=True)]
        assert all(k is not None and 1 < k < 80 for k in ends), ends  # random actions fall
        export_minari(demos, "rot/hopper-falls-v0", env, 80)
        episodes = minari.load_dataset("rot/hopper-falls-v0").iterate_episodes()
        for episode, k in zip(episodes, ends, strict=True):
            assert len(episode.actions) == k and len(episode.observations) == k + 1
            assert episode.terminations[-1] and not episode.truncations.any()
            assert not episode.terminations[:-1].any()
        back = import_minari("rot/hopper-falls-v0", env, "gymnasium", "hopper", steps=80)
    finally:
        env.close()
    for name in ("features", "rewards", "successes", "seeds", "states"):
        np.testing.assert_array_equal(getattr(back, name), getattr(demos, name), err_msg=name)
    for i, k in enumerate(ends):
        np.testing.assert_allclose(back.actions[i, :k], demos.actions[i, :k], atol=1e-6)
        assert not back.actions[i, k:].any()


def test_absorbing_from_by_hand():
    f = np.array([[0.0], [1.0], [2.0], [2.0], [2.0]], np.float32)  # T = 4
    assert absorbing_from_(f, np.array([1.0, 1.0, 0.0, 0.0])) == 2
    assert absorbing_from_(f, np.array([1.0, 1.0, 0.5, 0.0])) == 3  # a reward: not absorbing
    assert absorbing_from_(f, np.array([1.0, 1.0, 1.0, 1.0])) is None
    states = np.array([[0.0], [1.0], [2.0], [2.5], [2.5]])  # the state still moved at step 2
    assert absorbing_from_(f, np.array([1.0, 1.0, 0.0, 0.0]), states) == 3
    # a still episode with no reward: one real step (that terminated), then the tail
    assert absorbing_from_(np.zeros((3, 1), np.float32), np.zeros(2)) == 1


def demos_arrays(demos: Demos):
    return demos.features, demos.rewards, demos.states


def absorbing_from_(*args):
    from rot.data.minari_io import absorbing_from

    return absorbing_from(*args)


def test_actions_on_other_bounds_come_back_within_one_float32_ulp():
    from rot.data.minari_io import export_minari, import_minari

    env = GymnasiumEnv("InvertedPendulum-v5", seed=0)  # actions in [-3, 3]
    try:
        demos = _demos(env, n=2, t=200)
        dataset = export_minari(demos, "rot/pendulum-test-v0", env, 200)
        episode = next(dataset.iterate_episodes())
        k = len(episode.actions)  # the pendulum falls: the export ends where it terminated
        np.testing.assert_allclose(episode.actions, 3.0 * demos.actions[0, :k], rtol=1e-6)
        back = import_minari("rot/pendulum-test-v0", env, "gymnasium", "pendulum", steps=200)
    finally:
        env.close()
    # the env's float32 actions round 3u: u comes back within one float32 ulp of itself
    ulp = np.spacing(np.abs(demos.actions[0, :k]))
    assert np.all(np.abs(back.actions[0, :k] - demos.actions[0, :k]) <= ulp)


def test_unit_bounds_map_every_action_to_itself():
    # [-1, 1] bounds (Hopper's, the mazes'): the env's action is the agent's, bit for bit, tiny
    # values and the bounds included, and back; on [0, 1] the inverse is within one ulp
    from rot.envs.gymnasium_suite import env_action, unit_action

    u = np.array([-1.0, -0.5, -1e-10, 0.0, 3e-39, 0.1, 0.7, 1.0], np.float32)
    low, high = -np.ones(8, np.float32), np.ones(8, np.float32)
    np.testing.assert_array_equal(env_action(u, low, high).astype(np.float32), u)
    np.testing.assert_array_equal(unit_action(u, low, high), u)
    half = env_action(u, np.zeros(8), np.ones(8))  # [0, 1]: (u + 1) / 2 by hand
    np.testing.assert_array_equal(half, (u.astype(np.float64) + 1.0) / 2.0)
    np.testing.assert_array_equal(env_action([2.0, -7.0], [-1, 0], [1, 4]), [1.0, 0.0])  # clipped
    back = unit_action(half.astype(np.float32), np.zeros(8), np.ones(8))
    assert np.all(np.abs(back - u) <= np.spacing(np.float32(1.0)))


def _foreign_umaze(
    lengths, terminated, seeds=None, name="other/umaze-v0", qpos=False, reset_seeds=None,
    **make_kwargs,
):  # fmt: skip
    """A dataset of PointMaze_UMaze episodes as another codebase writes it: the env's Dict
    observations and actions, ``infos["success"]``, by Minari's buffers API; the env made with
    ``make_kwargs`` (default: the task's, ``continuing_task=False``) and its spec recorded. With
    ``qpos``, also ``infos["qpos"]`` and ``infos["qvel"]`` per observation (as D4RL's);
    ``reset_seeds``: the seeds the episodes were reset with, when not the ``seeds`` recorded."""
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.envs.gymnasium_suite import make_gymnasium  # registers gymnasium-robotics' envs

    env = make_gymnasium("PointMaze_UMaze-v3", **(make_kwargs or UMAZE))
    seeds = seeds or [20 + i for i in range(len(lengths))]
    buffers, raw = [], []
    for i, (n, end) in enumerate(zip(lengths, terminated, strict=True)):
        obs, _ = env.reset(seed=(reset_seeds or seeds)[i])
        seq, qs, vs = [obs], [env.unwrapped.data.qpos.copy()], [env.unwrapped.data.qvel.copy()]
        actions = np.random.default_rng(i).uniform(-1, 1, (n, 2)).astype(np.float32)
        for a in actions:
            seq.append(env.step(a)[0])
            qs.append(env.unwrapped.data.qpos.copy())
            vs.append(env.unwrapped.data.qvel.copy())
        stacked = {k: np.stack([o[k] for o in seq]) for k in seq[0]}
        raw.append(stacked)
        infos = {"success": np.array([False] * (n - 1) + [end])}
        if qpos:
            infos.update(qpos=np.stack(qs), qvel=np.stack(vs))
        buffers.append(EpisodeBuffer(
            id=i, seed=seeds[i], observations=stacked, actions=actions, rewards=[0.5] * n,
            terminations=[False] * (n - 1) + [end], truncations=[False] * (n - 1) + [not end],
            infos=infos,
        ))  # fmt: skip
    minari.create_dataset_from_buffers(name, buffers, env=env.spec)
    env.close()
    return raw


def test_a_foreign_dict_dataset_is_flattened_as_the_suite_does_and_padded_when_it_ended(capsys):
    from rot.data.minari_io import import_minari

    raw = _foreign_umaze(lengths=[10, 6, 7], terminated=[False, True, False])
    env = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        demos = import_minari("other/umaze-v0", env, "gymnasium", "point_maze", steps=10)
        dropped = "note: Minari dataset other/umaze-v0: of 3 episodes, 1 dropped (truncated before"
        assert _notes(capsys) == [f"{dropped} 10 steps)"]
        shorter = import_minari("other/umaze-v0", env, "gymnasium", "point_maze", steps=8)
        assert _notes(capsys) == [f"{dropped} 8 steps) and 1 cut to 8 steps"]
    finally:
        env.close()
    assert len(shorter) == 2 and shorter.features.shape[1] == 9  # the 10-step one, cut to 8
    np.testing.assert_array_equal(shorter.features[0], demos.features[0, :9])
    # kept: the full one and the one that terminated (padded); dropped: the truncated 7-step one
    assert len(demos) == 2 and list(demos.seeds) == [20, 21] and demos.states is None
    expect = np.concatenate([raw[0]["observation"], raw[0]["desired_goal"]], 1)
    np.testing.assert_array_equal(demos.features[0], expect.astype(np.float32))
    padded = demos.features[1]
    np.testing.assert_array_equal(padded[7:], np.repeat(padded[6:7], 4, 0))  # the absorbing state
    assert list(demos.rewards[1]) == [0.5] * 6 + [0.0] * 4
    # the absorbing state keeps the success the episode ended with, as the suite's env does
    assert not demos.successes[1, :5].any() and demos.successes[1, 5:].all()
    assert np.all(demos.actions[1, 6:] == 0)


def test_mismatched_datasets_are_refused_in_one_line():
    from rot.data.minari_io import export_minari, import_minari

    hopper = GymnasiumEnv("Hopper-v5", seed=0)
    maze = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        export_minari(_demos(hopper, n=1, t=4), "rot/hopper-small-v0", hopper, 4)
        with pytest.raises(
            DemoError, match=r"is of env Hopper-v5, the task's is PointMaze_UMaze-v3"
        ):
            import_minari("rot/hopper-small-v0", maze, "gymnasium", "point_maze", steps=4)
        with pytest.raises(DemoError, match=r"no episode has the task's 9 steps .*lengths: \[4\]"):
            import_minari("rot/hopper-small-v0", hopper, "gymnasium", "hopper", steps=9)
        with pytest.raises(DemoError, match=r"no local Minari dataset 'rot/none-v0'"):
            import_minari("rot/none-v0", hopper, "gymnasium", "hopper", steps=4)
        with pytest.raises(DemoError, match=r"a local Minari dataset 'rot/hopper-small-v0' exists"):
            export_minari(_demos(hopper, n=1, t=4), "rot/hopper-small-v0", hopper, 4)
        with pytest.raises(DemoError, match=r"is not a Minari dataset"):
            import_minari(ROOT / "cfgs", hopper, "gymnasium", "hopper", steps=4)
        # the same id, another env behind it: its make kwargs are compared, over the
        # constructor's defaults (Hopper terminates by default: passing it is the same env)
        falls = GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"terminate_when_unhealthy": True})
        stays = GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"terminate_when_unhealthy": False})
        try:
            assert len(import_minari("rot/hopper-small-v0", falls, "gymnasium", "hopper", 4)) == 1
            with pytest.raises(
                DemoError,
                match=r"made with Hopper-v5 kwargs \{'terminate_when_unhealthy': True\}, the "
                r"task's are \{'terminate_when_unhealthy': False\} \(task.make_kwargs\)$",
            ):
                import_minari("rot/hopper-small-v0", stays, "gymnasium", "hopper", steps=4)
        finally:
            falls.close()
            stays.close()
        # demos that are not the task's: another length (another action repeat or episode), or
        # other widths
        with pytest.raises(DemoError, match=r"have 4 steps per episode, the task's env runs 8"):
            export_minari(_demos(hopper, n=1, t=4), "rot/hopper-other-v0", hopper, 8)
        narrow = _demos(hopper, n=1, t=4)
        narrow = Demos(**{**vars(narrow), "actions": narrow.actions[..., :2]})
        with pytest.raises(DemoError, match=r"11 features and 2 action dims, the env Hopper-v5 "
                           r"has 11 and 3$"):  # fmt: skip
            export_minari(narrow, "rot/hopper-other-v0", hopper, 4)
    finally:
        hopper.close()
        maze.close()


def test_a_dataset_of_the_same_env_id_with_other_kwargs_or_spaces_is_refused():
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari

    _foreign_umaze([4], [False], name="other/continuing-v0", continuing_task=True)
    maze = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    hopper = GymnasiumEnv("Hopper-v5", seed=0)
    try:  # a continuing maze (the goal does not end the episode): not the task's env
        kwargs = r"kwargs \{'continuing_task': True\}, the task's are \{'continuing_task': False\}"
        with pytest.raises(DemoError, match=kwargs):
            import_minari("other/continuing-v0", maze, "gymnasium", "point_maze", steps=4)
        wide = gym.spaces.Box(-np.inf, np.inf, (12,), np.float64)  # Hopper's are 11 wide
        buffer = EpisodeBuffer(
            id=0, seed=0, observations=np.zeros((5, 12)), actions=np.zeros((4, 3), np.float32),
            rewards=[0.0] * 4, terminations=[False] * 4, truncations=[False] * 3 + [True],
        )  # fmt: skip
        minari.create_dataset_from_buffers(
            "other/hopper-wide-v0", [buffer], env=hopper._env.spec, observation_space=wide,
            action_space=hopper._env.action_space,
        )  # fmt: skip
        with pytest.raises(DemoError, match="observation space .* differs from the env's"):
            import_minari("other/hopper-wide-v0", hopper, "gymnasium", "hopper", steps=4)
    finally:
        maze.close()
        hopper.close()


def _notes(capsys) -> list[str]:
    """The import's ``note:`` lines on stderr since the last call (not the libraries' warnings)."""
    return [line for line in capsys.readouterr().err.splitlines() if line.startswith("note: ")]


def test_64_bit_seeds_reproduce_their_episode_and_a_goal_env_keeps_states_only_so(capsys):
    # Minari's DataCollector draws unsigned 64-bit seeds: one from 2**63 on is held as its int64
    # two's complement, the env resets with it as it was, and the export writes it back as it was
    import minari

    from rot.data.minari_io import _states, export_minari, import_minari

    big = 2**63 + 5
    _foreign_umaze([5, 5], [False, False], seeds=[big, 3], qpos=True)
    maze = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        demos = import_minari("other/umaze-v0", maze, "gymnasium", "point_maze", steps=5)
        assert list(demos.seeds) == [big - 2**64, 3] and demos.states is not None
        assert _notes(capsys) == []
        again = GymnasiumEnv("PointMaze_UMaze-v3", seed=int(demos.seeds[0]), make_kwargs=UMAZE)
        try:  # a reset of the held seed gives the episode's start, and its goal
            np.testing.assert_array_equal(again.reset(), demos.features[0, 0])
        finally:
            again.close()
        export_minari(demos, "rot/umaze-back-v0", maze, 5)
        meta = minari.load_dataset("rot/umaze-back-v0").storage.get_episode_metadata([0, 1])
        assert [int(m["seed"]) for m in meta] == [big, 3]
        # an episode that its recorded seed does not reproduce (another goal), or without a
        # seed: its goal cannot be drawn, so no episode keeps states, said in one line
        _foreign_umaze([5, 5], [False] * 2, seeds=[7, 8], name="other/umaze-moved-v0",
                       qpos=True, reset_seeds=[7, 9])  # fmt: skip
        moved = import_minari("other/umaze-moved-v0", maze, "gymnasium", "point_maze", steps=5)
        assert moved.states is None
        notes = _notes(capsys)
        assert len(notes) == 1 and "1 start elsewhere when reset with their seed" in notes[0]
        assert "obs_type=features only" in notes[0]
        with pytest.raises(DemoError, match=r"holds 3 states for an episode of 4 steps \(want 5\)"):
            _states({"state": np.zeros((3, 7))}, maze, 4)
    finally:
        maze.close()


def test_a_dataset_without_an_env_spec_is_checked_by_its_spaces_and_says_so(capsys):
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari

    hopper = GymnasiumEnv("Hopper-v5", seed=0)
    try:
        space = hopper._env.observation_space
        buffer = EpisodeBuffer(
            id=0, seed=0, observations=np.zeros((5, 11)), actions=np.zeros((4, 3), np.float32),
            rewards=[0.0] * 4, terminations=[False] * 4, truncations=[False] * 3 + [True],
        )  # fmt: skip
        minari.create_dataset_from_buffers(
            "other/no-spec-v0", [buffer], env=None, observation_space=space,
            action_space=hopper._env.action_space,
        )  # fmt: skip
        demos = import_minari("other/no-spec-v0", hopper, "gymnasium", "hopper", steps=4)
        assert len(demos) == 1
        notes = _notes(capsys)
        assert len(notes) == 1 and "records no env spec: only its spaces are checked" in notes[0]
    finally:
        hopper.close()


def test_a_dataset_on_other_action_bounds_or_a_foreign_flattening_is_refused():
    # actions recorded under a rescaling wrapper would be mapped with the wrong bounds; a Dict
    # env's observations flattened by another tool have an order nothing here can check
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari

    maze = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        spec = maze._env.spec
        obs = np.zeros((5, maze.features_dim), np.float32)
        buffer = EpisodeBuffer(
            id=0, seed=0, observations=obs, actions=np.zeros((4, 2), np.float32),
            rewards=[0.0] * 4, terminations=[False] * 4, truncations=[False] * 3 + [True],
            infos={},
        )  # fmt: skip
        flat = gym.spaces.Box(-np.inf, np.inf, (maze.features_dim,), np.float32)
        minari.create_dataset_from_buffers(
            "other/flat-v0", [buffer], env=spec, observation_space=flat,
            action_space=maze._env.action_space, description="flattened elsewhere",
        )  # fmt: skip
        with pytest.raises(DemoError, match="observation space .* differs from the env's"):
            import_minari("other/flat-v0", maze, "gymnasium", "point_maze", steps=4)
        wide = gym.spaces.Box(-2.0, 2.0, (2,), np.float32)  # the env's are [-1, 1]
        minari.create_dataset_from_buffers(
            "other/wide-v0", [_with_dict_obs(buffer, maze)], env=spec,
            observation_space=maze._env.observation_space, action_space=wide,
        )  # fmt: skip
        with pytest.raises(DemoError, match="action space .* differs from the env's"):
            import_minari("other/wide-v0", maze, "gymnasium", "point_maze", steps=4)
    finally:
        maze.close()


def test_a_wide_space_is_said_on_one_line():
    import gymnasium as gym

    from rot.data.minari_io import _lengths
    from rot.envs.gymnasium_suite import one_line

    box = gym.spaces.Box(-np.linspace(1, 3, 28), np.linspace(1, 3, 28), dtype=np.float64)
    assert "\n" in str(box)  # numpy wraps the bounds of a 28-dim Box (an Adroit hand's)
    one = one_line(box)
    assert "\n" not in one and one.startswith("Box([-1. ") and one.endswith("(28,), float64)")
    assert _lengths([5, 3, 5]) == "[3, 5]"
    assert _lengths(list(range(100, 200))) == "100 lengths from 100 to 199"


def _with_dict_obs(buffer, env):
    """``buffer`` with the env's own Dict observations (5 of its first reset's)."""
    import dataclasses

    obs, _ = env._env.reset(seed=0)
    stacked = {k: np.repeat(np.asarray(v)[None], 5, 0) for k, v in obs.items()}
    return dataclasses.replace(buffer, observations=stacked)


def test_bc_then_rot_on_an_imported_dataset(tmp_path):
    from rot.data.minari_io import export_minari, import_minari
    from rot.training.bc import pretrain_bc
    from rot.training.trainer import Trainer

    env = GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"terminate_when_unhealthy": False})
    try:
        export_minari(_demos(env, n=2, t=50), "rot/hopper-e2e-v0", env, 50)
        demos = import_minari("rot/hopper-e2e-v0", env, "gymnasium", "hopper", steps=50)
    finally:
        env.close()
    path = tmp_path / "demos.npz"
    save_demos(path, demos)
    assert load_demos(path).features.shape == (2, 51, 11)
    common = ["suite=gymnasium", "task=hopper", "task.episode_frames=50", f"demo_path={path}",
              f"weights_dir={tmp_path / 'w'}", "num_demos=2", *TINY]  # fmt: skip
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        bc = compose("pretrain_bc", [*common, "bc_steps=20", "eval_every_steps=20"])
        run = ["num_seed_frames=100", "num_train_frames=200", "eval_every_frames=100"]
        rot = compose("train_rot", [*common, *run, "save_every_frames=100000"])
    pretrain_bc(bc, tmp_path / "bc")
    trainer = Trainer(rot, tmp_path / "rot")
    # ROT starts from the BC checkpoint trained on the imported demos, and its OT reward is
    # computed against those demos
    assert trainer.bc_path is not None and trainer.bc_path.is_file()
    np.testing.assert_array_equal(trainer.demos.features, demos.features)
    metrics = trainer.train()
    assert np.isfinite(metrics["eval/episode_reward"])
    with (tmp_path / "rot" / "train.csv").open() as f:
        rows = list(csv.DictReader(f))
    ot = [float(r["ot/return"]) for r in rows if r.get("ot/return")]
    assert ot and all(np.isfinite(ot)) and any(v != 0.0 for v in ot)  # episodes got OT rewards


def test_the_training_path_never_imports_minari():
    code = (
        "import sys; import rot.training.trainer, rot.training.bc, rot.data.collect, "
        "rot.envs.gymnasium_suite, rot.training.factory; "
        "assert not any(m == 'minari' or m.startswith(('minari.', 'h5py')) for m in sys.modules), "
        "[m for m in sys.modules if 'minari' in m or 'h5py' in m]"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, timeout=120)
    # nor lazily, inside a function: only the Minari module and its two scripts import it
    assert _importers_of("minari", "rot.data.minari_io") == {
        "rot/data/minari_io.py", "scripts/export_minari.py", "scripts/import_minari.py"
    }  # fmt: skip


def _importers_of(*modules: str) -> set[str]:
    """The files under rot/ and scripts/ with an ``import`` of any of ``modules`` (or a module
    inside one), at any depth of the file (a function's lazy import included)."""
    import ast

    found = set()
    for path in [*ROOT.glob("rot/**/*.py"), *ROOT.glob("scripts/*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            if any(n == m or n.startswith(m + ".") for n in names for m in modules):
                found.add(str(path.relative_to(ROOT)))
    return found


def test_states_come_from_recorded_qpos_and_qvel():
    # a D4RL-style Hopper dataset records qpos and qvel: they are our states, and render
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari

    raw = gym.make("Hopper-v5", terminate_when_unhealthy=False)
    obs, _ = raw.reset(seed=3)
    seq, qpos, qvel = [obs], [raw.unwrapped.data.qpos.copy()], [raw.unwrapped.data.qvel.copy()]
    actions = np.random.default_rng(0).uniform(-1, 1, (6, 3)).astype(np.float32)
    for a in actions:
        seq.append(raw.step(a)[0])
        qpos.append(raw.unwrapped.data.qpos.copy())
        qvel.append(raw.unwrapped.data.qvel.copy())
    buffer = EpisodeBuffer(
        id=0, seed=3, observations=np.array(seq), actions=actions, rewards=[1.0] * 6,
        terminations=[False] * 6, truncations=[False] * 5 + [True],
        infos={"qpos": np.array(qpos), "qvel": np.array(qvel)},
    )  # fmt: skip
    minari.create_dataset_from_buffers("other/hopper-v0", [buffer], env=raw.spec)
    raw.close()
    env = GymnasiumEnv("Hopper-v5", seed=3, make_kwargs={"terminate_when_unhealthy": False})
    try:
        demos = import_minari("other/hopper-v0", env, "gymnasium", "hopper", steps=6)
        env.reset()
        live = [env.get_state()]
        frames = [env.render()]
        for a in demos.actions[0]:
            env.step(a)
            live.append(env.get_state())
            frames.append(env.render())
        np.testing.assert_allclose(demos.states[0], np.array(live), atol=1e-12)
        np.testing.assert_array_equal(env.render_state(demos.states[0][-1]), frames[-1])
    finally:
        env.close()


MOVING_HOPPER = """
from gymnasium.envs.mujoco.hopper_v5 import HopperEnv


class MovingHopper(HopperEnv):
    # Hopper-v5 whose reset also slides its torso body along x by the reset's RNG (as Adroit's
    # resets place the door or the object): the observations do not show it, the frames do
    def reset_model(self):
        self.model.body_pos[self.model.body("torso").id, 0] = self.np_random.uniform(-1, 1)
        return super().reset_model()
"""


def test_an_env_whose_reset_moves_its_model_keeps_states_only_where_the_seed_gives_the_start(
    capsys, tmp_path, monkeypatch
):
    # the frames of a state are drawn after a reset of the episode's seed; where the reset moves
    # parts of the model, a seed that does not give the episode's start would draw another scene
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari, reset_moves_model

    (tmp_path / "moving_envs.py").write_text(MOVING_HOPPER)
    monkeypatch.syspath_prepend(str(tmp_path))
    gym.register("MovingHopper-v0", "moving_envs:MovingHopper", max_episode_steps=6)
    kw = {"terminate_when_unhealthy": False}

    def dataset(name, seeds, reset_seeds):
        raw = gym.make("MovingHopper-v0", **kw)
        buffers = []
        for i, (seed, reset_seed) in enumerate(zip(seeds, reset_seeds, strict=True)):
            obs, _ = raw.reset(seed=reset_seed)
            seq = [obs]
            qpos, qvel = [raw.unwrapped.data.qpos.copy()], [raw.unwrapped.data.qvel.copy()]
            actions = np.random.default_rng(i).uniform(-1, 1, (6, 3)).astype(np.float32)
            for a in actions:
                seq.append(raw.step(a)[0])
                qpos.append(raw.unwrapped.data.qpos.copy())
                qvel.append(raw.unwrapped.data.qvel.copy())
            buffers.append(EpisodeBuffer(
                id=i, seed=seed, observations=np.array(seq), actions=actions, rewards=[1.0] * 6,
                terminations=[False] * 6, truncations=[False] * 5 + [True],
                infos={"qpos": np.array(qpos), "qvel": np.array(qvel)},
            ))  # fmt: skip
        minari.create_dataset_from_buffers(name, buffers, env=raw.spec)
        raw.close()

    env = GymnasiumEnv("MovingHopper-v0", seed=3, make_kwargs=kw)
    hopper = GymnasiumEnv("Hopper-v5", seed=3, make_kwargs=kw)
    try:
        assert reset_moves_model(env) and not reset_moves_model(hopper)
        dataset("other/moving-v0", seeds=[3, 4], reset_seeds=[3, 4])
        kept = import_minari("other/moving-v0", env, "gymnasium", "moving", steps=6)
        assert kept.states is not None and _notes(capsys) == []
        env.reset()  # seed 3: the scene of episode 0
        for a in kept.actions[0]:
            env.step(a)
        np.testing.assert_array_equal(env.render_state(kept.states[0][-1]), env.render())
        dataset("other/moving-elsewhere-v0", seeds=[3, 4], reset_seeds=[3, 5])
        moved = import_minari("other/moving-elsewhere-v0", env, "gymnasium", "moving", steps=6)
        assert moved.states is None
        notes = _notes(capsys)
        assert len(notes) == 1 and "1 start elsewhere when reset with their seed" in notes[0]
    finally:
        env.close()
        hopper.close()


def test_a_minari_task_needs_one_agent_step_per_env_step():
    from rot.data.minari_io import task_env
    from rot.errors import ConfigError

    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        cfg = compose("minari", ["dataset=x", "suite.action_repeat=2"])
    with pytest.raises(ConfigError, match=r"^suite.action_repeat must be 1 for a Minari dataset"):
        task_env(cfg)


def test_an_env_of_the_users_own_module_by_module_and_id(tmp_path, monkeypatch):
    # an env no installed package registers: task.env_id=<module>:<id> imports the module first
    # (gymnasium.make's form); the dataset's spec holds the plain id, which is what is compared
    import minari
    from minari.data_collector import EpisodeBuffer

    from rot.data.minari_io import import_minari

    (tmp_path / "my_envs.py").write_text(
        "import gymnasium\n"
        "gymnasium.register('MyPendulum-v0', 'gymnasium.envs.classic_control.pendulum:PendulumEnv',"
        " max_episode_steps=6)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    env = GymnasiumEnv("my_envs:MyPendulum-v0", seed=0)
    try:
        assert env._env.spec.id == "MyPendulum-v0"
        obs = np.zeros((7, 3), np.float32)
        buffer = EpisodeBuffer(
            id=0, seed=1, observations=obs, actions=np.full((6, 1), 4.0, np.float32),
            rewards=[-1.0] * 6, terminations=[False] * 6, truncations=[False] * 5 + [True],
        )  # fmt: skip
        minari.create_dataset_from_buffers("mine/pendulum-v0", [buffer], env=env._env.spec)
        demos = import_minari("mine/pendulum-v0", env, "gymnasium", "my_pendulum", steps=6)
    finally:
        env.close()
    assert demos.features.shape == (1, 7, 3) and demos.states is None  # not MuJoCo: features
    assert np.all(demos.actions == 1.0)  # 4 is beyond Pendulum's 2: clipped, as the env clips it


def test_the_scripts_export_the_shipped_maze_demos_and_import_them_back(tmp_path, monkeypatch):
    # scripts/export_minari.py and import_minari.py as a user runs them: every array of the
    # shipped demos comes back (the actions of the live steps; the absorbing tails' are zeros),
    # and demos of another length than the task's are refused in one line
    from rot.data.minari_io import absorbing_from

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    task = ["suite=gymnasium", "task=point_maze"]

    def script(name, *overrides):
        return subprocess.run(
            [sys.executable, str(ROOT / "scripts" / name), *task, *overrides],
            capture_output=True, text=True, cwd=ROOT, timeout=300,
        )  # fmt: skip

    out = script("export_minari.py", "dataset=rot/maze-cli-v0")
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().endswith("wrote 50 episodes to the Minari dataset rot/maze-cli-v0")
    back = tmp_path / "back.npz"
    out = script("import_minari.py", "dataset=rot/maze-cli-v0", f"demo_path={back}")
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().endswith(f"wrote 50 demos (300 steps each, with states) to {back}")
    shipped, got = (
        load_demos(ROOT / "expert_demos/gymnasium/point_maze/demos.npz"),
        load_demos(back),
    )
    for name in ("features", "rewards", "successes", "seeds", "states"):
        np.testing.assert_array_equal(getattr(got, name), getattr(shipped, name), err_msg=name)
    for i in range(len(shipped)):
        k = absorbing_from(shipped.features[i], shipped.rewards[i], shipped.states[i]) or 300
        np.testing.assert_array_equal(got.actions[i, :k], shipped.actions[i, :k])
        assert not got.actions[i, k:].any()
    out = script("export_minari.py", "dataset=rot/maze-short-v0", "task.episode_frames=200")
    assert out.returncode == 1 and "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines()[-2] == (
        "error: demos of gymnasium/point_maze have 300 steps per episode, the task's env runs 200 "
        "with one env step each: collect them with suite.action_repeat=1 and this task's "
        "episode_frames"
    )
