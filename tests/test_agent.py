"""Agent contract: shapes, update metrics, gradient isolation, frozen BC copy, save/load."""

import copy

import numpy as np
import pytest
import torch
from tiny import assert_same_state, random_batch, random_expert, tiny_agent

from rot.agents import ExpertBatch
from rot.agents.regularizers import FixedWeight, LinearSchedule, NoRegularizer, QFilter
from rot.errors import ConfigError

_agent, _batch, _expert = tiny_agent, random_batch, random_expert


@pytest.mark.parametrize("obs_type", ["features", "pixels"])
def test_update_contract_and_frozen_bc(obs_type):
    agent = _agent(obs_type)
    agent.load_bc(
        copy.deepcopy({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    )
    assert all(not p.requires_grad for p in agent.bc_actor.parameters())
    assert all(not p.requires_grad for p in agent.bc_encoder.parameters())
    frozen = copy.deepcopy(agent.bc_actor.state_dict())
    before = {k: v.clone() for k, v in agent.actor.state_dict().items()}
    critic_before = {k: v.clone() for k, v in agent.critic.state_dict().items()}
    target_before = {k: v.clone() for k, v in agent.critic_target.state_dict().items()}
    for step in range(3):
        metrics = agent.update(_batch(agent), _expert(agent), step)
    for key in ("train/critic_loss", "train/actor_loss", "bc/lambda", "bc/loss", "train/actor_q"):
        assert key in metrics and isinstance(metrics[key], float) and np.isfinite(metrics[key])
    assert 0.0 <= metrics["bc/lambda"] <= 1.0
    assert any(not torch.equal(before[k], v) for k, v in agent.actor.state_dict().items())
    assert any(not torch.equal(critic_before[k], v) for k, v in agent.critic.state_dict().items())
    assert any(
        not torch.equal(target_before[k], v) for k, v in agent.critic_target.state_dict().items()
    )
    for k, v in agent.bc_actor.state_dict().items():
        assert torch.equal(frozen[k], v)
    # the critic is trainable again after the actor step
    assert all(p.requires_grad for p in agent.critic.parameters())


@pytest.mark.parametrize("obs_type", ["features", "pixels"])
def test_critic_warmup_update_moves_only_the_critic(obs_type):
    """The warm-up keeps the policy: on pixels the encoder (the actor's input) stays put too."""
    agent = _agent(obs_type, regularizer=LinearSchedule())
    actor = copy.deepcopy(agent.actor.state_dict())
    encoder = copy.deepcopy(agent.encoder.state_dict())
    critic = copy.deepcopy(agent.critic.state_dict())
    b = _batch(agent)
    obs = b.obs[0].numpy()
    before = agent.act(obs, 0, eval_mode=True)
    metrics = agent.update(b, None, 0, update_actor=False)
    assert "train/critic_loss" in metrics and "train/actor_loss" not in metrics
    assert "bc/lambda" not in metrics
    assert all(torch.equal(actor[k], v) for k, v in agent.actor.state_dict().items())
    assert all(torch.equal(encoder[k], v) for k, v in agent.encoder.state_dict().items())
    assert any(not torch.equal(critic[k], v) for k, v in agent.critic.state_dict().items())
    np.testing.assert_array_equal(agent.act(obs, 0, eval_mode=True), before)
    # after the warm-up, a full update trains the encoder again (pixels)
    agent.update(b, _expert(agent), 1)
    moved = any(not torch.equal(encoder[k], v) for k, v in agent.encoder.state_dict().items())
    assert moved is (obs_type == "pixels")


def test_actor_loss_leaves_critic_without_gradients():
    agent = _agent()
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    b = _batch(agent)
    for p in agent.critic.parameters():
        p.grad = None
    agent.update_actor(agent.encoder(b.obs), b.obs, _expert(agent), step=0)
    assert all(p.grad is None for p in agent.critic.parameters())
    assert any(p.grad is not None for p in agent.actor.parameters())
    assert all(p.grad is None for p in agent.bc_actor.parameters())


def test_pixel_critic_step_trains_encoder_actor_step_does_not():
    agent = _agent("pixels")
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    b = _batch(agent)
    enc_before = {k: v.clone() for k, v in agent.encoder.state_dict().items()}
    h = agent.encoder(agent.aug(b.obs.float()))
    agent.update_actor(h.detach(), b.obs.float(), _expert(agent), step=0)
    assert all(torch.equal(enc_before[k], v) for k, v in agent.encoder.state_dict().items())
    agent.update(b, _expert(agent), step=0)
    assert any(not torch.equal(enc_before[k], v) for k, v in agent.encoder.state_dict().items())


def test_qfilter_lambda_on_constructed_critic():
    """A critic that prefers the BC action on exactly half the states gives lambda = 0.5."""
    agent = _agent(regularizer=QFilter())
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})

    class Critic(torch.nn.Module):
        def forward(self, h, a):  # Q = +a0 on states with h0 > 0, -a0 elsewhere
            q = torch.where(h[:, :1] > 0, a[:, :1], -a[:, :1])
            return q, q

    h = torch.cat([torch.ones(8, 6), -torch.ones(8, 6)])
    q_pi = torch.zeros(16, 1)
    # BC action a0 = tanh(...) fixed by the frozen actor; make it positive by construction
    with torch.no_grad():
        agent.bc_actor.policy[-1].weight.zero_()
        agent.bc_actor.policy[-1].bias.fill_(1.0)
    q_bc = torch.min(*Critic()(h, agent._bc_policy_action(h)))
    assert float(agent.regularizer.weight(q_pi, q_bc, 0)) == pytest.approx(0.5)
    # through the actor step: Q(pi) - Q(pi_BC) is +-(a0 - a0_BC) on the two halves: mean ~0
    agent.critic = Critic()
    m = agent.update_actor(h, h, _expert(agent), step=0)
    assert "bc/q_gap" in m and 0.0 <= float(m["bc/lambda"]) <= 1.0


