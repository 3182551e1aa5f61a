"""The OT rewards after ROT as settings of the same rewarder (issue 14): TemporalOT's mask and
context cost, PWIL's greedy coupling, OTR's exponential squash and top-k demos. Each against a
hand computation or an independent reference (POT, PWIL's own float algorithm)."""

import math
from pathlib import Path

import numpy as np
import ot as pot
import pytest
import torch
from hydra import compose, initialize_config_dir
from tiny import SMALL_PIXELS, TINY, feature_episode

from rot import ot
from rot.errors import ConfigError
from rot.obs_spec import ObsSpec
from rot.ot.cpu_sinkhorn import sinkhorn_cpu
from rot.rewarders import OTRewarder, PWILRewarder, RewarderContext
from rot.rewarders.pwil import pwil_rewards, standardizer

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")


def _traj(t, phase, dim=3):
    s = np.linspace(0, 1, t + 1, dtype=np.float32)
    cols = [np.cos(3 * s + phase), np.sin(3 * s + phase), s + 1]
    cols += [np.cos((k + 2) * s + phase) for k in range(dim - 3)]
    return np.stack(cols, -1)


def _identity():
    return torch.nn.Identity()


# ---- TemporalOT: context cost and temporal mask ---------------------------------------------


def test_context_cost_by_hand():
    c = torch.arange(9.0).view(3, 3)  # c_ij = 3i + j
    # w=2: (c[i,j] + c[min(i+1,2), min(j+1,2)]) / 2
    expected = torch.tensor([[2.0, 3.0, 3.5], [5.0, 6.0, 6.5], [6.5, 7.5, 8.0]])
    torch.testing.assert_close(ot.context_cost(c, 2), expected)
    assert ot.context_cost(c, 1) is c
    batched = torch.stack([c, 2 * c])
    torch.testing.assert_close(ot.context_cost(batched, 2), torch.stack([expected, 2 * expected]))
    with pytest.raises(ValueError, match="window"):
        ot.context_cost(c, 0)


def test_band_mask_by_hand_and_empty_rows_refused():
    square = ot.band_mask(4, 4, 1).int()
    assert square.tolist() == [[1, 1, 0, 0], [1, 1, 1, 0], [0, 1, 1, 1], [0, 0, 1, 1]]
    # 3 agent steps against 5 demo steps: row i is centred on demo step 2i
    wide = ot.band_mask(3, 5, 1).int()
    assert wide.tolist() == [[1, 1, 0, 0, 0], [0, 1, 1, 1, 0], [0, 0, 0, 1, 1]]
    assert ot.band_mask(5, 5, 0).int().tolist() == torch.eye(5, dtype=torch.int).tolist()
    with pytest.raises(ValueError, match="empty"):
        ot.band_mask(3, 7, 0.5)  # demo steps 1 and 5 are 1 from every row's centre


@pytest.mark.filterwarnings("ignore:Sinkhorn did not converge")  # POT, at 100 iterations as ours
@pytest.mark.parametrize("shape", [(30, 30), (25, 31)])
def test_masked_sinkhorn_matches_pot_with_the_masked_cost(shape):
    n, m = shape
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(n, 6)), rng.normal(size=(m, 6))
    cost = ot.cosine_cost(torch.tensor(x), torch.tensor(y))
    mask = ot.band_mask(n, m, 3)
    masked = cost.masked_fill(~mask, math.inf)
    a, b = np.full(n, 1 / n), np.full(m, 1 / m)
    ref = pot.sinkhorn(
        a, b, masked.numpy(), 0.01, method="sinkhorn_log", numItermax=100, stopThr=0.0
    )
    for plan in (ot.sinkhorn(masked, 0.01, 100), sinkhorn_cpu(masked, 0.01, 100)):
        assert torch.all(plan[~mask] == 0)  # excluded exactly, not merely small
        np.testing.assert_allclose(plan.numpy(), ref, atol=1e-12, rtol=1e-8)
    rewards = ot.sinkhorn_rewards(cost, 0.01, 100, mask=mask)
    np.testing.assert_allclose(rewards.numpy(), -(ref * cost.numpy()).sum(-1), rtol=1e-8)
    unmasked = ot.sinkhorn_rewards(cost, 0.01, 100)
    assert not torch.allclose(rewards, unmasked)


