"""Reward-scale rules (rot/rewarders/scale.py) by hand, and the replay applying the scale at
sample time to the raw rewards it stores."""

import numpy as np
import pytest
import torch
from test_rewarder import _traj
from tiny import feature_episode
from torch import nn

from rot.data.replay import ReplayBuffer
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec
from rot.ot import cosine_cost, ot_rewards, sinkhorn
from rot.rewarders import OTRewarder, RewarderContext, StepwiseRewarder

SPEC = ObsSpec.features(3)  # the test trajectories: 3 features per step


def _ot_return(x, y):
    """Hand computation: the OT return (transitions 1..T) of sequence x against demo y."""
    c = cosine_cost(torch.from_numpy(x).double(), torch.from_numpy(y).double())
    return float(ot_rewards(c, sinkhorn(c, 0.01, 100))[1:].sum())


def test_first_episode_rule_is_the_papers():
    demos = np.stack([_traj(20, 0.0)])
    rw = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
        scale_rule="first_episode",
        scale_factor=10.0,
    )
    first = _traj(20, 0.3)
    rw.relabel(feature_episode(first), nn.Identity(), frames=40)
    assert rw.scale == pytest.approx(10.0 / abs(_ot_return(first, demos[0])), rel=1e-4)
    before = rw.scale
    rw.relabel(feature_episode(_traj(20, 1.0)), nn.Identity(), frames=40)
    assert rw.scale == before  # set once


def test_null_reference_rule_by_hand():
    demos = np.stack([_traj(20, 0.0), _traj(20, 0.7)])
    rw = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"), scale_factor=10.0
    )  # the default
    # no rollout involved: each demo's first observation held still, against that demo
    nulls = [_ot_return(np.repeat(d[:1], len(d), 0), d) for d in demos]
    expect = 10.0 / np.mean(np.abs(nulls))
    np.testing.assert_allclose(rw.null_returns().numpy(), nulls, rtol=1e-4)
    for phase in (0.05, 2.0):  # whatever the first episode is, the scale is the same
        other = OTRewarder(
            RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
            scale_rule="null_reference",
        )
        other.relabel(feature_episode(_traj(20, phase)), nn.Identity(), frames=40)
        assert other.scale == pytest.approx(expect, rel=1e-4)
    # the null trajectory scores -c and the demo itself about 0 (the entropic floor)
    assert expect * np.mean(nulls) == pytest.approx(-10.0, rel=1e-4)
    assert abs(expect * _ot_return(demos[0], demos[0])) < 0.2 * 10.0


def test_null_reference_recomputed_at_a_target_refresh():
    class Scaled(nn.Module):
        def __init__(self):
            super().__init__()
            self.w = nn.Parameter(torch.tensor([1.0, 1.0, 1.0]))

        def forward(self, x):
            return x * self.w

    demos = np.stack([_traj(20, 0.0)])
    online = Scaled()
    rw = OTRewarder(
        RewarderContext(demos, online, ObsSpec.features(3), "cpu"),
        scale_rule="null_reference",
        target_update_frames=50,
    )
    rw.relabel(feature_episode(_traj(20, 0.1)), online, frames=40)
    s0 = rw.scale
    with torch.no_grad():
        online.w.copy_(torch.tensor([1.0, 0.2, 3.0]))  # other features: another null cost
    rw.relabel(feature_episode(_traj(20, 0.1)), online, frames=40)  # 80 >= 50 frames: refresh
    assert rw.num_refreshes == 1
    feats = demos[0] * np.array([1.0, 0.2, 3.0], np.float32)
    expect = 10.0 / abs(_ot_return(np.repeat(feats[:1], 21, 0), feats))
    assert rw.scale == pytest.approx(expect, rel=1e-4) and rw.scale != pytest.approx(s0)


def test_fixed_rule_cap_and_state_roundtrip():
    demos = np.stack([_traj(20, 0.0)])
    rw = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
        scale_rule="fixed",
        scale=7.0,
    )
    rw.relabel(feature_episode(_traj(20, 0.2)), nn.Identity(), frames=40)
    assert rw.scale == 7.0
    capped = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
        scale_rule="first_episode",
        scale_cap=3.0,
    )
    capped.relabel(feature_episode(_traj(20, 0.01)), nn.Identity(), frames=40)  # close match: huge
    first = 10.0 / abs(_ot_return(_traj(20, 0.01), demos[0]))
    assert first > 3.0 and capped.scale == 3.0
    other = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
        scale_rule="first_episode",
        scale_cap=3.0,
    )
    other.load_state_dict(capped.state_dict())
    assert other.scale == 3.0 and other.reward_scale.set