@pytest.mark.parametrize("actor_bias,lam", [(-2.0, 1.0), (2.0, 0.0)])
def test_qfilter_lambda_through_the_actor_step(actor_bias, lam):
    """Q = a0 on every state, the frozen BC policy's a0 = tanh(0) = 0 and the actor's
    a0 = tanh(+-2) = +-0.96 (noise clipped at 0.3 cannot cross 0): the actor step compares the
    actor's sampled action with the BC policy's, so lambda is exactly 1 below BC and 0 above it,
    and bc/q_gap = mean Q(pi) - Q(pi_BC) has the actor's sign."""
    agent = _agent(regularizer=QFilter())
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})

    class Critic(torch.nn.Module):
        def forward(self, h, a):
            return a[:, :1], a[:, :1]

    with torch.no_grad():
        agent.bc_actor.policy[-1].weight.zero_()
        agent.bc_actor.policy[-1].bias.zero_()
        agent.actor.policy[-1].weight.zero_()
        agent.actor.policy[-1].bias.fill_(actor_bias)
    agent.critic = Critic()
    h = torch.randn(16, 6)
    m = agent.update_actor(h, h, _expert(agent), step=0)
    assert float(m["bc/lambda"]) == lam
    gap = float(m["bc/q_gap"])
    assert (gap < -0.6) if lam == 1.0 else (gap > 0.6)