@pytest.mark.filterwarnings("ignore:Sinkhorn did not converge")
def test_rewarder_with_mask_and_context_equals_the_pieces():
    demos = np.stack([_traj(20, 0.0), _traj(20, 0.7)])
    fp = _identity()
    rw = OTRewarder(
        RewarderContext(demos, fp, ObsSpec.features(3), "cpu"),
        scale_rule="fixed",
        mask_k=4,
        context_window=3,
        precision="float64",
    )
    obs = _traj(20, 0.1)
    ep = feature_episode(obs)
    metrics = rw.relabel(ep, fp, frames=21)
    by_demo = []  # the pieces, for each demo: context cost, band mask, POT's plan, its rewards
    for demo in demos:
        cost = ot.context_cost(
            ot.cosine_cost(torch.tensor(obs).double(), torch.tensor(demo).double()), 3
        )
        masked = cost.masked_fill(~ot.band_mask(21, 21, 4), math.inf).numpy()
        plan = pot.sinkhorn(
            np.full(21, 1 / 21),
            np.full(21, 1 / 21),
            masked,
            0.01,
            method="sinkhorn_log",
            numItermax=100,
            stopThr=0.0,
        )
        by_demo.append(-(plan * cost.numpy()).sum(-1)[1:])
    best = int(np.argmax([r.sum() for r in by_demo]))  # the closest demo, chosen by hand
    assert best == 0 and int(metrics["ot/demo"]) == best  # phase 0.1 is nearer 0.0 than 0.7
    expected = by_demo[best]
    np.testing.assert_allclose(ep.rewards, expected, rtol=1e-5, atol=1e-7)
    with pytest.raises(ConfigError, match="mask_k"):
        OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), mask_k=-1)
    with pytest.raises(ConfigError, match="context_window"):
        OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), context_window=0)


def test_a_mask_that_leaves_a_row_empty_is_a_config_error():
    demos = np.stack([_traj(40, 0.0)])
    rw = OTRewarder(RewarderContext(demos, _identity(), ObsSpec.features(3), "cpu"), mask_k=0.5)
    with pytest.raises(ConfigError, match="mask_k"):
        rw.relabel(feature_episode(_traj(10, 0.1)), _identity(), frames=11)


# ---- PWIL -------------------------------------------------------------------------------------


def test_pwil_three_steps_by_hand():
    """Expert atoms 0 and 10 (weight 1/2 each), agent 1, 2, 9 (weight 1/3 each), d = 1.
    Step 1 takes 1/3 of atom 0 (cost 1/3 * 1); step 2 the last 1/6 of atom 0 and 1/6 of atom 10
    (2/6 + 8/6 = 5/3); step 3 1/3 of atom 10 (1/3 * 1). sigma = beta * T / sqrt(d) = 15."""
    agent = torch.tensor([[1.0], [2.0], [9.0]], dtype=torch.float64)
    expert = torch.tensor([[0.0], [10.0]], dtype=torch.float64)
    costs = ot.greedy_coupling_costs(agent, expert)
    torch.testing.assert_close(costs, torch.tensor([1 / 3, 5 / 3, 1 / 3], dtype=torch.float64))
    rewards = pwil_rewards(agent, expert, alpha=5.0, beta=5.0)
    expected = 5 * torch.exp(-15 * torch.tensor([1 / 3, 5 / 3, 1 / 3], dtype=torch.float64))
    torch.testing.assert_close(rewards, expected)


