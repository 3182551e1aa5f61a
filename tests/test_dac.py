"""DAC rewarder: loss and gradient penalty by hand, reward = logit, rescoring at sample time."""

import math

import numpy as np
import pytest
import torch
from test_replay import batch_at
from torch import nn

from rot.data.episode import Episode
from rot.data.replay import ReplayBuffer
from rot.obs_spec import ObsSpec
from rot.rewarders import RewarderContext
from rot.rewarders.dac import (
    DACRewarder,
    Discriminator,
    dac_reward,
    discriminator_loss,
    gradient_penalty,
)


def _softplus(x):
    return math.log1p(math.exp(x))


def test_discriminator_loss_by_hand():
    expert = torch.tensor([[0.0], [2.0]])
    policy = torch.tensor([[1.0], [-1.0], [0.5]])
    # -log sigmoid(l) = softplus(-l); -log(1 - sigmoid(l)) = softplus(l)
    want = (_softplus(-0.0) + _softplus(-2.0)) / 2 + (
        _softplus(1.0) + _softplus(-1.0) + _softplus(0.5)
    ) / 3
    assert discriminator_loss(expert, policy).item() == pytest.approx(want, rel=1e-6)


class Linear(nn.Module):
    def __init__(self, w):
        super().__init__()
        self.w = nn.Parameter(torch.tensor(w))

    def forward(self, x):
        return x @ self.w.unsqueeze(1)


class HalfSquare(nn.Module):
    def forward(self, x):  # D(x) = |x|^2 / 2, grad = x
        return 0.5 * (x**2).sum(-1, keepdim=True)


def test_gradient_penalty_by_hand():
    xe = torch.tensor([[1.0, 2.0], [0.0, 0.0]])
    xp = torch.tensor([[3.0, 0.0], [0.0, 4.0]])
    mix = torch.tensor([[0.25], [0.5]])
    # interpolates: [0.25*1+0.75*3, 0.25*2] = [2.5, 0.5]; [0, 2]
    norms = [math.hypot(2.5, 0.5), 2.0]
    want = sum((n - 1) ** 2 for n in norms) / 2
    assert gradient_penalty(HalfSquare(), xe, xp, mix).item() == pytest.approx(want, rel=1e-6)

    # A linear D has gradient w everywhere: GP = (|w| - 1)^2, d/dw = 2 (|w| - 1) w / |w|.
    disc = Linear([3.0, 4.0])
    gp = gradient_penalty(disc, xe, xp, mix)
    assert gp.item() == pytest.approx((5.0 - 1.0) ** 2)
    gp.backward()
    np.testing.assert_allclose(disc.w.grad.numpy(), [2 * 4 * 3 / 5, 2 * 4 * 4 / 5], rtol=1e-6)


def test_reward_is_log_d_minus_log_one_minus_d():
    logits = torch.tensor([-3.0, -0.2, 0.0, 1.5, 4.0])
    d = torch.sigmoid(logits.double())
    torch.testing.assert_close(dac_reward(logits).double(), d.log() - (1 - d).log())


def test_actions_join_after_the_trunk():
    disc = Discriminator(feature_dim=5, action_dim=3, hidden_dim=8, use_actions=True)
    x = disc.inputs(torch.zeros(4, 5), torch.ones(4, 3))
    assert x.shape == (4, 8) and disc.net[0].in_features == 8
    assert torch.equal(x[:, 5:], torch.ones(4, 3))
    no_a = Discriminator(feature_dim=5, action_dim=3, hidden_dim=8, use_actions=False)
    assert no_a.inputs(torch.zeros(4, 5), torch.ones(4, 3)).shape == (4, 5)


def _fp(dim=3, feat=4):
    torch.manual_seed(0)
    return nn.Sequential(nn.Linear(dim, feat), nn.Tanh())


def _rewarder(fp, **kw):
    demo_obs = np.zeros((1, 6, 3), np.float32)
    return DACRewarder(
        RewarderContext(demo_obs, fp, ObsSpec.features(3), "cpu", action_dim=2), hidden_dim=32, **kw
    )


def test_discriminator_separates_and_never_trains_the_agent_encoder():
    fp = _fp()
    before = [p.detach().clone() for p in fp.parameters()]
    rw = _rewarder(fp, lr=1e-3, use_actions=True)
    gen = torch.Generator().manual_seed(0)
    expert_obs = torch.randn(64, 3, generator=gen) + 2.0
    policy_obs = torch.randn(64, 3, generator=gen) - 2.0
    actions = torch.zeros(64, 2)
    first = rw.update(policy_obs, actions, expert_obs, actions)
    for _ in range(300):
        last = rw.update(policy_obs, actions, expert_obs, actions)
    assert last["dac/loss"] < first["dac/loss"] and last["dac/accuracy"] > 0.95
    assert last["dac/expert_logit"] > 0 > last["dac/policy_logit"]
    r_e = rw.transition_rewards(expert_obs, actions, expert_obs)
    r_p = rw.transition_rewards(policy_obs, actions, policy_obs)
    assert r_e.shape == (64,) and r_e.mean() > r_p.mean()
    assert not r_e.requires_grad  # rewards build no graph through the encoder
    for p, q in zip(fp.parameters(), before, strict=True):  # online encoder: untouched, no grad
        assert torch.equal(p, q) and p.grad is None
    assert all(not p.requires_grad and p.grad is None for p in rw.target.parameters())


