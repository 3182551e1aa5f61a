"""Demo file format: round trip, byte reproducibility, and every bad file a clear error."""

import time
import zipfile

import numpy as np
import pytest

from rot.data.demos import DemoError, Demos, ExpertSampler, load_demos, save_demos
from rot.obs_spec import ObsSpec

SHIPPED = [  # ROT's seven, the ten more of ADS and TemporalOT (issue 13), the matrix's drawn three
    "hammer",
    "drawer_close",
    "drawer_open",
    "door_open",
    "bin_picking",
    "button_press_topdown",
    "door_unlock",
    "assembly",
    "basketball",
    "button_press",
    "door_lock",
    "hand_insert",
    "lever_pull",
    "pick_place_wall",
    "push",
    "stick_push",
    "window_open",
    "coffee_push",
    "faucet_close",
    "plate_slide",
]


def _demos(n=3, t=5, pixels=True, states=True):
    rng = np.random.default_rng(0)
    return Demos(
        suite="metaworld",
        task="drawer_close",
        features=rng.standard_normal((n, t + 1, 39)).astype(np.float32),
        actions=rng.uniform(-1, 1, (n, t, 4)).astype(np.float32),
        rewards=rng.standard_normal((n, t)).astype(np.float32),
        successes=np.ones((n, t), bool),
        seeds=np.arange(n),
        pixels=rng.integers(0, 255, (n, t + 1, 3, 8, 8), dtype=np.uint8) if pixels else None,
        states=rng.standard_normal((n, t + 1, 11)) if states else None,
    )


def _write_raw(path, arrays):
    np.savez(path, **arrays)


def _arrays(d, version=2):
    out = {
        "schema_version": np.asarray(version),
        "suite": np.asarray(d.suite),
        "task": np.asarray(d.task),
        "features": d.features,
        "actions": d.actions,
        "rewards": d.rewards,
        "successes": d.successes,
        "seeds": d.seeds,
    }
    if d.pixels is not None:
        out["pixels"] = d.pixels
    if d.states is not None and version >= 2:
        out["states"] = d.states
    return out


def test_roundtrip_and_reproducible_bytes(tmp_path):
    d = _demos()
    save_demos(tmp_path / "a.npz", d)
    save_demos(tmp_path / "b.npz", d)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    back = load_demos(tmp_path / "a.npz", num_demos=2, suite="metaworld", task="drawer_close")
    assert len(back) == 2
    np.testing.assert_array_equal(back.pixels, d.pixels[:2])
    np.testing.assert_array_equal(back.states, d.states[:2])
    obs = back.observations(ObsSpec.pixels(8, 3))
    assert obs.shape == (2, 6, 9, 8, 8)
    np.testing.assert_array_equal(obs[0, 0, 0:3], obs[0, 0, 6:9])  # first frame repeated


@pytest.mark.parametrize(
    "mutate,match",
    [
        (lambda a: a.pop("actions"), "field 'actions': missing"),
        (lambda a: a.update(schema_version=np.asarray(7)), "schema_version"),
        (lambda a: a.update(features=a["features"][:, :-1]), "field 'features'"),
        (lambda a: a.update(features=a["features"].astype(np.float64)), "field 'features'"),
        (lambda a: a["actions"].__setitem__((0, 1, 2), np.nan), "field 'actions': contains NaN"),
        (lambda a: a["features"].__setitem__((1, 1, 2), np.inf), "field 'features': contains NaN"),
        (lambda a: a["actions"].__setitem__((0, 0, 0), 3.0), "outside"),
        (lambda a: a.update(rewards=a["rewards"][:, :2]), "field 'rewards'"),
        (lambda a: a.update(pixels=a["pixels"][..., 0]), "field 'pixels'"),
        (lambda a: a.update(suite=np.asarray(["metaworld"])), "field 'suite'"),
        (lambda a: a.update(states=a["states"].astype(np.float32)), "field 'states'"),
        (lambda a: a.update(states=a["states"][:, 1:]), "field 'states'"),
        (lambda a: a["states"].__setitem__((0, 0, 0), np.nan), "field 'states': contains NaN"),
        (lambda a: a.update(schema_version=np.asarray(1)), "field 'states': is not a field"),
    ],
)
def test_validator_rejects_bad_files(tmp_path, mutate, match):
    arrays = _arrays(_demos())
    mutate(arrays)
    path = tmp_path / "bad.npz"
    _write_raw(path, arrays)
    with pytest.raises(DemoError, match=match) as e:
        load_demos(path)
    assert str(path) in str(e.value)


