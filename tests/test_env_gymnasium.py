"""The generic Gymnasium suite (suite=gymnasium): envs the project has no adapter for (gymnasium's
Hopper-v5 and Reacher-v5, gymnasium-robotics' PointMaze), their specs, episode length, success,
determinism, action bounds, the absorbing state after termination, Dict flattening, state
re-rendering, the frames of an env that renders itself, the RNG state for resume, refusals in one
line, and a tiny training run."""

import importlib.util
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from tiny import TINY

from rot.envs import make_env
from rot.envs.gymnasium_suite import GymnasiumEnv
from rot.errors import ConfigError

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")
UMAZE = {"continuing_task": False}


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", ["suite=gymnasium", *overrides])


def _env(task_overrides, obs_type="features", seed=0):
    cfg = _cfg(*task_overrides)
    return make_env(cfg.suite, cfg.task, obs_type, seed=seed)


def _rollout(env, actions):
    ts, feats, rewards, successes = env.reset(), [], [], []
    feats.append(ts.observation)
    for a in actions:
        ts = env.step(a)
        feats.append(ts.observation)
        rewards.append(ts.reward)
        successes.append(ts.success)
        if ts.last:
            break
    return np.array(feats), np.array(rewards), np.array(successes), ts.last


@pytest.mark.parametrize(
    "task, dim, adim, steps",
    [("task=hopper", 11, 3, 1000), ("task=point_maze", 6, 2, 300), ("task=reacher", 10, 2, 50)],
)
def test_specs_episode_length_and_determinism(task, dim, adim, steps):
    envs = [_env([task], seed=3) for _ in range(2)]
    other = _env([task], seed=4)
    try:
        assert envs[0].obs_spec.shape == (dim,) and envs[0].action_shape == (adim,)
        actions = np.random.default_rng(0).uniform(-1, 1, (steps + 5, adim)).astype(np.float32)
        runs = [_rollout(env, actions) for env in envs]
        assert runs[0][3] and len(runs[0][1]) == steps  # the episode ends at the task's length
        np.testing.assert_array_equal(runs[0][0], runs[1][0])  # the same seed, the same episode
        assert not np.array_equal(_rollout(other, actions)[0][0], runs[0][0][0])  # another start
    finally:
        for env in (*envs, other):
            env.close()


def test_the_episode_length_comes_from_the_spec_and_the_name_from_the_id():
    cfg = _cfg("task=gymnasium", "task.env_id=InvertedPendulum-v5")
    assert cfg.task.name == "InvertedPendulum-v5" and cfg.task.episode_frames is None
    env = make_env(cfg.suite, cfg.task, "features", seed=0)
    try:
        assert env.obs_spec.shape == (4,) and env.action_shape == (1,)
        assert env.episode_frames == 1000  # InvertedPendulum-v5's max_episode_steps
    finally:
        env.close()
    # make_kwargs can shorten the time limit: the episode follows it, and may not outlast it
    short = _cfg("task=gymnasium", "task.env_id=InvertedPendulum-v5",
                 "+task.make_kwargs.max_episode_steps=200")  # fmt: skip
    env = make_env(short.suite, short.task, "features", seed=0)
    try:
        assert env.episode_frames == 200
    finally:
        env.close()
    long = _cfg("task=hopper", "+task.make_kwargs.max_episode_steps=500")
    with pytest.raises(
        ConfigError, match=r"episode_frames must be <= the env's max_episode_steps=500"
    ):
        make_env(long.suite, long.task, "features", seed=0)


