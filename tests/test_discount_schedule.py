"""ADS's discount schedule (rot/training/discount_schedules.py): the LIS against a brute force, the
progress
measure and the schedule by hand, the replay's n-step returns under a changed discount, config
errors, and a run that trains with it, logs it and resumes it exactly."""

import csv
import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tiny import TINY, feature_episode

from rot.errors import ConfigError
from rot.training.discount_schedules import (
    ConstantDiscount,
    ProgressDiscount,
    longest_increasing_subsequence,
    match_score,
)

ROOT = Path(__file__).resolve().parents[1]
CFGS = str(ROOT / "cfgs")


def _lis_brute_force(seq):
    """The longest strictly increasing subsequence by trying every subset (small n only)."""
    best = 0
    for r in range(len(seq) + 1):
        for idx in itertools.combinations(range(len(seq)), r):
            vals = [seq[i] for i in idx]
            if all(a < b for a, b in zip(vals[:-1], vals[1:], strict=True)):
                best = max(best, r)
    return best


def test_lis_by_hand_and_against_brute_force():
    assert longest_increasing_subsequence([]) == 0
    assert longest_increasing_subsequence([0, 2, 1, 3]) == 3
    assert longest_increasing_subsequence([3, 2, 1]) == 1
    assert longest_increasing_subsequence([1, 1, 1]) == 1  # strictly increasing, as ADS
    assert longest_increasing_subsequence([0, 1, 2, 3, 4]) == 5
    rng = np.random.default_rng(0)
    for _ in range(200):
        seq = rng.integers(0, 6, size=rng.integers(1, 10)).tolist()
        assert longest_increasing_subsequence(seq) == _lis_brute_force(seq), seq


def test_match_score_by_hand():
    # agent step i is nearest to demo step [0, 2, 1, 3][i] among the demo's first four
    nearest = [0, 2, 1, 3]
    cost = torch.ones(5, 6)
    for i, j in enumerate(nearest):
        cost[i, j] = 0.0
    assert match_score(cost, 4) == 3  # LIS of 0, 2, 1, 3
    # at p = 2 only demo steps 0, 1 count: step 1's nearest (2) is out, both columns tie at 1
    # for it, so argmin takes the first: [0, 0] -> 1
    assert match_score(cost, 2) == 1
    assert match_score(cost, 1) == 1
    # progress beyond either length is clipped to it: 3 agent steps on the diagonal of 4
    assert match_score(1 - torch.eye(3, 4), 10) == 3


def _schedule(horizon=10, **kw):
    settings = dict(
        alpha=0.2,
        threshold=0.9,
        progress_start=0.2,
        max_progress_delta=5,
        agent_score_percentile=90,
        ref_score_percentile=50,
        window_episodes=2,
        update_every_episodes=1,
    )
    settings.update(kw)
    return ProgressDiscount(0.99, horizon, **settings)


class _FakeRewarder:
    """Hands the schedule fixed cost matrices (what ClosestDemoRewarder computes)."""

    def __init__(self, episode_cost, demo_costs):
        self.episode_cost, self.demo_costs, self.num_refreshes = episode_cost, demo_costs, 0

    def episode_costs(self, episode):
        return self.episode_cost

    def demo_pair_costs(self):
        return self.demo_costs


def test_discount_is_alpha_to_one_over_progress():
    s = _schedule(horizon=10)
    assert s.progress == 2  # int(0.2 * 10)
    assert s.value == pytest.approx(0.2 ** (1 / 2))
    s.progress = 10
    assert s.value == pytest.approx(0.2 ** (1 / 10))
    assert s.value**10 == pytest.approx(0.2)  # the reward p steps ahead weighs alpha


def test_progress_advances_while_the_agent_follows_the_demo():
    horizon = 10
    one_demo = torch.zeros(1, 1, horizon, horizon)  # unused with one demo: reference p
    follows = _FakeRewarder((1 - torch.eye(horizon)).unsqueeze(0), one_demo)  # agent == demo
    s = _schedule(horizon)
    metrics = s.observe(None, follows)
    # p = 2..6: score p >= int(0.9 p) each time, 5 steps at most per update
    assert s.progress == 7 and metrics["ads/progress"] == 7.0
    assert metrics["ads/discount"] == pytest.approx(0.2 ** (1 / 7))
    s.observe(None, follows)
    assert s.progress == 10  # capped at the horizon
    s.observe(None, follows)
    assert s.progress == 10

    stuck = torch.ones(1, horizon, horizon)
    stuck[:, :, 0] = 0.0  # every agent step nearest to the demo's first: score 1
    s = _schedule(horizon, window_episodes=1)
    s.observe(None, _FakeRewarder(stuck, one_demo))
    # p = 2: int(0.9 * 2) = 1 <= 1 advances (ADS floors the bar); p = 3: int(2.7) = 2 > 1 stops
    assert s.progress == 3
    s.observe(None, _FakeRewarder(stuck, one_demo))
    assert s.progress == 3