def test_degenerate_first_return_warns_and_falls_back():
    demos = np.stack([_traj(10, 0.0)])
    rw = StepwiseRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
        cost="euclidean",
        scale_rule="first_episode",
        scale=2.5,
    )
    with pytest.warns(RuntimeWarning, match="fallback scale 2.5"):
        m = rw.relabel(feature_episode(demos[0].copy()), nn.Identity(), frames=20)  # cost exactly 0
    assert rw.scale == 2.5 and m["ot/scale_fallback"] == 1.0


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"scale_rule": "median"}, r"^rewarder.scale_rule must be one of \[.*\], got 'median'$"),
        ({"scale_cap": -1.0}, r"^rewarder.scale_cap must be a number > 0 or null, got -1.0$"),
        ({"scale": 0.0}, r"^rewarder.scale must be a number > 0, got 0.0$"),
        ({"scale_factor": -10.0}, r"^rewarder.scale_factor must be a number > 0, got -10.0$"),
    ],
)
def test_bad_scale_settings_name_the_key(kw, match):
    # checked once, by the rewarder's settings (RewardScale takes them checked)
    demos = np.stack([_traj(20, 0.0)])
    with pytest.raises(ConfigError, match=match):
        OTRewarder(RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"), **kw)


def test_replay_stores_raw_rewards_and_scales_batches():
    rb = ReplayBuffer(100, ObsSpec.features(3), 1, nstep=3, discount=0.9, seed=0)
    ep = feature_episode(_traj(10, 0.0))
    raw = np.linspace(-1.0, -0.1, 10).astype(np.float32)
    ep.rewards = raw.copy()
    rb.add_episode(ep)
    np.testing.assert_array_equal(rb.reward[:10], raw)  # stored unscaled
    rb.rng = np.random.default_rng(1)
    b1 = rb.sample(64, reward_scale=1.0)
    rb.rng = np.random.default_rng(1)
    b3 = rb.sample(64, reward_scale=3.0)
    np.testing.assert_allclose(b3.reward.numpy(), 3.0 * b1.reward.numpy(), rtol=1e-6)
    np.testing.assert_array_equal(rb.reward[:10], raw)  # a new scale does not touch the store
    # by hand for slot 0: 3 * (r0 + 0.9 r1 + 0.81 r2)
    rb.rng = np.random.default_rng(1)
    idx = rb.sample_indices(64)
    k = int(np.flatnonzero(idx == 0)[0]) if (idx == 0).any() else None
    if k is not None:
        expect = 3.0 * (raw[0] + 0.9 * raw[1] + 0.81 * raw[2])
        assert float(b3.reward[k]) == pytest.approx(expect, rel=1e-6)


def test_sampled_returns_equal_the_old_prescaled_store_bit_for_bit():
    """first_episode must reproduce the paper's runs: scaling at sample time gives the same
    float32 returns as storing ``float32(scale * raw)`` did."""
    rng = np.random.default_rng(0)
    raw_t = torch.from_numpy(rng.normal(size=40).astype(np.float32) * 1e-3)
    scale = 10.0 / float(raw_t.sum().abs())
    old_store = (scale * raw_t).numpy().astype(np.float32)  # what relabel stored before
    ep = feature_episode(rng.normal(size=(41, 3)).astype(np.float32))
    new = ReplayBuffer(100, ObsSpec.features(3), 1, nstep=3, discount=0.99, seed=0)
    old = ReplayBuffer(100, ObsSpec.features(3), 1, nstep=3, discount=0.99, seed=0)
    ep.rewards = raw_t.numpy()
    new.add_episode(ep)
    ep.rewards = old_store
    old.add_episode(ep)
    np.testing.assert_array_equal(
        new.sample(256, reward_scale=scale).reward.numpy(), old.sample(256).reward.numpy()
    )


def test_target_update_frames_null_never_refreshes_and_bad_value_is_refused():
    demos = np.stack([_traj(10, 0.0)])
    rw = OTRewarder(
        RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"), target_update_frames=None
    )
    for _ in range(50):
        rw.relabel(feature_episode(_traj(10, 0.3)), nn.Identity(), frames=1000)
    assert rw.num_refreshes == 0
    with pytest.raises(
        ValueError, match="rewarder.target_update_frames must be an integer >= 1 or null, got 0"
    ):
        OTRewarder(
            RewarderContext(demos, nn.Identity(), ObsSpec.features(3), "cpu"),
            target_update_frames=0,
        )