def test_success_is_read_from_info():
    # a PD controller drives the point to the goal: info["success"] (PointMaze's key) reaches the
    # agent's success; FetchReach's info["is_success"] (gymnasium-robotics' goal envs) too
    env = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        feats = env.reset()
        successes = []
        for _ in range(300):
            pos, vel, goal = feats[:2], feats[2:4], feats[4:6]
            feats, _, success = env.step(np.clip(3.0 * (goal - pos) - 1.0 * vel, -1, 1))
            successes.append(success)
        assert any(successes) and not successes[0]
        # the goal ends the episode (continuing_task false): the absorbing state keeps its success
        assert all(successes[successes.index(True) :])
        reach = GymnasiumEnv("FetchReach-v4", seed=0)
        try:
            feats, reached = reach.reset(), []
            for _ in range(30):  # the gripper (features 0-2) toward the goal (the last 3)
                move = np.clip(10.0 * (feats[-3:] - feats[:3]), -1, 1)
                feats, _, success = reach.step(np.append(move, 0.0))  # gripper: no change
                reached.append(success)
            assert reached[-1] and not reached[0]
        finally:
            reach.close()
        hopper = GymnasiumEnv("Hopper-v5", seed=0)  # no success in its info: never a success
        hopper.reset()
        assert not any(hopper.step(np.zeros(3))[2] for _ in range(20))
        hopper.close()
    finally:
        env.close()


def test_actions_map_onto_the_env_bounds():
    env = GymnasiumEnv("Pendulum-v1", seed=0)  # not MuJoCo; torque in [-2, 2]
    try:
        np.testing.assert_allclose(env.action(np.array([-1.0])), [-2.0])
        np.testing.assert_allclose(env.action(np.array([0.5])), [1.0])
        np.testing.assert_allclose(env.action(np.array([3.0])), [2.0])  # clipped to [-1, 1] first
        assert env.action(np.array([0.0])).dtype == np.float32
    finally:
        env.close()


def test_a_terminated_env_holds_its_last_observation_with_no_reward():
    env = GymnasiumEnv("InvertedPendulum-v5", seed=0)  # falls over, and terminates, quickly
    try:
        env.reset()
        rewards, feats = [], []
        for _ in range(200):
            f, r, _ = env.step(np.ones(1))
            feats.append(f)
            rewards.append(r)
        end = next(i for i in range(1, 200) if rewards[i] == 0.0)  # the step that terminates
        assert 1 < end < 100 and all(r == 1.0 for r in rewards[:end])  # alive: 1 per step
        assert all(r == 0.0 for r in rewards[end:])
        assert not np.array_equal(feats[end], feats[end - 1])
        np.testing.assert_array_equal(feats[-1], feats[end])  # then the absorbing state
    finally:
        env.close()


def test_dict_observations_are_flattened_goal_first_or_by_name():
    env = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    named = GymnasiumEnv(
        "PointMaze_UMaze-v3", seed=0, obs_keys=["desired_goal", "achieved_goal"], make_kwargs=UMAZE
    )
    try:
        obs, _ = env._env.reset(seed=5)
        np.testing.assert_array_equal(
            env._features(obs),
            np.concatenate([obs["observation"], obs["desired_goal"]]).astype(np.float32),
        )
        np.testing.assert_array_equal(
            named._features(obs),
            np.concatenate([obs["desired_goal"], obs["achieved_goal"]]).astype(np.float32),
        )
        assert named.features_dim == 4
    finally:
        env.close()
        named.close()
    with pytest.raises(ConfigError, match=r"task.obs_keys: \['goal'\] not in the observations"):
        GymnasiumEnv("PointMaze_UMaze-v3", seed=0, obs_keys=["goal"])
    with pytest.raises(ConfigError, match="observations are a Box"):
        GymnasiumEnv("Hopper-v5", seed=0, obs_keys=["observation"])