def test_agent_score_is_the_percentile_over_episodes_of_the_best_demo():
    horizon = 6
    good = 1 - torch.eye(horizon)
    stuck = torch.ones(horizon, horizon)
    stuck[:, 0] = 0.0
    s = _schedule(horizon, window_episodes=3, agent_score_percentile=50)
    s.costs.extend(
        [
            torch.stack([stuck, good]),  # best demo: 6 at p = 6
            torch.stack([stuck, stuck]),  # 1
            torch.stack([good, stuck]),  # 6
        ]
    )
    assert s.agent_score(6) == 6.0  # median of 6, 1, 6
    s.settings = dataclasses.replace(s.settings, agent_score_percentile=0)  # the lowest
    assert s.agent_score(6) == 1.0


def test_reference_is_the_median_over_ordered_demo_pairs():
    horizon = 4
    s = _schedule(horizon, ref_score_percentile=50)
    aligned = 1 - torch.eye(horizon)
    reversed_ = 1 - torch.eye(horizon).flip(1)  # argmin at p=4: [3, 2, 1, 0] -> LIS 1
    costs = torch.stack(
        [
            torch.stack([aligned, aligned]),  # [0, 1]: LIS p
            torch.stack([reversed_, aligned]),  # [1, 0]: reversed
        ]
    )
    ref = s.reference_scores(costs)
    # pair (0, 1), aligned: p at every p. Pair (1, 0), reversed: row i's zero is at column 3-i,
    # inside the first p columns only if 3-i < p, else the row is all ones and argmin is 0:
    # p=1 [0] -> 1; p=2 [0, 0] -> 1; p=3 [0, 2, 1] -> 2; p=4 [3, 2, 1, 0] -> 1
    assert [match_score(reversed_, p) for p in range(1, 5)] == [1, 1, 2, 1]
    np.testing.assert_allclose(ref, [1.0, 1.5, 2.5, 2.5])  # the median of two: their mean
    np.testing.assert_array_equal(s.reference_scores(costs[:1, :1]), [1, 2, 3, 4])  # one demo


def test_state_dict_round_trip():
    horizon = 10
    follows = _FakeRewarder((1 - torch.eye(horizon)).unsqueeze(0), torch.zeros(1, 1, 10, 10))
    s = _schedule(horizon, update_every_episodes=2)
    for _ in range(3):
        s.observe(None, follows)
    t = _schedule(horizon, update_every_episodes=2)
    t.load_state_dict(s.state_dict())
    assert (t.progress, t.episodes_since_update, len(t.costs)) == (7, 1, 2)
    assert t.observe(None, follows) == s.observe(None, follows)


def test_constant_discount_is_the_config_value():
    c = ConstantDiscount(0.99)
    assert c.value == 0.99 and c.observe(None, None) == {} and c.state_dict() == {}


def test_progress_reads_the_features_relabel_encoded():
    """ADS scores the episode in the features the rewarder just computed: one encoder pass per
    episode, a new pass for a new episode or after a target refresh, and the same costs as a
    fresh computation."""
    from rot.obs_spec import ObsSpec
    from rot.rewarders import OTRewarder, RewarderContext

    rng = np.random.default_rng(0)
    demos = rng.normal(size=(2, 11, 4)).astype(np.float32)
    fp = torch.nn.Linear(4, 3)
    rw = OTRewarder(RewarderContext(demos, fp, ObsSpec.features(4), "cpu"), target_update_frames=30)
    calls = []
    rw.target.register_forward_hook(lambda m, i, o: calls.append(len(i[0])))
    ep = feature_episode(rng.normal(size=(11, 4)).astype(np.float32))
    rw.relabel(ep, fp, frames=11)
    encoded = len(calls)  # the demos (once, cached) and the episode
    costs = rw.episode_costs(ep)
    assert len(calls) == encoded  # no second pass over the episode
    x = rw.encode(rw.episode_observations(ep))
    torch.testing.assert_close(costs, rw.cost_fn(x.expand(2, -1, -1), rw.demo_features()))
    other = feature_episode(rng.normal(size=(11, 4)).astype(np.float32))
    calls.clear()
    rw.episode_costs(other)
    assert calls == [11]  # another episode: encoded
    with torch.no_grad():
        fp.weight.mul_(2.0)
    rw.relabel(other, fp, frames=22)  # 33 frames: the target is refreshed, then `other` scored
    assert rw.num_refreshes == 1
    calls.clear()
    x_new = rw.encode(rw.episode_observations(other))
    torch.testing.assert_close(rw.episode_features(other), x_new)  # the refreshed target's
    assert calls == [11]  # (the direct encode above), none from the cache


def test_replay_returns_follow_a_changed_discount():
    from rot.data.replay import ReplayBuffer
    from rot.obs_spec import ObsSpec

    spec = ObsSpec(kind="features", frame_shape=(2,))
    replay = ReplayBuffer(100, spec, 1, nstep=3, discount=0.99)
    ep = feature_episode(np.zeros((6, 2), np.float32))
    ep.rewards = np.array([1.0, 2.0, 4.0, 8.0, 16.0], np.float32)
    replay.add_episode(ep)
    replay.set_discount(0.5)
    slots, weights, bootstrap, _ = replay.nstep_window(np.array([0, 3]))
    # from t=0: 1 + 0.5*2 + 0.25*4 = 3, bootstrap 0.125; from t=3 (2 steps left): 8 + 8 = 16
    np.testing.assert_allclose(replay._stored_returns(slots, weights), [3.0, 16.0])
    np.testing.assert_allclose(bootstrap, [0.125, 0.25])