def test_linear_schedule_counts_from_the_first_actor_update():
    agent = _agent(regularizer=LinearSchedule(schedule="linear(1.0,0.0,100)"))
    m = agent.update(_batch(agent), _expert(agent), step=50)  # first update: the clock's 0
    assert agent.first_actor_step == 50 and m["bc/lambda"] == pytest.approx(1.0)
    m = agent.update(_batch(agent), _expert(agent), step=75)
    assert m["bc/lambda"] == pytest.approx(0.75)
    assert agent.regularizer.weight(None, None, agent._clock(1000)) == pytest.approx(0.0)
    restored = _agent(regularizer=LinearSchedule(schedule="linear(1.0,0.0,100)"))
    restored.load_state_dict(agent.state_dict())  # the clock survives resume
    assert restored.first_actor_step == 50
    # the 2022 code's clock: agent steps since step 0
    old = _agent(
        regularizer=LinearSchedule(schedule="linear(1.0,0.0,100)", schedule_clock="agent_step")
    )
    m = old.update(_batch(old), _expert(old), step=50)
    assert m["bc/lambda"] == pytest.approx(0.5)
    with pytest.raises(ConfigError, match="schedule_clock must be one of .*, got 'frames'"):
        LinearSchedule(schedule_clock="frames")


def test_bc_reference_without_initializing_from_it():
    agent = _agent()
    bc = _agent()  # another random init plays the BC checkpoint
    online = copy.deepcopy(agent.actor.state_dict())
    agent.load_bc({"encoder": bc.encoder.state_dict(), "actor": bc.actor.state_dict()}, init=False)
    for k, v in agent.actor.state_dict().items():
        assert torch.equal(online[k], v)  # the online actor keeps its own (random) init
    for k, v in agent.bc_actor.state_dict().items():
        assert torch.equal(bc.actor.state_dict()[k], v)
    assert all(not p.requires_grad for p in agent.bc_actor.parameters())
    metrics = agent.update(_batch(agent), _expert(agent), 0)
    assert 0.0 <= metrics["bc/lambda"] <= 1.0


def test_qfilter_without_bc_policy_is_an_error():
    agent = _agent()
    with pytest.raises(ValueError, match="load_bc"):
        agent.update(_batch(agent), _expert(agent), step=0)


def test_save_load_same_actions_and_shape_check():
    agent = _agent()
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    agent.update(_batch(agent), _expert(agent), 0)
    state = agent.state_dict()
    other = _agent()
    other.load_state_dict(copy.deepcopy(state))  # no tensor shared with agent's
    obs = np.random.randn(6).astype(np.float32)
    np.testing.assert_array_equal(agent.act(obs, 0, True), other.act(obs, 0, True))
    assert other.bc_actor is not None
    assert_same_state(other.state_dict(), state)  # critic, target, optimizers, BC copy: all
    assert {"critic", "critic_target", "actor_opt", "critic_opt"} <= set(state)
    with pytest.raises(ValueError, match="observation shape"):
        agent.act(np.zeros(5, np.float32), 0, True)


def test_act_exploration():
    agent = _agent(num_expl_steps=10, stddev_schedule=0.1)
    obs = np.zeros(6, np.float32)
    a = np.stack([agent.act(obs, 0, False) for _ in range(50)])
    assert a.shape == (50, 2) and np.abs(a).max() <= 1.0 and a.std() > 0.3  # uniform
    a = np.stack([agent.act(obs, 100, False) for _ in range(400)])
    noise = a - agent.act(obs, 100, True)  # std 0.1 around the mean, on each action dim
    np.testing.assert_allclose(noise.std(0), agent.settings.stddev_schedule, rtol=0.15)
    np.testing.assert_allclose(noise.mean(0), 0.0, atol=0.03)
    assert np.array_equal(agent.act(obs, 100, True), agent.act(obs, 100, True))


def test_bad_regularizer_settings():
    with pytest.raises(ConfigError, match="regularizer.loss must be one of"):
        QFilter(loss="nope")
    with pytest.raises(ConfigError, match="regularizer.schedule"):
        LinearSchedule(schedule="cosine(1)")
    with pytest.raises(ConfigError, match="regularizer.margin must be a number >= 0, got -0.1"):
        QFilter(margin=-0.1)