def test_refusals_are_one_clear_line():
    with pytest.raises(ConfigError, match=r"^task.env_id='NoSuchEnv-v0': "):
        GymnasiumEnv("NoSuchEnv-v0", seed=0)
    with pytest.raises(ConfigError, match=r"^task.env_id='no_such_module:Env-v0': No module named"):
        GymnasiumEnv("no_such_module:Env-v0", seed=0)  # gymnasium.make's module:id form
    with pytest.raises(ConfigError, match="actions must be a flat Box"):
        GymnasiumEnv("CartPole-v1", seed=0)  # discrete actions
    with pytest.raises(ConfigError, match=r"^task.make_kwargs=\{'wings': 2\} for Hopper-v5: "):
        GymnasiumEnv("Hopper-v5", seed=0, make_kwargs={"wings": 2})
    env = GymnasiumEnv("Pendulum-v1", seed=0)  # rgb_array frames, by pygame (not installed here)
    try:
        env.reset()
        assert not env.has_state
        with pytest.raises(ConfigError, match="not a MuJoCo env: it has no simulator state"):
            env.get_state()
        if importlib.util.find_spec("pygame") is None:
            with pytest.raises(ConfigError, match="^Pendulum-v1 cannot render: .*pygame"):
                env.render()
    finally:
        env.close()


class _Unbounded(gym.Env):
    """A 28-dim action space, its first bound infinite (numpy wraps its bounds over lines)."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        low = -np.linspace(1, 3, 28)
        low[0] = -np.inf
        self.action_space = gym.spaces.Box(low, -low, dtype=np.float64)


def test_infinite_action_bounds_are_refused_on_one_line():
    gym.register("RotUnbounded-v0", entry_point=_Unbounded, max_episode_steps=4)
    assert "\n" in str(_Unbounded().action_space)
    with pytest.raises(ConfigError, match=r"^RotUnbounded-v0: the action bounds must be finite, "
                       r"got Box\(\[ -inf ") as info:  # fmt: skip
        GymnasiumEnv("RotUnbounded-v0", seed=0)
    assert "\n" not in str(info.value)


class _Dot(gym.Env):
    """A point on a line that renders itself (``rgb_array``, 40 x 60): the frame's column
    ``10 + 20 x`` is white. Not MuJoCo."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, render_mode=None, frames=True):
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.render_mode = render_mode
        if not frames:
            self.metadata = {"render_modes": []}
        self.x = 0.0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.x = 0.0
        return np.array([self.x], np.float32), {}

    def step(self, action):
        self.x = float(np.clip(self.x + 0.5 * action[0], -0.5, 2.0))
        return np.array([self.x], np.float32), -abs(1 - self.x), False, False, {}

    def render(self):
        assert self.render_mode == "rgb_array"
        frame = np.zeros((40, 60, 3), np.uint8)
        frame[:, int(10 + 20 * self.x)] = 255
        return frame


def test_an_env_that_renders_itself_gives_pixels_at_the_suite_size():
    gym.register("RotDot-v0", entry_point=_Dot, max_episode_steps=4)
    gym.register("RotBlindDot-v0", entry_point=lambda **k: _Dot(frames=False, **k))
    env = GymnasiumEnv("RotDot-v0", seed=0, img_size=30)
    try:
        env.reset()
        first = env.render()
        assert first.shape == (3, 30, 30) and first.dtype == np.uint8 and not env.has_state
        env.step(np.array([1.0]))  # x 0 -> 0.5: the white column moves right
        moved = env.render()
        assert np.argmax(moved[0].sum(0)) > np.argmax(first[0].sum(0))
    finally:
        env.close()
    # through the suite: stacked pixel observations; demo collection keeps frames, no states
    from rot.data.collect import _rollout as collect_rollout

    pixels = _env(["task=gymnasium", "task.env_id=RotDot-v0"], obs_type="pixels")
    try:
        ts = pixels.reset()
        assert ts.observation.shape == (9, 84, 84) and ts.observation.dtype == np.uint8
        episode, states = collect_rollout(pixels, lambda f: np.ones(1, np.float32))
        assert states is None and episode.pixels.shape == (5, 3, 84, 84)
    finally:
        pixels.close()
    blind = GymnasiumEnv("RotBlindDot-v0", seed=0)
    try:
        with pytest.raises(
            ConfigError, match="renders no rgb_array frames .*use obs_type=features"
        ):
            blind.render()
    finally:
        blind.close()