def _pwil_reference(agent, expert):
    """PWIL's own loop (google-research/pwil rewarder.py, compute_reward), floats as theirs but
    without their 1e-6 guard: the costs it returns per step."""
    atoms, weights = expert.copy(), np.full(len(expert), 1.0 / len(expert))
    out = []
    for a in agent:
        cost, weight = 0.0, 1.0 / len(agent)
        norms = np.linalg.norm(atoms - a, axis=1)
        while weight > 1e-15:
            j = norms.argmin()
            if weight >= weights[j]:
                weight -= weights[j]
                cost += weights[j] * norms[j]
                atoms, weights, norms = (np.delete(v, j, 0) for v in (atoms, weights, norms))
            else:
                cost += weight * norms[j]
                weights[j] -= weight
                weight = 0.0
        out.append(cost)
    return np.array(out)


@pytest.mark.parametrize("t,m", [(50, 50), (40, 70), (70, 40)])
def test_greedy_coupling_matches_pwils_loop(t, m):
    rng = np.random.default_rng(t + m)
    agent, expert = rng.normal(size=(t, 5)), rng.normal(size=(m, 5))
    ours = ot.greedy_coupling_costs(torch.tensor(agent), torch.tensor(expert)).numpy()
    np.testing.assert_allclose(ours, _pwil_reference(agent, expert), rtol=1e-9, atol=1e-12)
    # every expert atom's mass is used exactly once: the costs of a coupling of total mass 1
    dist = np.linalg.norm(agent[:, None] - expert[None], axis=-1)
    assert ours.sum() <= dist.max() and ours.sum() >= dist.min()


def test_standardizer_is_sklearns_and_keeps_flat_dimensions():
    atoms = torch.tensor([[1.0, 5.0], [3.0, 5.0], [5.0, 5.0]], dtype=torch.float64)
    mean, scale = standardizer(atoms)
    torch.testing.assert_close(mean, torch.tensor([3.0, 5.0], dtype=torch.float64))
    # population std of 1, 3, 5 is sqrt(8/3); a flat dimension keeps scale 1
    torch.testing.assert_close(scale, torch.tensor([math.sqrt(8 / 3), 1.0], dtype=torch.float64))


def test_pwil_rewarder_scores_standardised_features_of_all_demos():
    demos = np.stack([_traj(20, 0.0), _traj(20, 0.9)])
    fp = _identity()
    rw = PWILRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"))
    obs = _traj(20, 0.1)
    ep = feature_episode(obs)
    metrics = rw.relabel(ep, fp, frames=21)
    pooled = torch.tensor(demos[:, 1:].reshape(-1, 3)).double()
    mean, scale = standardizer(pooled)
    agent = (torch.tensor(obs[1:]).double() - mean) / scale
    expected = pwil_rewards(agent, (pooled - mean) / scale, 5.0, 5.0).float().numpy()
    np.testing.assert_allclose(ep.rewards, expected, rtol=1e-6)
    assert ep.rewards.shape == (20,) and np.all((ep.rewards > 0) & (ep.rewards <= 5))
    assert metrics["pwil/return"] == pytest.approx(float(ep.rewards.sum()), rel=1e-6)
    assert rw.replay_scale == 1.0
    # against one demo, the demo itself earns the most (alpha at every step), then a near copy
    one = PWILRewarder(RewarderContext(demos[:1], fp, ObsSpec.features(3), "cpu"))
    returns = []
    for phase in (0.0, 0.1, 2.5):
        episode = feature_episode(_traj(20, phase))
        one.relabel(episode, fp, frames=21)
        returns.append(float(episode.rewards.sum()))
    assert returns[0] == pytest.approx(5.0 * 20, rel=1e-6) and returns[0] > returns[1] > returns[2]


# ---- OTR: exponential squash and top-k demos -------------------------------------------------


