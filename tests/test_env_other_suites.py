"""DMC, Fetch and particle adapters through their shipped configs: specs, episode length with
action repeat, stacking, determinism, upright frames, reward/success, fixed Fetch goal, experts."""

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tiny import TINY

from rot.envs import make_env

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")


def _cfg(suite, task):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", [f"suite={suite}", f"task={task}"])


def _env(suite, task, obs_type="features", seed=0, **kw):
    cfg = _cfg(suite, task)
    return make_env(cfg.suite, cfg.task, obs_type, seed=seed, **kw)


def _episode(env, policy):
    ts = env.reset()
    steps, rewards, successes = 0, [], []
    while not ts.last:
        ts = env.step(policy(ts))
        steps += 1
        rewards.append(ts.reward)
        successes.append(ts.success)
    return steps, np.array(rewards), np.array(successes)


# (suite, task, features dim, action dim, agent steps per episode)
SPECS = [
    ("dmc", "cartpole_swingup", 5, 1, 500),
    ("dmc", "walker_walk", 24, 6, 500),
    ("dmc", "quadruped_run", 78, 12, 500),
    ("fetch", "fetch_reach", 13, 4, 25),
    ("fetch", "fetch_push", 28, 4, 25),
    ("fetch", "fetch_pick_and_place", 28, 4, 25),
    ("particle", "particle_around", 2, 2, 60),
]


@pytest.mark.parametrize("suite,task,dim,adim,steps", SPECS)
def test_specs_length_and_determinism(suite, task, dim, adim, steps):
    envs = [_env(suite, task, seed=4) for _ in range(2)]
    try:
        assert envs[0].obs_spec.shape == (dim,) and envs[0].action_shape == (adim,)
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (steps, adim)).astype(np.float32)
        runs = []
        for env in envs:
            ts, out = env.reset(), []
            for a in actions:
                out.append(ts.features)
                ts = env.step(a)
            assert ts.last and env.episode_steps == steps
            assert np.isfinite(ts.reward) and isinstance(ts.success, bool)
            runs.append(np.array(out))
        assert runs[0].dtype == np.float32 and runs[0].shape == (steps, dim)
        np.testing.assert_array_equal(runs[0], runs[1])  # same seed, same actions -> same states
    finally:
        for env in envs:
            env.close()


@pytest.mark.parametrize("suite,task", [("dmc", "cartpole_swingup"), ("fetch", "fetch_push")])
def test_pixel_observations_stack_three_frames(suite, task):
    env = _env(suite, task, "pixels", seed=1)
    try:
        ts = env.reset()
        assert ts.observation.shape == (9, 84, 84) and ts.observation.dtype == np.uint8
        np.testing.assert_array_equal(ts.observation[:3], ts.observation[6:])
        nxt = env.step(np.zeros(env.action_shape, np.float32))
        np.testing.assert_array_equal(nxt.observation[:6], ts.observation[3:])
        assert nxt.observation[6:].std() > 5  # a real image, not a blank frame
    finally:
        env.close()


def test_dmc_frames_match_dm_control_upright_render():
    for task, cam in (("cartpole_swingup", 0), ("quadruped_run", 2)):
        env = _env("dmc", task, "pixels", seed=2)
        try:
            env.reset()
            env.step(np.zeros(env.action_shape, np.float32))
            ours = env.render()
            physics = env.suite_env._env.physics
            ref = physics.render(
                84, 84, camera_id=cam, render_flag_overrides={"shadow": False, "reflection": False}
            )
            assert np.abs(ours.transpose(1, 2, 0).astype(int) - ref).mean() < 1.0
        finally:
            env.close()


def _corr(a, b):
    a, b = a.astype(np.float64).ravel(), b.astype(np.float64).ravel()
    return float(np.corrcoef(a, b)[0, 1])


def test_fetch_frames_upright_like_gymnasium_render():
    import gymnasium as gym

    cfg = _cfg("fetch", "fetch_push")
    env = make_env(cfg.suite, cfg.task, "pixels", seed=3)
    ref_env = gym.make(
        "FetchPush-v4",
        render_mode="rgb_array",
        width=84,
        height=84,
        default_camera_config={k: v for k, v in cfg.task.camera.items()},
        disable_env_checker=True,
    )
    try:
        env.reset()
        ref_env.reset(seed=3)
        ours = env.render().transpose(1, 2, 0)
        ref = ref_env.render()  # gymnasium's upright frame (with shadows: not pixel-identical)
        assert _corr(ours, ref) > 0.9 > _corr(ours, ref[::-1])
    finally:
        env.close()
        ref_env.close()


