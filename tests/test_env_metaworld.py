"""Meta-World adapter: specs, episode length with action repeat, stacking, determinism, success."""

import numpy as np
import pytest
from omegaconf import OmegaConf

from rot.envs import make_env, stack_frames

SUITE = OmegaConf.create(
    {
        "_target_": "rot.envs.suites.MetaWorld",
        "name": "metaworld",
        "action_repeat": 2,
        "frame_stack": 3,
        "img_size": 84,
        "strict_success_steps": 10,
    }
)


def _task(name="drawer_close", env_name="drawer-close-v3", frames=125):
    return OmegaConf.create(
        {
            "name": name,
            "suite": "metaworld",
            "env_name": env_name,
            "episode_frames": frames,
            "camera": "corner",
        }
    )


def _rollout(env, actions):
    ts = env.reset()
    out = [ts]
    for a in actions:
        ts = env.step(a)
        out.append(ts)
        if ts.last:
            break
    return out


def test_features_spec_length_and_expert_success():
    env = make_env(SUITE, _task(), "features", seed=0)
    try:
        assert env.obs_spec.shape == (39,) and env.action_shape == (4,)
        ts = env.reset()
        assert ts.first and ts.observation.dtype == np.float32 and ts.pixels is None
        steps, success = 0, False
        while not ts.last:
            ts = env.step(env.suite_env.expert_action())
            steps += 1
            success |= ts.success
        assert steps == 63 == env.episode_steps  # ceil(125 / 2)
        assert env._physics_steps == 125
        assert success
    finally:
        env.close()


def test_pixels_stacking_upright_and_determinism():
    envs = [make_env(SUITE, _task(), "pixels", seed=3) for _ in range(2)]
    try:
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (5, 4)).astype(np.float32)
        a, b = (_rollout(e, actions) for e in envs)
        first = a[0].observation
        assert first.shape == (9, 84, 84) and first.dtype == np.uint8
        np.testing.assert_array_equal(first[:3], first[6:])  # reset frame repeated
        np.testing.assert_array_equal(a[1].observation[:6], first[3:])  # shifted by one frame
        for x, y in zip(a, b, strict=True):  # same seed -> same everything
            np.testing.assert_array_equal(x.observation, y.observation)
            np.testing.assert_array_equal(x.features, y.features)
            assert x.reward == y.reward
        # frames are the corner camera rotated by 180 degrees (it renders upside down)
        raw = envs[0].suite_env._renderer._renderer.render()
        np.testing.assert_array_equal(envs[0].render(), raw[::-1, ::-1].transpose(2, 0, 1))
    finally:
        for e in envs:
            e.close()


def test_task_variations_drawn_per_reset_and_seeded():
    env = make_env(SUITE, _task(), "features", seed=5)
    other = make_env(SUITE, _task(), "features", seed=6)
    try:
        inits = [env.reset().features for _ in range(4)]
        assert len({x.tobytes() for x in inits}) > 1  # variations change across resets
        assert not np.array_equal(other.reset().features, inits[0])
    finally:
        env.close()
        other.close()


def test_bin_picking_length_and_bad_inputs():
    env = make_env(SUITE, _task("bin_picking", "bin-picking-v3", 175), "features", seed=0)
    try:
        assert env.episode_steps == 88
        env.reset()
        with pytest.raises(ValueError, match="action shape"):
            env.step(np.zeros(3, np.float32))
        with pytest.raises(ValueError, match="non-finite"):
            env.step(np.array([np.nan, 0, 0, 0], np.float32))
    finally:
        env.close()
    with pytest.raises(ValueError, match="unknown Meta-World env"):
        make_env(SUITE, _task("x", "not-a-task-v3"), "features", seed=0)
    with pytest.raises(ValueError, match="obs_type"):
        make_env(SUITE, _task(), "rgb", seed=0)
    bad_suite = OmegaConf.merge(SUITE, {"name": "atari"})
    with pytest.raises(
        ValueError, match=r"^suite.name must be 'metaworld' for MetaWorld, got 'atari'"
    ):
        make_env(bad_suite, _task(), "features", seed=0)
    with pytest.raises(
        ValueError, match=r"unknown suite class suite._target_='rot.envs.suites.Atari'"
    ):
        make_env(
            OmegaConf.merge(SUITE, {"_target_": "rot.envs.suites.Atari"}), _task(), "features", 0
        )
    with pytest.raises(
        ValueError, match=r"suite 'metaworld' has no _target_ .*known suites: \['dmc'"
    ):
        make_env(OmegaConf.masked_copy(SUITE, ["name"]), _task(), "features", seed=0)
    with pytest.raises(ValueError, match=r"^suite.frame_stack must be an integer >= 1, got 0$"):
        make_env(OmegaConf.merge(SUITE, {"frame_stack": 0}), _task(), "features", seed=0)