def test_frames_are_drawn_from_the_state_and_the_rng_state_resumes():
    env = _env(["task=hopper"], obs_type="pixels", seed=2)
    try:
        ts = env.reset()
        assert ts.observation.shape == (9, 84, 84) and ts.observation.dtype == np.uint8
        for _ in range(5):
            env.step(np.full(3, 0.3, np.float32))
        suite_env = env.suite_env
        frame = suite_env.render()
        assert frame.std() > 0  # something is drawn
        # a fresh env (another seed, another start) draws the same frame from the saved state:
        # what re-rendering a demo's pixels relies on
        other = _env(["task=hopper"], obs_type="pixels", seed=9)
        try:
            other.reset()
            assert not np.array_equal(other.suite_env.render(), frame)
            np.testing.assert_array_equal(
                other.suite_env.render_state(suite_env.get_state()), frame
            )
        finally:
            other.close()
        state = suite_env.get_rng_state()
        first = env.reset().observation
        suite_env.set_rng_state(state)
        np.testing.assert_array_equal(env.reset().observation, first)  # the same next start
    finally:
        env.close()


class _TwoPendulums(gym.Env):
    """An env made of an inner env with its own RNG (as AntMaze holds its ``ant_env``): a
    pendulum whose start the outer RNG flips and the inner one draws."""

    metadata = {"render_modes": []}

    def __init__(self):
        self.inner = gym.make("Pendulum-v1").unwrapped
        self.observation_space = self.inner.observation_space
        self.action_space = self.inner.action_space

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs, info = self.inner.reset(seed=seed)  # no seed after the first: its own RNG goes on
        return obs * self.np_random.choice([-1.0, 1.0]), info

    def step(self, action):
        return self.inner.step(action)


def test_the_rng_state_holds_an_inner_envs_rng_so_the_next_starts_are_the_same():
    # the episodes after a restore (a resume, the next eval's fixed episodes) start as before,
    # where an inner env draws the start with an RNG of its own
    gym.register("TwoPendulums-v0", entry_point=_TwoPendulums, max_episode_steps=5)
    env = GymnasiumEnv("TwoPendulums-v0", seed=3)
    try:
        env.reset()
        state = env.get_rng_state()
        assert set(state["inner_rngs"]) == {"inner"}
        first = [env.reset() for _ in range(2)]
        env.set_rng_state(state)
        again = [env.reset() for _ in range(2)]
    finally:
        env.close()
        gym.registry.pop("TwoPendulums-v0")
    assert not np.array_equal(first[0], first[1])
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_tiny_run_trains_on_a_gymnasium_env(tmp_path, capsys):
    # DrQ-v2 on the env reward (no demos needed): the loop, the replay and the logs on the suite
    from rot.training.trainer import Trainer

    cfg = _cfg(
        "task=hopper", "task.episode_frames=100", "method=drqv2", *TINY,
        "num_seed_frames=200", "num_train_frames=400", "eval_every_frames=200",
        "save_every_frames=100000",
    )  # fmt: skip
    trainer = Trainer(cfg, tmp_path / "run")
    metrics = trainer.train()
    assert np.isfinite(metrics["eval/episode_reward"]) and metrics["eval/episode_reward"] != 0
    assert trainer.frame >= 400 and trainer.replay.size > 0
    # Hopper reports no success (suite.has_success=false): the console shows none
    evals = [x for x in capsys.readouterr().out.splitlines() if x.startswith("eval ")]
    assert evals and all("success" not in x and "episode_reward" in x for x in evals)


def test_maze_path_by_hand():
    from rot.envs.gymnasium_experts import maze_path

    umaze = [[1, 1, 1, 1, 1], [1, 0, 0, 0, 1], [1, 1, 1, 0, 1], [1, 0, 0, 0, 1], [1, 1, 1, 1, 1]]
    # from the bottom-left arm to the top-left one: around the U
    assert maze_path(umaze, (3, 1), (1, 1)) == [
        (3, 1), (3, 2), (3, 3), (2, 3), (1, 3), (1, 2), (1, 1)
    ]  # fmt: skip
    assert maze_path(umaze, (1, 2), (1, 2)) == [(1, 2)]
    walled = [[0, 1, 0]]
    assert maze_path(walled, (0, 0), (0, 2)) is None
    # a diverse maze's map marks goal, reset and combined cells with letters: free, and a wall
    # beside them stays a wall (through numpy the map would be all str, and "1" != 1)
    lettered = [[1, 1, 1, 1], [1, "r", 1, "g"], [1, "c", 0, 0], [1, 1, 1, 1]]
    assert maze_path(lettered, (1, 1), (1, 3)) == [(1, 1), (2, 1), (2, 2), (2, 3), (1, 3)]
    assert maze_path([["r", 1, "g"]], (0, 0), (0, 2)) is None