def test_version_1_files_still_load(tmp_path):
    d = _demos()
    _write_raw(tmp_path / "v1.npz", _arrays(d, version=1))
    back = load_demos(tmp_path / "v1.npz")
    assert back.states is None
    np.testing.assert_array_equal(back.pixels, d.pixels)


def test_missing_truncated_and_pickled_files(tmp_path):
    with pytest.raises(DemoError, match="collect_demos.py suite=metaworld task=hammer$"):
        load_demos(tmp_path / "nope.npz", suite="metaworld", task="hammer")
    with pytest.raises(DemoError, match="train_expert.py suite=dmc task=hopper_hop && .*expert="):
        load_demos(tmp_path / "nope.npz", suite="dmc", task="hopper_hop")  # no scripted expert
    save_demos(tmp_path / "ok.npz", _demos())
    data = (tmp_path / "ok.npz").read_bytes()
    (tmp_path / "trunc.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(DemoError, match="not a readable demo file"):
        load_demos(tmp_path / "trunc.npz")
    arrays = _arrays(_demos())
    arrays["features"] = np.array([object()] * 3, dtype=object)  # would need pickle
    np.savez(tmp_path / "pickled.npz", **arrays)
    with pytest.raises(DemoError, match="not a readable demo file"):
        load_demos(tmp_path / "pickled.npz")


def test_request_mismatches(tmp_path):
    save_demos(tmp_path / "f.npz", _demos(pixels=False, states=False))
    with pytest.raises(DemoError, match="asked for 5 demos"):
        load_demos(tmp_path / "f.npz", num_demos=5)
    with pytest.raises(DemoError, match="neither 'pixels' nor simulator 'states'"):
        load_demos(tmp_path / "f.npz", require_pixels=True)
    with pytest.raises(DemoError, match="task 'drawer_close', not 'hammer'"):
        load_demos(tmp_path / "f.npz", task="hammer")


def test_expert_sampler_pairs():
    d = _demos(n=2, t=4, pixels=False)
    s = ExpertSampler(d, ObsSpec.features(39), "cpu", seed=0)
    assert len(s) == 8
    b = s.sample(64)
    feats = d.features[:, :-1].reshape(-1, 39)
    acts = d.actions.reshape(-1, 4)
    for o, a in zip(b.obs.numpy(), b.action.numpy(), strict=True):
        i = np.flatnonzero((feats == o).all(1))[0]
        np.testing.assert_array_equal(acts[i], a)  # action paired with its own observation


# suite, task, demos, agent steps, action dim, success counted at the end
OTHER_SHIPPED = [
    ("fetch", "fetch_reach", 50, 25, 4, True),
    ("fetch", "fetch_push", 50, 25, 4, True),
    ("fetch", "fetch_pick_and_place", 50, 25, 4, True),
    ("particle", "particle_around", 1, 60, 2, False),
    ("dmc", "cartpole_swingup", 10, 500, 1, False),  # from the trained expert (no success)
    ("dmc", "walker_stand", 10, 500, 6, False),
    ("dmc", "walker_walk", 10, 500, 6, False),
    ("dmc", "finger_spin", 10, 500, 2, False),
    ("dmc", "cheetah_run", 10, 500, 6, False),
    ("dmc", "acrobot_swingup", 10, 500, 1, False),
    ("dmc", "hopper_stand", 10, 500, 4, False),
    ("dmc", "hopper_hop", 10, 500, 4, False),
    ("dmc", "quadruped_run", 10, 500, 12, False),
    ("dmc", "walker_run", 10, 500, 6, False),
    ("gymnasium", "point_maze", 50, 300, 2, False),  # scripted
    ("gymnasium", "reacher", 10, 50, 2, False),  # scripted, no success: kept by return
]
# each DMC file's collect_demos min_return (benchmarks/RESULTS.md 5 and 8.4)
DMC_MIN_RETURN = {
    "cartpole_swingup": 700,
    "walker_stand": 900,
    "walker_walk": 850,
    "finger_spin": 700,
    "cheetah_run": 600,
    "acrobot_swingup": 80,
    "hopper_stand": 700,
    "hopper_hop": 60,
    "quadruped_run": 250,
    "walker_run": 250,
    "reacher": -10,  # the scripted expert's -3.8 on average (rot/envs/gymnasium_experts.py)
}


@pytest.mark.parametrize("suite,task,n,steps,adim,at_end", OTHER_SHIPPED)
def test_shipped_fetch_and_particle_demos_are_valid(suite, task, n, steps, adim, at_end):
    from rot.paths import demo_path

    d = load_demos(demo_path("expert_demos", suite, task), suite=suite, task=task)
    if suite == "dmc" or task == "reacher":  # kept by return (collect_demos min_return)
        assert len(d) == n and (d.rewards.sum(1) >= DMC_MIN_RETURN[task]).all()
    else:
        assert len(d) == n and d.success_rate(at_end=at_end) == 1.0
    assert d.actions.shape[1:] == (steps, adim)
    assert d.pixels is None and d.states.shape[:2] == (n, steps + 1)  # frames come from states


@pytest.mark.parametrize("task", SHIPPED)
def test_shipped_demos_are_valid(task):
    from omegaconf import OmegaConf

    from rot.paths import REPO_ROOT, demo_path

    d = load_demos(
        demo_path("expert_demos", "metaworld", task),
        suite="metaworld",
        task=task,
        require_pixels=True,
    )
    assert len(d) == 10 and d.success_rate() == 1.0
    frames = OmegaConf.load(REPO_ROOT / "cfgs" / "task" / f"{task}.yaml").episode_frames
    steps = -(-frames // 2)  # action repeat 2 (bin_picking 175 -> 88)
    assert d.actions.shape[1:] == (steps, 4)
    assert d.pixels is None and d.states.shape[:2] == (len(d), steps + 1)


def test_shipped_demos_are_small_and_carry_states():
    """Issue 13's budget: every shipped demo file together in <= 20 MB (pixels are rendered
    from the states on use, not shipped)."""
    from rot.data.demos import SCHEMA_VERSION
    from rot.paths import REPO_ROOT

    files = sorted((REPO_ROOT / "expert_demos").glob("*/*/demos.npz"))
    assert len(files) >= len(SHIPPED) + len(OTHER_SHIPPED)
    assert sum(f.stat().st_size for f in files) <= 20e6
    for f in files:
        with np.load(f, allow_pickle=False) as z:
            assert int(z["schema_version"]) == SCHEMA_VERSION and "states" in z.files, f
            assert "pixels" not in z.files, f


def test_demo_file_is_a_plain_npz_and_byte_reproducible(tmp_path, monkeypatch):
    save_demos(tmp_path / "a.npz", _demos())
    later = time.time() + 3600  # a write an hour later must not differ (no timestamps)
    monkeypatch.setattr(time, "time", lambda: later)
    save_demos(tmp_path / "b.npz", _demos())
    monkeypatch.undo()
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    with np.load(tmp_path / "a.npz", allow_pickle=False) as z:  # numpy reads it, no pickle
        np.testing.assert_array_equal(z["actions"], _demos().actions)
    with zipfile.ZipFile(tmp_path / "a.npz") as zf:
        assert zf.testzip() is None