def _episode(obs, actions):
    t = len(actions)
    return Episode(
        features=obs,
        pixels=None,
        actions=actions,
        env_rewards=np.zeros(t, np.float32),
        successes=np.zeros(t, bool),
    )


def test_batch_rewards_are_rescored_with_the_current_discriminator():
    rng = np.random.default_rng(0)
    fp = _fp()
    rw = _rewarder(fp, lr=1e-2)
    rb = ReplayBuffer(100, ObsSpec.features(3), 2, nstep=3, discount=0.9, seed=1)
    episodes = []
    for t in (7, 5):
        ep = _episode(rng.normal(size=(t + 1, 3)).astype(np.float32), rng.normal(size=(t, 2)))
        ep.actions = ep.actions.astype(np.float32)
        rw.relabel(ep, fp, frames=2 * t)
        episodes.append(ep)
        rb.add_episode(ep)
    stored = np.concatenate([episodes[0].rewards, [0.0], episodes[1].rewards, [0.0]])

    def by_hand(idx):
        """n-step return of slot k from the discriminator's rewards of the slots' o_{t+1}."""
        obs = np.concatenate([e.features for e in episodes])
        act = np.concatenate([np.concatenate([e.actions, np.zeros((1, 2))]) for e in episodes])
        nxt = np.roll(obs, -1, axis=0)  # o_{t+1} of slot t (an episode's last slot: unused)
        r = rw.transition_rewards(
            torch.tensor(obs), torch.tensor(act, dtype=torch.float32), torch.tensor(nxt)
        )
        remaining = np.concatenate([len(e) - np.arange(len(e) + 1) for e in episodes])
        return np.array(
            [sum(0.9**i * float(r[k + i]) for i in range(min(3, remaining[k]))) for k in idx]
        )

    def sample(seed):
        rb.rng = np.random.default_rng(seed)
        idx = rb.sample_indices(32)
        rb.rng = np.random.default_rng(seed)
        return idx, rb.sample(32, rw.transition_rewards)

    idx, batch = sample(5)
    np.testing.assert_allclose(batch.reward[:, 0].numpy(), by_hand(idx), rtol=1e-5, atol=1e-6)
    stored_ret, _, _ = batch_at(rb, idx)  # what the episode-end rewards give: the same now
    np.testing.assert_allclose(batch.reward[:, 0].numpy(), stored_ret, rtol=1e-5, atol=1e-6)
    assert np.array_equal(rb.reward[: len(stored)], stored.astype(np.float32))

    expert = torch.ones(16, 3)
    for _ in range(20):  # the discriminator moves on ...
        rw.update(batch.obs, batch.action, expert, torch.zeros(16, 2))
    idx2, batch2 = sample(5)
    assert np.array_equal(idx, idx2)
    # ... and the same transitions are rescored with it, not read from the frozen replay rewards
    np.testing.assert_allclose(batch2.reward[:, 0].numpy(), by_hand(idx), rtol=1e-5, atol=1e-6)
    assert np.abs(batch2.reward[:, 0].numpy() - stored_ret).max() > 1e-3
    np.testing.assert_array_equal(batch2.discount.numpy(), batch.discount.numpy())


def test_state_dict_round_trip():
    fp = _fp()
    rw = _rewarder(fp, lr=1e-2)
    obs, act = torch.randn(8, 3), torch.zeros(8, 2)
    rw.update(obs, act, obs + 1, act)
    rw.count_frames(30000, fp)
    other = _rewarder(_fp(), lr=1e-2)
    other.load_state_dict(rw.state_dict())
    torch.testing.assert_close(
        other.transition_rewards(obs, act, obs), rw.transition_rewards(obs, act, obs)
    )
    assert other.num_refreshes == 1 and other.opt.state_dict()["state"]


def test_state_only_reward_scores_the_next_observation_like_ot():
    fp = _fp()
    rw = _rewarder(fp, lr=1e-2)
    obs, nxt, act = torch.randn(8, 3), torch.randn(8, 3), torch.randn(8, 2)
    r = rw.transition_rewards(obs, act, nxt)
    torch.testing.assert_close(r, rw.transition_rewards(torch.zeros(8, 3), act, nxt))
    torch.testing.assert_close(r, rw.scale * rw.disc(rw.encode(nxt)).squeeze(-1))
    with_actions = _rewarder(fp, lr=1e-2, use_actions=True)  # DAC's (o_t, a_t)
    r2 = with_actions.transition_rewards(obs, act, nxt)
    torch.testing.assert_close(r2, with_actions.transition_rewards(obs, act, torch.zeros(8, 3)))