def test_the_maze_expert_goes_around_a_wall_on_a_map_with_letters():
    from rot.envs.gymnasium_experts import maze_action

    class Maze:  # cell (row, col) has its centre at x = col, y = row
        maze_map = [[1, 1, 1, 1], [1, "r", 1, "g"], [1, "c", 0, 0], [1, 1, 1, 1]]

        def cell_xy_to_rowcol(self, xy):
            return round(xy[1]), round(xy[0])

        def cell_rowcol_to_xy(self, rowcol):
            return np.array([rowcol[1], rowcol[0]], np.float64)

    # at rest in the reset cell (1, 1), the goal in (1, 3) beyond the wall at (1, 2): the next
    # cell is (2, 1), so the force is 10 * (+1 in y) clipped; through the wall it would be +x
    force = maze_action(Maze(), np.array([1.0, 1.0, 0.0, 0.0]), np.array([3.0, 1.0]))
    np.testing.assert_array_equal(force, [0.0, 1.0])


def test_the_scripted_maze_expert_reaches_the_goal_and_others_have_none():
    env = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    try:
        reached = []
        for _ in range(5):
            env.reset()
            reached.append(any(env.step(env.expert_action())[2] for _ in range(300)))
        assert all(reached)
        assert env.reports_success  # info["success"]
    finally:
        env.close()
    hopper = GymnasiumEnv("Hopper-v5", seed=0)
    try:
        with pytest.raises(NotImplementedError, match="no scripted expert: train one"):
            hopper.expert_action()
        hopper.reset()
        hopper.step(np.zeros(3, np.float32))
        assert hopper.reports_success is False  # no success key in its info
    finally:
        hopper.close()


def _reacher_obs(q, target, qdot=(0.0, 0.0)):
    """Reacher's observation ``(10,)`` at joint angles ``q``, the target and joint speeds (the
    fingertip offset, unread by the expert, left at 0)."""
    q = np.asarray(q, np.float64)
    return np.concatenate([np.cos(q), np.sin(q), target, qdot, [0.0, 0.0]])


def test_the_reacher_expert_by_hand():
    from rot.envs.gymnasium_experts import reacher_action

    # stretched out (the target at 0.1 + 0.11 along x): q* = (0, 0); PD 0.3 e - 0.05 qdot
    a = reacher_action(_reacher_obs([0.5, 0.0], [0.21, 0.0], [0.2, -0.4]))
    # (arccos near 1 turns the rounding of 0.21^2 into an elbow angle of ~3e-8)
    np.testing.assert_allclose(a, [0.3 * -0.5 - 0.05 * 0.2, 0.05 * 0.4], atol=1e-7)
    # the target at sqrt(0.1^2 + 0.11^2): a right-angled elbow, on the side the elbow is on;
    # the shoulder turns back by atan(0.11 / 0.1)
    r, back = np.hypot(0.1, 0.11), np.arctan2(0.11, 0.1)
    a = reacher_action(_reacher_obs([0.0, 0.1], [r, 0.0]))
    np.testing.assert_allclose(a, [0.3 * -back, 0.3 * (np.pi / 2 - 0.1)], atol=1e-12)
    a = reacher_action(_reacher_obs([0.0, -0.1], [r, 0.0]))
    np.testing.assert_allclose(a, [0.3 * back, 0.3 * (-np.pi / 2 + 0.1)], atol=1e-12)
    # the shoulder's error wraps: from -pi + 0.1 to pi - 0.1 is -0.2, not 2 pi - 0.2
    far = 0.21 * np.array([np.cos(np.pi - 0.1), np.sin(np.pi - 0.1)])
    a = reacher_action(_reacher_obs([-np.pi + 0.1, 0.0], far))
    np.testing.assert_allclose(a, [0.3 * -0.2, 0.0], atol=1e-7)
    # a large error saturates at the torque bounds (the elbow's ~3e-8 as above)
    a = reacher_action(_reacher_obs([0.0, 0.0], [0.0, 0.21]), gains=(10, 0))
    assert a[0] == 1.0 and abs(a[1]) < 1e-6