def test_no_regularizer_is_ddpg():
    agent = _agent(regularizer=NoRegularizer())
    assert not agent.needs_expert_batch and not agent.needs_reference_policy
    b = _batch(agent)
    m = agent.update_actor(b.obs, b.obs, None, step=0)
    assert "bc/lambda" not in m and m["train/actor_loss"] == pytest.approx(
        -float(m["train/actor_q"])
    )
    assert _agent().needs_expert_batch and _agent().needs_reference_policy
    fixed = _agent(regularizer=FixedWeight())
    assert fixed.needs_expert_batch and not fixed.needs_reference_policy


def test_bf16_encoder_keeps_float32_weights_and_features():
    torch.manual_seed(0)
    ref = _agent("pixels")
    agent = _agent("pixels", bf16_encoder=True)
    agent.encoder.load_state_dict(ref.encoder.state_dict())
    obs = _batch(agent).obs.float()
    h, h_ref = agent._encode(agent.encoder, obs), ref._encode(ref.encoder, obs)
    assert h.dtype == torch.float32
    # bf16 convolutions: ~3 significant digits of the same features
    assert ((h - h_ref).norm() / h_ref.norm()).item() < 2e-2
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    metrics = agent.update(_batch(agent), _expert(agent), step=100)
    assert all(np.isfinite(v) for v in metrics.values())
    for p in agent.encoder.parameters():
        assert p.dtype == torch.float32 and p.grad is not None and p.grad.dtype == torch.float32
    assert _agent("features", bf16_encoder=True).bf16_encoder is False  # pixels only


class _ZeroCritic(torch.nn.Module):
    """Q = 0 everywhere: the actor loss is its BC part alone."""

    def forward(self, h, a):
        q = (a * 0).sum(-1, keepdim=True)
        return q, q

    def parameters(self, recurse=True):
        return iter([])


def test_policy_reg_pulls_toward_the_bc_policy_on_replay_states():
    agent = _agent(regularizer=FixedWeight(alpha=1.0, policy_reg=2.0))
    other = _agent()  # a different BC policy, used only as the reference
    agent.load_bc({"encoder": other.encoder.state_dict(), "actor": other.actor.state_dict()}, False)
    agent.critic = _ZeroCritic()
    batch = _batch(agent, 64)
    with torch.no_grad():
        mu = agent.actor.mean(batch.obs)
        mu_bc = agent.bc_actor.mean(batch.obs)
    # by hand: the Gaussian NLL (sigma 0.1) of pi's mean against pi_BC's, 2 action dims
    const = 2 * (np.log(0.1) + 0.5 * np.log(2 * np.pi))
    expect = float(((mu - mu_bc) ** 2).sum(-1).mean() / (2 * 0.1**2)) + const
    metrics = agent.update_actor(batch.obs, batch.obs, _expert(agent), step=0)
    assert float(metrics["bc/policy_reg_loss"]) == pytest.approx(expect, rel=1e-5)
    total = float(metrics["bc/expert_loss"]) + 2.0 * float(metrics["bc/policy_reg_loss"])
    assert float(metrics["bc/loss"]) == pytest.approx(total, rel=1e-5)
    # with expert actions = pi_BC's, every step pulls pi toward pi_BC: the gap shrinks
    gap0 = float(((mu - mu_bc) ** 2).mean())
    for _ in range(100):
        expert = ExpertBatch(batch.obs, mu_bc)
        agent.update_actor(batch.obs, batch.obs, expert, step=0)
    with torch.no_grad():
        gap = float(((agent.actor.mean(batch.obs) - mu_bc) ** 2).mean())
    assert gap < 0.5 * gap0