def test_exp_squash_by_hand_and_replaces_the_scale():
    demos = np.stack([_traj(20, 0.0), _traj(20, 0.8)])
    fp = _identity()
    plain = OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), scale_rule="fixed")
    squashed = OTRewarder(
        RewarderContext(demos, fp, ObsSpec.features(3), "cpu"),
        squash="exp",
        squash_alpha=2.0,
        squash_beta=3.0,
    )
    obs = torch.tensor(_traj(20, 0.2))
    raw = plain.rewards(obs)  # (N, 21)
    # 2 * exp(3 * n / d * r), n = 21 atoms, d = 3
    torch.testing.assert_close(squashed.squash(raw, 3), 2.0 * torch.exp(3.0 * 21 / 3 * raw))
    ep = feature_episode(_traj(20, 0.2))
    metrics = squashed.relabel(ep, fp, frames=21)
    by_demo = (2.0 * torch.exp(3.0 * 21 / 3 * raw[:, 1:])).numpy()  # (N, T), squashed by hand
    best = int(np.argmax(by_demo.sum(1)))  # OTR ranks the demos by their squashed rewards
    assert best == 0 and int(metrics["ot/demo"]) == best  # phase 0.2 is nearer 0.0 than 0.8
    expected = by_demo[best]
    np.testing.assert_allclose(ep.rewards, expected, rtol=1e-6)
    assert squashed.replay_scale == 1.0 and metrics["ot/scale"] == 1.0
    with pytest.raises(ConfigError, match="squash"):
        OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), squash="tanh")
    # the step-aligned reward is a whole step's cost already: no n in the slope
    from rot.rewarders import StepwiseRewarder

    step = StepwiseRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), squash="exp")
    raw_step = StepwiseRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu")).rewards(obs)
    ep = feature_episode(_traj(20, 0.2))
    metrics = step.relabel(ep, fp, frames=21)
    expected = 5.0 * torch.exp(5.0 / 3 * raw_step[int(metrics["ot/demo"]), 1:])
    np.testing.assert_allclose(ep.rewards, expected.numpy(), rtol=1e-6)


def test_top_k_is_the_mean_over_the_k_closest_demos():
    demos = np.stack([_traj(20, 1.5), _traj(20, 0.0), _traj(20, 0.3), _traj(20, -2.0)])
    fp = _identity()
    rw = OTRewarder(
        RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), scale_rule="fixed", top_k=2
    )
    obs = _traj(20, 0.1)
    per_demo = rw.rewards(torch.tensor(obs))
    ep = feature_episode(obs)
    metrics = rw.relabel(ep, fp, frames=21)
    assert metrics["ot/demo"] == 1.0  # the closest
    np.testing.assert_allclose(ep.rewards, per_demo[[1, 2], 1:].mean(0).numpy(), rtol=1e-6)
    with pytest.raises(ConfigError, match="top_k"):
        OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"), top_k=5)


def test_defaults_are_rots_rewards_bit_for_bit():
    demos = np.stack([_traj(20, 0.0), _traj(20, 0.6)])
    fp = _identity()
    base = OTRewarder(RewarderContext(demos, fp, ObsSpec.features(3), "cpu"))
    same = OTRewarder(
        RewarderContext(demos, fp, ObsSpec.features(3), "cpu"),
        mask_k=None,
        context_window=1,
        top_k=1,
        squash=None,
    )
    a, b = feature_episode(_traj(20, 0.1)), feature_episode(_traj(20, 0.1))
    base.relabel(a, fp, frames=21)
    same.relabel(b, fp, frames=21)
    assert np.array_equal(a.rewards, b.rewards) and base.scale == same.scale


# ---- configs and runs -------------------------------------------------------------------------