def test_stack_frames():
    f = np.arange(4)[:, None, None, None] * np.ones((1, 1, 1, 1), np.uint8)
    s = stack_frames(f, 3)[:, :, 0, 0]
    np.testing.assert_array_equal(s, [[0, 0, 0], [0, 0, 1], [0, 1, 2], [1, 2, 3]])


def test_variation_seed_fixes_the_set_seed_the_draws():
    a = make_env(SUITE, _task(), "features", seed=5)
    b = make_env(SUITE, _task(), "features", seed=6, variation_seed=5)
    c = make_env(SUITE, _task(), "features", seed=6)
    try:
        tasks = [[t.data for t in e.suite_env._tasks] for e in (a, b, c)]
        assert tasks[0] == tasks[1] and tasks[0] != tasks[2]
        draws_a = [a.suite_env.reset() is not None and a.suite_env.task_index for _ in range(8)]
        draws_b = [b.suite_env.reset() is not None and b.suite_env.task_index for _ in range(8)]
        assert draws_a != draws_b
    finally:
        for e in (a, b, c):
            e.close()


def test_cached_variations_are_mt1s_and_change_no_trajectory():
    """The variations are made once per process (rot.envs.metaworld.variations): they equal a
    fresh MT1's, and an env built on them steps exactly as one built the uncached way."""
    import metaworld

    from rot.envs.metaworld import MetaWorldEnv, variations

    fresh = metaworld.MT1("drawer-close-v3", seed=3)
    assert [t.data for t in variations("drawer-close-v3", 3)] == [t.data for t in fresh.train_tasks]
    state = np.random.get_state()
    ours = MetaWorldEnv("drawer-close-v3", seed=3)
    assert variations("drawer-close-v3", 3) is ours._tasks  # the cached set
    assert np.array_equal(np.random.get_state()[1], state[1])  # numpy's global RNG untouched
    ref = fresh.train_classes["drawer-close-v3"]()  # the uncached construction, as before
    ref.seed(3)
    rng, actions = np.random.default_rng(3), np.random.default_rng(0).uniform(-1, 1, (30, 4))
    for _ in range(2):
        task = int(rng.integers(50))
        ours_obs = ours.reset()
        assert ours.task_index == task
        ref.set_task(fresh.train_tasks[task])
        np.testing.assert_array_equal(ours_obs, ref.reset()[0].astype(np.float32))
        for a in actions:
            np.testing.assert_array_equal(ours.step(a)[0], ref.step(a)[0].astype(np.float32))
    ours.close()
    ref.close()


def _task_configs() -> dict[str, dict]:
    """Every ``cfgs/task/*.yaml`` of the metaworld suite, by file name."""
    from rot.paths import REPO_ROOT

    out = {}
    for path in sorted((REPO_ROOT / "cfgs" / "task").glob("*.yaml")):
        cfg = OmegaConf.to_container(OmegaConf.load(path))
        if cfg.get("suite") == "metaworld":
            out[path.stem] = cfg
    return out


def test_every_registered_metaworld_task_has_a_config():
    """A metaworld release that adds (or renames) a task fails here instead of silently lacking
    its config; each config is named after its env (``hand-insert-v3`` -> ``hand_insert``)."""
    import metaworld

    configs = _task_configs()
    by_env = {cfg["env_name"]: name for name, cfg in configs.items()}
    assert sorted(by_env) == sorted(metaworld.ALL_V3_ENVIRONMENTS)
    assert len(by_env) == len(configs) == 50  # metaworld 3.1.1: one config per env
    for env_name, name in by_env.items():
        cfg = configs[name]
        assert name == cfg["name"] == env_name.removesuffix("-v3").replace("-", "_")
        assert cfg["camera"] in ("corner", "corner2", "corner3") and cfg["episode_frames"] > 0
        assert cfg["episode_frames"] <= 500  # Meta-World's own limit (max_path_length)
