"""Demo pixels rendered from recorded simulator states: bit-identical to the frames recorded
during collection, cached outside the repository, and a clear error where they cannot be made."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from rot.data import demo_frames
from rot.data.collect import collect_demos, replay_states
from rot.data.demo_frames import frames_key, render_frames, with_frames
from rot.data.demos import DemoError, Demos, load_demos, save_demos
from rot.envs import make_env

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")


def _collect_cfg(suite, task, *overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("collect_demos", [f"suite={suite}", f"task={task}", *overrides])


def _collect(tmp_path, suite, task, frames=20, n=1):
    """``n`` scripted demos of ``frames`` physics steps, pixels recorded during collection."""
    cfg = _collect_cfg(
        suite, task, f"num_demos={n}", "record_pixels=true", f"task.episode_frames={frames}"
    )
    cfg.suite.has_success = False  # short episodes end before the task is done: keep them
    collect_demos(cfg, tmp_path / f"{task}.npz")
    return cfg, load_demos(tmp_path / f"{task}.npz")


@pytest.mark.parametrize(
    "suite,task",
    [
        ("metaworld", "drawer_close"),
        # corner3 camera, a variation that moves objects (13 s; drawer_close's path is the same)
        pytest.param("metaworld", "hammer", marks=pytest.mark.slow),
        ("fetch", "fetch_push"),
        ("particle", "particle_around"),
    ],
)
def test_collected_states_render_the_recorded_frames_bit_for_bit(tmp_path, suite, task):
    cfg, demos = _collect(tmp_path, suite, task, n=2)
    assert demos.states is not None and demos.states.dtype == np.float64
    assert demos.states.shape[:2] == demos.features.shape[:2]
    frames = render_frames(dataclasses.replace(demos, pixels=None), cfg.suite, cfg.task)
    assert frames.dtype == np.uint8 and frames.shape == demos.pixels.shape
    np.testing.assert_array_equal(frames, demos.pixels)
    assert not np.array_equal(frames[0, 0], frames[0, -1])  # the episode moves


def test_dmc_states_render_the_recorded_frames_bit_for_bit():
    cfg = _collect_cfg("dmc", "walker_walk", "task.episode_frames=40")
    env = make_env(cfg.suite, cfg.task, "features", seed=7, record_pixels=True)
    rng = np.random.default_rng(0)
    ts = env.reset()
    pixels, states = [ts.pixels], [env.suite_env.get_state()]
    while not ts.last:
        ts = env.step(rng.uniform(-1, 1, env.action_shape).astype(np.float32))
        pixels.append(ts.pixels)
        states.append(env.suite_env.get_state())
    env.close()
    t = len(states) - 1
    demos = Demos(
        suite="dmc",
        task="walker_walk",
        features=np.zeros((1, t + 1, 24), np.float32),
        actions=np.zeros((1, t, 6), np.float32),
        rewards=np.zeros((1, t), np.float32),
        successes=np.zeros((1, t), bool),
        seeds=np.array([7]),
        states=np.stack(states)[None],
    )
    np.testing.assert_array_equal(render_frames(demos, cfg.suite, cfg.task)[0], np.stack(pixels))


@pytest.mark.parametrize(
    "suite,task", [("metaworld", "bin_picking"), ("fetch", "fetch_pick_and_place")]
)
def test_rendering_does_not_change_the_dynamics(suite, task):
    """Frames are drawn from a private copy of the state: the same actions give the same
    features whether every step is rendered or not."""
    cfg = _collect_cfg(suite, task, "task.episode_frames=60")
    runs = []
    for record in (False, True):
        env = make_env(cfg.suite, cfg.task, "features", seed=3, record_pixels=record)
        ts, feats = env.reset(), []
        while not ts.last:
            ts = env.step(env.suite_env.expert_action())
            feats.append(ts.features)
        env.close()
        runs.append(np.stack(feats))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_replay_states_reproduces_collected_states_and_rejects_other_demos(tmp_path):
    cfg, demos = _collect(tmp_path, "metaworld", "drawer_close", n=2)
    np.testing.assert_array_equal(replay_states(demos, cfg.suite, cfg.task), demos.states)
    other = dataclasses.replace(demos, seeds=demos.seeds + 100)  # not how they were collected
    with pytest.raises(DemoError, match="does not reproduce its features"):
        replay_states(other, cfg.suite, cfg.task)


def test_frames_cached_reused_and_rerendered_on_change(tmp_path, monkeypatch):
    cfg, demos = _collect(tmp_path, "metaworld", "drawer_close")
    demos = dataclasses.replace(demos, pixels=None)
    cache = tmp_path / "cache"
    logs: list[str] = []
    first = with_frames(demos, cfg.suite, cfg.task, cache, log=logs.append)
    (cached,) = (cache / "demo_frames" / "metaworld" / "drawer_close").glob("*.npy")
    assert "rendering 1 demo episode(s)" in logs[0] and first.pixels.shape[1:] == (11, 3, 84, 84)

    def no_render(*_):
        raise AssertionError("rendered again although the cache holds the frames")

    monkeypatch.setattr(demo_frames, "render_frames", no_render)
    again = with_frames(demos, cfg.suite, cfg.task, cache, log=logs.append)
    np.testing.assert_array_equal(again.pixels, first.pixels)
    monkeypatch.undo()
    # anything the frames depend on changes the key: states, camera, image size
    moved = dataclasses.replace(demos, states=demos.states + 1e-3)
    key = frames_key(demos, cfg.suite, cfg.task)
    assert frames_key(moved, cfg.suite, cfg.task) != key
    cfg.task.camera = "corner2"
    assert frames_key(demos, cfg.suite, cfg.task) != key
    cfg.task.camera = "corner"
    cfg.suite.img_size = 64
    assert frames_key(demos, cfg.suite, cfg.task) != key
    cfg.suite.img_size = 84
    cfg.task.num_train_frames = 5  # not visual: same key
    assert frames_key(demos, cfg.suite, cfg.task) == key
    # a damaged cache file is rendered again, with a message
    cached.write_bytes(b"not an npy file")
    logs.clear()
    fixed = with_frames(demos, cfg.suite, cfg.task, cache, log=logs.append)
    assert "unreadable" in logs[0] and "rendering" in logs[1]
    np.testing.assert_array_equal(fixed.pixels, first.pixels)


def test_a_cache_that_cannot_be_written_costs_a_rendering_not_the_run(tmp_path):
    cfg, demos = _collect(tmp_path, "particle", "particle_around")
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would go")
    logs: list[str] = []
    out = with_frames(
        dataclasses.replace(demos, pixels=None), cfg.suite, cfg.task, blocker, logs.append
    )
    np.testing.assert_array_equal(out.pixels, demos.pixels)
    assert "could not cache the demo frames" in logs[-1]


def test_default_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("ROT_CACHE_DIR", str(tmp_path / "a"))
    assert demo_frames.cache_dir() == tmp_path / "a"
    monkeypatch.delenv("ROT_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert demo_frames.cache_dir() == tmp_path / "x" / "rot"


def test_no_pixels_and_no_states_is_a_clear_error(tmp_path):
    cfg, demos = _collect(tmp_path, "particle", "particle_around")
    bare = dataclasses.replace(demos, pixels=None, states=None)
    save_demos(tmp_path / "bare.npz", bare)
    with pytest.raises(DemoError, match="neither 'pixels' nor simulator 'states'"):
        load_demos(tmp_path / "bare.npz", require_pixels=True)
    no_states = "use obs_type=features, or recollect them: python scripts/collect_demos.py"
    with pytest.raises(DemoError, match=no_states):
        with_frames(bare, cfg.suite, cfg.task, tmp_path)


def _metaworld_tasks() -> list[str]:
    from rot.paths import REPO_ROOT

    return sorted(
        p.stem
        for p in (REPO_ROOT / "cfgs" / "task").glob("*.yaml")
        if "suite: metaworld" in p.read_text()
    )


@pytest.mark.slow
@pytest.mark.parametrize("task", _metaworld_tasks())
def test_every_metaworld_task_renders_its_recorded_frames(tmp_path, task):
    """All 50 tasks: a task variation's model changes (object and goal placements) are
    restored by the reset of the demo's seed, so its states render the recorded frames."""
    cfg, demos = _collect(tmp_path, "metaworld", task, frames=30)
    frames = render_frames(dataclasses.replace(demos, pixels=None), cfg.suite, cfg.task)
    np.testing.assert_array_equal(frames, demos.pixels)