def _compose(name, overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose(name, list(overrides))


def test_presets_set_the_papers_constants():
    t = _compose("train_rot", ["rewarder=temporal_ot"]).rewarder
    assert (t.mask_k, t.context_window, t.epsilon, t.cost) == (10, 3, 0.01, "cosine")
    for preset, key in (("temporal_mask", "mask_k"), ("context_cost", "context_window")):
        alone = _compose("train_rot", ["method=rot", f"rewarder={preset}"]).rewarder
        assert (alone.mask_k, alone.context_window) == {
            "mask_k": (10, 1),
            "context_window": (None, 3),
        }[key]
    o = _compose("train_rot", ["rewarder=otr"]).rewarder
    assert (o.squash, o.squash_alpha, o.squash_beta, o.squash_per_dim) == ("exp", 5.0, 5.0, True)
    p = _compose("train_rot", ["rewarder=pwil"]).rewarder
    assert p._target_.endswith("PWILRewarder") and (p.alpha, p.beta, p.standardize) == (5, 5, True)
    d = _compose("train_rot", []).rewarder
    assert (d.mask_k, d.context_window, d.top_k, d.squash) == (None, 1, 1, None)


@pytest.fixture(scope="module")
def bc_weights(tmp_path_factory):
    from rot.training.bc import pretrain_bc

    root = tmp_path_factory.mktemp("bc")
    for obs_type in ("features", "pixels"):
        cfg = _compose(
            "pretrain_bc",
            [
                *TINY,
                *(SMALL_PIXELS if obs_type == "pixels" else ["obs_type=features"]),
                "bc_steps=5",
                "eval_every_steps=5",
                f"weights_dir={root}",
            ],
        )
        pretrain_bc(cfg, root / f"run_{obs_type}")
    return root


@pytest.mark.parametrize(
    "obs_type,overrides",
    [
        ("features", ["rewarder=temporal_ot"]),
        ("features", ["rewarder=temporal_ot", "regularizer=none"]),
        ("features", ["rewarder=pwil"]),
        ("features", ["rewarder=pwil", "regularizer=none"]),
        ("features", ["rewarder=otr", "rewarder.mask_k=10"]),
        # one pixel run for TemporalOT's squash and ADS together (a pixel run is ~20 s)
        ("pixels", ["rewarder=temporal_ot", "rewarder.squash=exp", "discount_schedule=ads"]),
        pytest.param("pixels", ["rewarder=pwil"], marks=pytest.mark.slow),  # 24 s
        ("features", ["discount_schedule=ads"]),
        ("features", ["discount_schedule=ads", "regularizer=none"]),
    ],
)
def test_successor_rewards_train_end_to_end(obs_type, overrides, bc_weights, tmp_path):
    from rot.training.trainer import Trainer

    cfg = _compose(
        "train_rot",
        [
            *TINY,
            "method=rot",
            *(SMALL_PIXELS if obs_type == "pixels" else ["obs_type=features"]),
            *overrides,
            "num_seed_frames=252",
            "num_train_frames=504",
            "eval_every_frames=504",
            "save_every_frames=504",
            f"weights_dir={bc_weights}",
        ],
    )
    trainer = Trainer(cfg, tmp_path / "run")
    metrics = trainer.train()
    assert math.isfinite(metrics["eval/episode_reward"])
    header = (tmp_path / "run" / "train.csv").read_text().splitlines()[0].split(",")
    pwil = cfg.rewarder._target_.endswith("PWILRewarder")
    assert ("pwil/return" in header) is pwil and ("ot/return" in header) is not pwil
    assert ("bc/lambda" in header) is (cfg.regularizer._target_.endswith("QFilter"))
    ads = cfg.discount_schedule._target_.endswith("ProgressDiscount")
    assert ("ads/discount" in header) is ads
    if ads:  # the replay's n-step returns use the schedule's discount
        assert trainer.replay.gamma == trainer.discount.value < cfg.discount
    # the replay holds the rewarder's rewards: finite, and PWIL's within (0, alpha]
    replay = trainer.replay
    rewards = replay.reward[: replay.size][replay.valid[: replay.size]]
    assert len(rewards) > 0
    assert np.isfinite(rewards).all()
    if pwil or cfg.rewarder.get("squash"):
        assert (rewards > 0).all() and (rewards <= 5.0).all()