def test_policy_reg_toward_replay_actions_needs_no_bc_policy():
    reg = FixedWeight(alpha=1.0, policy_reg=2.0, policy_reg_target="replay_action")
    agent = _agent(regularizer=reg)
    assert not agent.needs_reference_policy
    agent.critic = _ZeroCritic()
    batch = _batch(agent, 32)
    with torch.no_grad():  # stored actions the actor can reach: another policy's
        batch.action.copy_(_agent().actor.mean(batch.obs))
        mu = agent.actor.mean(batch.obs)
    const = 2 * (np.log(0.1) + 0.5 * np.log(2 * np.pi))
    expect = float(((mu - batch.action) ** 2).sum(-1).mean() / (2 * 0.1**2)) + const
    m = agent.update_actor(batch.obs, batch.obs, _expert(agent, 32), 0, batch.action)
    assert float(m["bc/policy_reg_loss"]) == pytest.approx(expect, rel=1e-5)
    gap0 = float(((mu - batch.action) ** 2).mean())
    for _ in range(100):  # expert = the replay actions too: every step pulls toward them
        agent.update_actor(
            batch.obs, batch.obs, ExpertBatch(batch.obs, batch.action), 0, batch.action
        )
    with torch.no_grad():
        gap = float(((agent.actor.mean(batch.obs) - batch.action) ** 2).mean())
    assert gap < 0.5 * gap0
    with pytest.raises(ValueError, match="needs the batch's actions"):
        agent.update_actor(batch.obs, batch.obs, _expert(agent, 32), 0)


def test_q_filter_margin_keeps_the_bc_term_on_small_q_gaps():
    q_pi, q_bc = torch.full((8, 1), 0.3), torch.zeros(8, 1)
    # Q(pi_BC) = 0, Q(pi) = 0.3: a gap below the margin keeps lambda at 1; the paper's 0
    assert float(QFilter(margin=0.5).weight(q_pi, q_bc, 0)) == 1.0
    assert float(QFilter().weight(q_pi, q_bc, 0)) == 0.0
    # a margin from the twin critics' disagreement: 2 * spread; spread 0.2 on half the states
    spread = torch.tensor([[0.2]] * 4 + [[0.1]] * 4)  # margins 0.4 (> 0.3 gap) and 0.2 (< 0.3)
    assert float(QFilter(spread=2.0).weight(q_pi, q_bc, 0, spread)) == 0.5
    # through update(): the spread is computed (and logged) only when the margin uses it
    for k, logged in ((1.0, True), (0.0, False)):
        a = _agent(regularizer=QFilter(spread=k))
        a.load_bc({"encoder": a.encoder.state_dict(), "actor": a.actor.state_dict()})
        assert ("bc/q_spread" in a.update(_batch(a), _expert(a), step=0)) is logged


def test_policy_reg_without_a_reference_policy_is_refused():
    agent = _agent(regularizer=FixedWeight(policy_reg=1.0))
    assert agent.needs_reference_policy
    with pytest.raises(ValueError, match="need the BC policy"):
        agent.update(_batch(agent), _expert(agent), step=0)
    with pytest.raises(ConfigError, match="regularizer.policy_reg must be .* never below 0"):
        QFilter(policy_reg=-1.0)


def test_actor_step_size_is_tracked_for_traces():
    agent = _agent()
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    agent.track_step_size = True
    before = agent._actor_params().clone()
    m = agent.update(_batch(agent), _expert(agent), step=0)
    by_hand = float(torch.linalg.vector_norm(agent._actor_params() - before))
    assert m["train/actor_step"] == pytest.approx(by_hand, rel=1e-5) and by_hand > 0