def _compose(overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", list(overrides))


def test_config_defaults_and_errors():
    import dataclasses

    from rot.settings import docs, rules
    from rot.training.discount_schedules import ADSSettings

    assert _compose([]).discount_schedule._target_.endswith("ConstantDiscount")
    ads = OmegaConf.to_container(_compose(["discount_schedule=ads"]).discount_schedule)
    assert ads.pop("_target_") == "rot.training.discount_schedules.ProgressDiscount"
    assert ads == dataclasses.asdict(ADSSettings())  # the YAML holds no value of its own
    assert (ads["alpha"], ads["threshold"], ads["progress_start"]) == (0.2, 0.9, 0.2)
    assert (ads["max_progress_delta"], ads["agent_score_percentile"]) == (5, 90)
    assert ads["ref_score_percentile"] == 50
    assert all(len(doc) > 10 for doc in docs(ADSSettings).values())
    assert set(rules(ADSSettings, "discount_schedule")) == {f"discount_schedule.{k}" for k in ads}
    from rot.config_check import check_config

    for bad, message in (
        ("discount_schedule.alpha=1.5", r"^discount_schedule.alpha must be a number > 0 and <= 1"),
        (
            "discount_schedule.max_progress_delta=0",
            r"^discount_schedule.max_progress_delta must be an integer >= 1, got 0$",
        ),
    ):
        with pytest.raises(ConfigError, match=message):
            check_config(_compose(["discount_schedule=ads", bad]), "train_rot")
    with pytest.raises(ConfigError, match=r"unknown discount_schedule setting\(s\) \['aplha'\]"):
        ProgressDiscount(0.99, 10, aplha=0.5)
    with pytest.raises(Exception, match="cosine"):  # no such schedule: Hydra's own message
        _compose(["discount_schedule=cosine"])


RUN = [
    *TINY,
    "method=ot",  # random init: no BC checkpoint needed
    "obs_type=features",
    "discount_schedule=ads",
    "discount_schedule.update_every_episodes=1",
    "discount_schedule.window_episodes=2",
    # a low bar: a random agent's episodes score ~3-4 of the first 12 steps, so the progress
    # moves and the resume has a changing schedule (and its window of episodes) to restore
    "discount_schedule.threshold=0.3",
    "num_seed_frames=252",
    "num_train_frames=1260",
    "eval_every_frames=378",
    "save_every_frames=252",
]


def _rows(path):
    with open(path) as f:
        return [
            {k: v for k, v in r.items() if not k.startswith("time/")} for r in csv.DictReader(f)
        ]


def test_ads_needs_a_trajectory_matching_rewarder(tmp_path):
    from rot.training.trainer import Trainer

    with pytest.raises(ConfigError, match="trajectory-matching rewarder"):
        Trainer(_compose([*RUN, "rewarder=pwil"]), tmp_path / "run")


@pytest.mark.slow  # 26 s; an ADS run and its replay discount: test_successor_rewards.py
def test_ads_run_logs_its_discount_and_resumes_exactly(tmp_path, monkeypatch):
    from rot.training.trainer import Trainer

    ref = Trainer(_compose(RUN), tmp_path / "ref")
    ref.train()
    rows = _rows(tmp_path / "ref" / "train.csv")
    progress = [float(r["ads/progress"]) for r in rows]
    discount = [float(r["ads/discount"]) for r in rows]
    assert progress[0] >= int(0.2 * ref.discount.horizon)
    assert progress[-1] > progress[0]
    steps = zip(progress[:-1], progress[1:], strict=True)
    assert all(b >= a for a, b in steps)  # progress never goes back
    for p, d in zip(progress, discount, strict=True):
        assert d == pytest.approx(0.2 ** (1 / p))
    assert ref.replay.gamma == pytest.approx(ref.discount.value)
    assert "ads/match_score" in rows[0] and "ads/ref_score" in rows[0]

    run = Trainer(_compose(RUN), tmp_path / "run")
    saves, real_save, real_end = [], run.save, run._end_episode

    def save():
        saves.append(run.frame)
        return real_save()

    def end_episode(episode):
        real_end(episode)
        if len(saves) >= 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(run, "save", save)
    monkeypatch.setattr(run, "_end_episode", end_episode)
    with pytest.raises(KeyboardInterrupt):
        run.train()
    resumed = Trainer(
        _compose(RUN), tmp_path / "run", resume_from=tmp_path / "run/checkpoints/last"
    )
    assert resumed.replay.gamma == resumed.discount.value
    assert math.isclose(resumed.discount.value, 0.2 ** (1 / resumed.discount.progress))
    resumed.train()
    assert _rows(tmp_path / "run" / "train.csv") == rows
    assert _rows(tmp_path / "run" / "eval.csv") == _rows(tmp_path / "ref" / "eval.csv")