def test_fetch_goal_fixed_start_randomized():
    for task in ("fetch_reach", "fetch_push"):
        cfg = _cfg("fetch", task)
        env = make_env(cfg.suite, cfg.task, "features", seed=0)
        try:
            starts = []
            for _ in range(4):
                f = env.reset().features
                np.testing.assert_allclose(f[-3:], cfg.task.goal, atol=1e-6)
                starts.append(f[:6].round(4).tobytes())
            assert len(set(starts)) == 4  # gripper (Reach) or block (Push) start varies
        finally:
            env.close()


@pytest.mark.parametrize("task", ["fetch_reach", "fetch_push", "fetch_pick_and_place"])
def test_fetch_scripted_experts_succeed_at_the_end(task):
    env = _env("fetch", task, seed=7)
    try:
        for _ in range(3):
            _, rewards, successes = _episode(env, lambda ts: env.suite_env.expert_action())
            assert successes[-1] and rewards[-1] == 0.0  # sparse reward: 0 at the goal
    finally:
        env.close()


def test_particle_expert_goes_around_the_obstacle_and_frame_is_upright():
    env = _env("particle", "particle_around", "pixels", seed=0)
    try:
        ts = env.reset()
        path = [ts.features]
        while not ts.last and not ts.success:
            ts = env.step(env.suite_env.expert_action())
            path.append(ts.features)
        assert ts.success and len(path) < 40
        dist = np.linalg.norm(np.array(path) - 0.5, axis=1)
        assert dist.min() >= 0.3 - 1e-6  # never inside the obstacle
        straight = env.suite_env
        straight.start_noise = 0.0  # from (0.1, 0.9), on the diagonal through the obstacle
        straight.reset()
        for _ in range(30):  # walking straight at the goal gets stuck on the obstacle's edge
            f, _, s = straight.step(np.array([1.0, -1.0]))
        assert not s and abs(np.linalg.norm(f - 0.5) - 0.3) < 1e-6
        img = env.render()
        green = (img[1] > 150) & (img[0] < 100)
        rows, cols = np.nonzero(green)
        assert rows.mean() > 70 and cols.mean() > 70  # the goal (0.9, 0.1) is bottom-right
    finally:
        env.close()


def test_unknown_tasks():
    cfg = _cfg("dmc", "cartpole_swingup")
    with pytest.raises(ValueError, match="unknown DMC task"):
        make_env(cfg.suite, OmegaConf.merge(cfg.task, {"task": "fly"}), "features", seed=0)
    cfg = _cfg("fetch", "fetch_reach")
    with pytest.raises(ValueError, match="unknown Fetch task"):
        make_env(
            cfg.suite, OmegaConf.merge(cfg.task, {"env_id": "FetchSlide-v4"}), "features", seed=0
        )


def test_success_any_step_or_at_the_end():
    from rot.data.episode import succeeded

    flicker = np.array([False, True, False])
    assert succeeded(flicker) and not succeeded(flicker, at_end=True)
    assert succeeded(np.array([False, False, True]), at_end=True)


# DMC episodes cut to 200 physics steps (100 agent steps): 4 episodes, 100 updates, 2 evals
SHORT_DMC = ["task.episode_frames=200"]


@pytest.mark.parametrize(
    "suite,task,obs_type,method,frames,extra",
    [
        ("dmc", "cartpole_swingup", "features", "drqv2", 800, SHORT_DMC),  # no demos needed
        ("dmc", "cartpole_swingup", "pixels", "drqv2", 800, [*SHORT_DMC, "suite.img_size=42"]),
        ("fetch", "fetch_reach", "features", "ot", 300, []),  # shipped demos
        ("particle", "particle_around", "features", "ot", 360, []),
    ],
)
def test_train_rot_runs_on_each_suite(suite, task, obs_type, method, frames, extra, tmp_path):
    from rot.training.trainer import Trainer

    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        cfg = compose(
            "train_rot",
            [
                f"suite={suite}",
                f"task={task}",
                f"obs_type={obs_type}",
                f"method={method}",
                *TINY,
                f"num_seed_frames={frames // 2}",
                f"num_train_frames={frames}",
                f"eval_every_frames={frames}",
                f"save_every_frames={frames}",
                *extra,
            ],
        )
    metrics = Trainer(cfg, tmp_path / "run").train()
    assert np.isfinite(metrics["eval/episode_reward"])
    rows = (tmp_path / "run" / "train.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert "critic_loss" in header and any(r.split(",")[header.index("critic_loss")] for r in rows)