def test_constant_policy_reg_stays_on_when_lambda_is_zero():
    reg = {"schedule": "0.0", "alpha": 0.5, "policy_reg": 2.0}
    agent = _agent(regularizer=LinearSchedule(**reg, policy_reg_weighting="constant"))
    other = _agent()
    agent.load_bc({"encoder": other.encoder.state_dict(), "actor": other.actor.state_dict()}, False)
    agent.critic = _ZeroCritic()
    batch = _batch(agent, 32)
    m = agent.update_actor(batch.obs, batch.obs, _expert(agent, 32), step=0)
    # lambda = 0: the loss is -Q (0) + alpha * policy_reg * reg alone
    assert m["bc/lambda"] == 0.0
    assert m["train/actor_loss"] == pytest.approx(0.5 * 2.0 * float(m["bc/policy_reg_loss"]))
    inside = _agent(regularizer=LinearSchedule(**reg))
    inside.load_bc(
        {"encoder": other.encoder.state_dict(), "actor": other.actor.state_dict()}, False
    )
    inside.critic = _ZeroCritic()
    m = inside.update_actor(batch.obs, batch.obs, _expert(inside, 32), step=0)
    assert m["train/actor_loss"] == pytest.approx(0.0, abs=1e-6)  # inside lambda: off with it
    with pytest.raises(ConfigError, match="policy_reg_weighting must be one of .*'always'"):
        LinearSchedule(policy_reg_weighting="always")


def test_policy_reg_schedule_lets_go_after_the_first_updates():
    agent = _agent(regularizer=FixedWeight(alpha=1.0, policy_reg="linear(2.0,0.0,100)"))
    other = _agent()
    agent.load_bc({"encoder": other.encoder.state_dict(), "actor": other.actor.state_dict()}, False)
    agent.critic = _ZeroCritic()
    batch = _batch(agent, 16)
    m = agent.update_actor(batch.obs, batch.obs, _expert(agent, 16), step=40)  # clock 0
    assert float(m["bc/policy_reg"]) == pytest.approx(2.0)
    m = agent.update_actor(batch.obs, batch.obs, _expert(agent, 16), step=90)  # clock 50
    assert float(m["bc/policy_reg"]) == pytest.approx(1.0)
    total = float(m["bc/expert_loss"]) + 1.0 * float(m["bc/policy_reg_loss"])
    assert float(m["bc/loss"]) == pytest.approx(total, rel=1e-5)
    m = agent.update_actor(batch.obs, batch.obs, _expert(agent, 16), step=200)  # past the end
    assert "bc/policy_reg_loss" not in m
    with pytest.raises(ConfigError, match="regularizer.policy_reg must be .* never below 0"):
        FixedWeight(policy_reg="linear(1.0,-1.0,10)")


def test_soft_target_update_by_hand():
    # theta' <- (1 - tau) theta' + tau theta (DrQ-v2); tau = 0.01 moves the target 1% of the way
    agent = _agent(critic_target_tau=0.01)
    with torch.no_grad():
        for p in agent.critic.parameters():
            p.add_(1.0)
    online = [p.detach().clone() for p in agent.critic.parameters()]
    target = [p.detach().clone() for p in agent.critic_target.parameters()]
    agent.soft_update_target()
    for p, th, th_t in zip(agent.critic_target.parameters(), online, target, strict=True):
        torch.testing.assert_close(p, 0.99 * th_t + 0.01 * th)
        assert not torch.allclose(p, 0.01 * th_t + 0.99 * th)  # tau and 1 - tau differ here


def test_conservative_weight_lowers_q_at_the_actors_actions():
    torch.manual_seed(0)
    plain, cons = _agent(), _agent(conservative_weight=10.0)
    cons.load_state_dict(plain.state_dict())
    batch = _batch(plain, 64)
    m = cons.update_critic(batch.obs, batch.action, batch.reward, batch.discount, batch.obs, 0)
    assert "train/conservative_gap" in m
    for _ in range(200):
        for agent in (plain, cons):
            agent.update_critic(batch.obs, batch.action, batch.reward, batch.discount, batch.obs, 0)

    def gap(agent):  # Q at the actor's mean action minus Q at the replay's actions
        with torch.no_grad():
            q_pi = torch.min(*agent.critic(batch.obs, agent.actor.mean(batch.obs)))
            q_data = torch.min(*agent.critic(batch.obs, batch.action))
        return float((q_pi - q_data).mean())

    # same start, same data: only the penalty differs; it pushes Q(s, a_pi) below Q(s, a_data)
    assert gap(cons) < min(gap(plain), 0.0)