def test_the_scripted_reacher_expert_reaches_every_target():
    env = GymnasiumEnv("Reacher-v5", seed=0)
    zero = GymnasiumEnv("Reacher-v5", seed=0)
    try:
        returns, zero_returns = [], []
        for _ in range(5):
            env.reset(), zero.reset()
            total = zero_total = 0.0
            for _ in range(50):
                obs, reward, _ = env.step(env.expert_action())
                zero_total += zero.step(np.zeros(2, np.float32))[1]
                total += reward
            assert np.linalg.norm(obs[8:10]) < 1e-3  # the fingertip on the target
            returns.append(total), zero_returns.append(zero_total)
        assert np.mean(returns) > -6.0 > np.mean(zero_returns)  # -3.8 on seeds 0-49 (docstring)
        assert not env.reports_success  # Reacher reports none: its return is the score
    finally:
        env.close(), zero.close()


def test_collecting_from_an_env_that_reports_success_without_has_success_says_so(tmp_path, capsys):
    from rot.data.collect import collect_demos

    for flag, said in [("false", True), ("true", False)]:
        with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
            cfg = compose("collect_demos", [
                "suite=gymnasium", "task=point_maze", "num_demos=1",
                f"suite.has_success={flag}",
            ])  # fmt: skip
        collect_demos(cfg, tmp_path / f"{flag}.npz")
        notes = [x for x in capsys.readouterr().err.splitlines() if x.startswith("note: ")]
        assert notes == ([
            "note: point_maze reports success (info['is_success'] or info['success']), but "
            "suite.has_success=false: episodes are kept by return (min_return); "
            "suite.has_success=true keeps only successes"
        ] if said else [])  # fmt: skip


def test_a_goal_envs_achieved_goal_is_added_where_the_observation_leaves_it_out():
    from rot.envs.gymnasium_suite import holds

    assert holds(np.array([3.0, 1.0, 2.0, 5.0]), np.array([1.0, 2.0]))
    assert not holds(np.array([3.0, 1.0, 5.0, 2.0]), np.array([1.0, 2.0]))  # not contiguous
    assert not holds(np.array([1.0]), np.array([1.0, 2.0]))
    # the observation holds the achieved goal only where every start does: a coincidence in one
    # (a goal at the origin and two zero velocities) does not drop the goal from the features
    from rot.envs.gymnasium_suite import flatten_keys

    box = gym.spaces.Box(-np.inf, np.inf, (2,))
    space = gym.spaces.Dict(
        {"observation": gym.spaces.Box(-np.inf, np.inf, (4,)), "achieved_goal": box,
         "desired_goal": box}
    )  # fmt: skip
    by_chance = {"observation": np.array([1.0, 0.0, 0.0, 3.0]), "achieved_goal": np.zeros(2)}
    copied = {"observation": np.array([1.0, 2.0, 0.5, 0.5]), "achieved_goal": np.array([2.0, 0.5])}
    not_held = {"observation": np.array([1.0, 2.0, 3.0, 4.0]), "achieved_goal": np.ones(2)}
    assert flatten_keys(space, None, [by_chance, copied]) == ["observation", "desired_goal"]
    assert flatten_keys(space, None, [by_chance, not_held]) == [
        "observation", "achieved_goal", "desired_goal"
    ]  # fmt: skip
    # PointMaze's observation starts with the position, its achieved goal: not repeated
    maze = GymnasiumEnv("PointMaze_UMaze-v3", seed=0, make_kwargs=UMAZE)
    # AntMaze's observation leaves out the ant's x, y (its achieved goal): added
    ant = GymnasiumEnv("AntMaze_UMaze-v5", seed=3)
    try:
        assert maze._keys == ["observation", "desired_goal"]
        assert ant._keys == ["observation", "achieved_goal", "desired_goal"]
        obs, _ = ant._env.reset(seed=4)
        np.testing.assert_array_equal(
            ant._features(obs),
            np.concatenate([obs[k] for k in ant._keys]).astype(np.float32),
        )
        space = ant._env.observation_space
        assert ant.features_dim == sum(space[k].shape[0] for k in ant._keys)
        # the check's reset does not change the episodes: the first one is the seed's
        first = ant.reset()
        again = GymnasiumEnv("AntMaze_UMaze-v5", seed=3)
        try:
            expect, _ = again._env.reset(seed=3)
            np.testing.assert_array_equal(first, again._features(expect))
        finally:
            again.close()
    finally:
        maze.close()
        ant.close()


class _Quits(gym.Env):
    """Truncates itself after 3 steps (no TimeLimit wrapper); stepped after that it raises."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-10.0, 10.0, (1,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.t = 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        assert self.t < 3, "stepped after its own truncation"
        self.t += 1
        return np.full(1, self.t, np.float32), 1.0, False, self.t == 3, {}


def test_an_env_that_truncates_itself_holds_its_last_observation():
    gym.register("RotQuits-v0", entry_point=_Quits)
    env = GymnasiumEnv("RotQuits-v0", seed=0)
    try:
        env.reset()
        steps = [env.step(np.zeros(1)) for _ in range(6)]
        assert [float(f[0]) for f, _, _ in steps] == [1.0, 2.0, 3.0, 3.0, 3.0, 3.0]
        assert [r for _, r, _ in steps] == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    finally:
        env.close()


def test_fetch_frames_draw_each_episodes_goal_as_its_own_render_does():
    """After each reset the ``target0`` site sits where gymnasium-robotics' own
    ``_render_callback`` (what its ``render()`` calls) puts it in a twin env, for the generic
    suite and the Fetch suite, and the live simulation is not touched (no ``mj_forward``)."""
    import mujoco

    from rot.envs.fetch import FetchEnv
    from rot.envs.render import place_goal_site

    camera = {"distance": 1.0, "azimuth": 150.0, "elevation": -25.0, "lookat": [1.3, 0.75, 0.45]}
    pairs = [
        (GymnasiumEnv("FetchReach-v4", seed=0), GymnasiumEnv("FetchReach-v4", seed=0)),
        tuple(FetchEnv("FetchPush-v4", seed=0, goal=[1.3, 0.75, 0.42], camera=camera)
              for _ in range(2)),
    ]  # fmt: skip
    try:
        for ours, twin in pairs:
            site = mujoco.mj_name2id(ours._u.model, mujoco.mjtObj.mjOBJ_SITE, "target0")
            placed = []
            for _ in range(3):
                ours.reset()
                data = ours._u.data
                before = [data.qpos.copy(), data.qvel.copy(), data.xpos.copy(), data.qacc.copy()]
                place_goal_site(ours._u)  # again: it writes the model's site, nothing live
                after = [data.qpos, data.qvel, data.xpos, data.qacc]
                assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))
                twin._env.reset(seed=twin._seed)
                twin._seed = None
                twin._u._render_callback()
                np.testing.assert_allclose(
                    ours._u.model.site_pos[site], twin._u.model.site_pos[site], atol=1e-12
                )
                placed.append(ours._u.model.site_pos[site].copy())
            if isinstance(ours, GymnasiumEnv):  # random goals: the site moves
                assert not np.allclose(placed[0], placed[1])
    finally:
        for pair in pairs:
            for env in pair:
                env.close()
