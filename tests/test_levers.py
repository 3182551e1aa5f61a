"""The handoff levers of issue 27 against hand computations: IBRL's choice and its soft
probabilities, FISH's residual action and what the critic reads, the ensemble's random-2 minimum,
Cal-QL's Monte-Carlo floor, the EMA eval actor; then each trains end to end and resumes exactly."""

import copy
import math

import numpy as np
import pytest
import torch
from tiny import random_batch, random_expert, tiny_agent

from rot.agents import DDPGAgent
from rot.agents import bc_proposals as bp
from rot.errors import ConfigError

_agent = tiny_agent


def _with_bc(agent, init=True):
    """The agent's own random weights as its BC policy (a fresh actor as the reference)."""
    ref = DDPGAgent(agent.obs_spec, (2,), "cpu", hidden_dim=32, feature_dim=8)
    agent.load_bc({"encoder": ref.encoder.state_dict(), "actor": ref.actor.state_dict()}, init)
    return agent


def _batch(agent, b=16):
    return random_batch(agent, b, mc_return=True)


_expert = random_expert


class _ConstantHeads(torch.nn.Module):
    """A critic whose head ``i`` values every (s, a) at ``values[i]``, plus ``bonus`` (one for
    every head, or one per head) where the action's first coordinate equals ``marked`` (to tell
    two proposals apart)."""

    def __init__(self, values, marked=None, bonus=0.0):
        super().__init__()
        self.values, self.marked = values, marked
        self.bonus = list(bonus) if isinstance(bonus, list | tuple) else [bonus] * len(values)
        self.seen: list[torch.Tensor] = []
        self.w = torch.nn.Parameter(torch.zeros(()))  # 0: only so that losses have a gradient

    def forward(self, h, action):
        self.seen.append(action.detach().clone())
        mark = torch.zeros(len(action), 1)
        if self.marked is not None:
            mark = torch.isclose(action[:, :1], self.marked[:, :1]).float()
        grad = self.w + 0.0 * action.sum(-1, keepdim=True)
        return tuple(
            torch.full((len(action), 1), float(v)) + bonus * mark + grad
            for v, bonus in zip(self.values, self.bonus, strict=True)
        )


# ------------------------------------------------------------------ IBRL
def test_ibrl_hard_choice_and_soft_probabilities_by_hand():
    q = torch.tensor([[1.0, 2.0], [3.0, 0.0], [0.5, 0.5]])
    assert bp.select(q, "hard").tolist() == [1, 0, 0]  # a tie goes to the actor
    p = bp.selection_probs(q, beta=10.0)
    by_hand = [
        [1 / (1 + math.exp(10)), math.exp(10) / (1 + math.exp(10))],
        [1 / (1 + math.exp(-30)), math.exp(-30) / (1 + math.exp(-30))],
        [0.5, 0.5],
    ]
    torch.testing.assert_close(p, torch.tensor(by_hand))
    torch.manual_seed(0)
    draws = torch.stack([bp.select(q, "soft", beta=1.0) for _ in range(4000)]).float().mean(0)
    expect = bp.selection_probs(q, 1.0)[:, 1]  # e / (1 + e), 1 / (1 + e^3), 0.5
    torch.testing.assert_close(draws, expect, atol=0.03, rtol=0)
    proposals = torch.tensor([[[1.0, 1.0], [2.0, 2.0]], [[-1.0, -1.0], [-2.0, -2.0]]])  # (K, B, A)
    torch.testing.assert_close(
        bp.take(proposals, torch.tensor([1, 0])), torch.tensor([[-1.0, -1.0], [2.0, 2.0]])
    )
    with pytest.raises(ValueError, match="unknown IBRL selection"):
        bp.select(q, "max")


def test_ibrl_acts_with_the_proposal_the_target_critics_value_higher():
    agent = _with_bc(_agent(ibrl_act="hard"), init=False)
    obs = np.random.default_rng(0).standard_normal(6).astype(np.float32)
    obs_t = torch.as_tensor(obs).unsqueeze(0)
    with torch.no_grad():
        bc = agent.bc_actor.mean(obs_t)
        actor = agent.actor.mean(obs_t)
    assert not torch.allclose(bc, actor)
    agent.critic_target = _ConstantHeads([0.0, 1.0], marked=bc, bonus=5.0)  # BC's is better
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), bc[0].numpy())
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True, policy="actor"), actor[0])
    for _ in range(3):
        np.testing.assert_allclose(agent.act(obs, 0, eval_mode=False), bc[0].numpy())
    assert agent.pop_act_metrics() == {"ibrl/bc_chosen_act": 1.0}
    assert agent.pop_act_metrics() == {}  # counted per episode
    agent.critic_target = _ConstantHeads([0.0, 1.0], marked=bc, bonus=-5.0)  # now the actor's
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), actor[0].numpy())
    assert agent.eval_policies == ("agent", "actor")
    assert _agent().eval_policies == ("agent",)


def _actor_and_bc_actions(agent, obs):
    obs_t = torch.as_tensor(obs).unsqueeze(0)
    with torch.no_grad():
        return agent.actor.mean(obs_t), agent.bc_actor.mean(obs_t)


def test_ibrl_acting_compares_the_minimum_over_the_heads():
    """Heads that disagree: BC's action valued (10, -1), the actor's (0, 0). The minimum takes
    the actor's; a mean (4.5) or a max (10) would take BC's."""
    agent = _with_bc(_agent(ibrl_act="hard"), init=False)
    obs = np.random.default_rng(2).standard_normal(6).astype(np.float32)
    actor, bc = _actor_and_bc_actions(agent, obs)
    agent.critic_target = _ConstantHeads([0.0, 0.0], marked=bc, bonus=[10.0, -1.0])
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), actor[0].numpy())
    agent.critic_target = _ConstantHeads([0.0, 0.0], marked=bc, bonus=[10.0, 1.0])  # min 1 > 0
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), bc[0].numpy())


def test_soft_ibrl_acting_draws_bc_at_its_softmax_probability_and_evals_greedily():
    # min over the heads: BC's 0 + log 3, the actor's 0; beta 1: P(BC) = 3 / (1 + 3) = 0.75
    agent = _with_bc(
        _agent(ibrl_act="soft", ibrl_beta=1.0, stddev_schedule=0.0, num_expl_steps=0), init=False
    )
    obs = np.random.default_rng(3).standard_normal(6).astype(np.float32)
    actor, bc = _actor_and_bc_actions(agent, obs)
    agent.critic_target = _ConstantHeads([0.0, 0.0], marked=bc, bonus=[math.log(3), 5.0])
    torch.manual_seed(0)
    draws = [agent.act(obs, 10, eval_mode=False) for _ in range(1000)]
    took_bc = np.mean([np.allclose(a, bc[0].numpy()) for a in draws])
    assert abs(took_bc - 0.75) < 0.05  # 3.6 binomial standard deviations
    assert agent.pop_act_metrics()["ibrl/bc_chosen_act"] == pytest.approx(took_bc)
    assert all(np.allclose(a, bc[0].numpy()) or np.allclose(a, actor[0].numpy()) for a in draws)
    for _ in range(20):  # the eval policy is the hard choice: always BC's here
        np.testing.assert_allclose(agent.act(obs, 10, eval_mode=True), bc[0].numpy())


def test_ibrl_bootstrap_proposes_the_online_actors_next_action():
    """DrQ-v2 has no target actor: the TD target's RL proposal is the online actor's (std 0: its
    mean), and BC's is taken only where the target critics value it higher."""
    agent = _with_bc(_agent(ibrl_bootstrap="hard", stddev_schedule=0.0), init=False)
    b = _batch(agent)
    with torch.no_grad():
        bc_next, actor_next = agent.bc_actor.mean(b.next_obs), agent.actor.mean(b.next_obs)
    agent.critic_target = _ConstantHeads([2.0, 3.0], marked=bc_next, bonus=-1.0)  # the actor's
    m = agent.update_critic(b.obs, b.action, b.reward, b.discount, b.next_obs, 0)
    assert m["ibrl/bc_chosen_target"].item() == 0.0
    proposals = agent.critic_target.seen  # the RL proposal, BC's, then the chosen one
    torch.testing.assert_close(proposals[0], actor_next)
    torch.testing.assert_close(proposals[1], bc_next)
    torch.testing.assert_close(proposals[-1], actor_next)
    expect = (b.reward + b.discount * 2.0).mean()
    assert m["train/critic_target_q"].item() == pytest.approx(expect.item(), rel=1e-6)


def test_ibrl_bootstrap_takes_the_better_next_action_in_the_target():
    agent = _with_bc(_agent(ibrl_bootstrap="hard"), init=False)
    b = _batch(agent)
    with torch.no_grad():
        bc_next = agent.bc_actor.mean(b.next_obs)
    # heads 2 and 3: min 2 everywhere; 7 more (min 9) at BC's next action
    agent.critic_target = _ConstantHeads([2.0, 3.0], marked=bc_next, bonus=7.0)
    m = agent.update_critic(b.obs, b.action, b.reward, b.discount, b.next_obs, 0)
    assert m["ibrl/bc_chosen_target"].item() == 1.0
    expect = (b.reward + b.discount * 9.0).mean()
    assert m["train/critic_target_q"].item() == pytest.approx(expect.item(), rel=1e-6)


# ------------------------------------------------------------------ FISH residual
def test_residual_action_by_hand():
    base = torch.tensor([[0.5, -0.95], [0.0, 0.2]])
    offset = torch.tensor([[1.0, -1.0], [-0.5, 0.25]])
    out = bp.residual_action(base, offset, 0.1)
    torch.testing.assert_close(out, torch.tensor([[0.6, -1.0], [-0.05, 0.225]]))
    # straight-through clip: -0.95 - 0.1 = -1.05 is clipped, yet its offset still gets d/d(offset)
    # = scale (a plain clamp would give 0 there, and the offset could never come back)
    offset = offset.clone().requires_grad_(True)
    bp.residual_action(base, offset, 0.1).sum().backward()
    torch.testing.assert_close(offset.grad, torch.full((2, 2), 0.1))


@pytest.mark.parametrize("obs_type", ["features", "pixels"])
def test_residual_starts_at_bc_and_the_critic_scores_the_executed_action(obs_type):
    agent = _with_bc(_agent(obs_type, residual_scale=0.2, stddev_schedule=0.0))
    b = _batch(agent)
    obs = b.obs[0].numpy()
    with torch.no_grad():
        bc = agent.bc_actor.mean(agent.bc_encoder(b.obs[:1].float()))
    # offset 0 at the start: the agent acts exactly as the BC policy, in eval and in training
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), bc[0].numpy(), atol=1e-6)
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=False), bc[0].numpy(), atol=1e-6)
    # the BC features are kept (the OT reward's target features): trunk and hidden layers
    for k, v in agent.bc_actor.state_dict().items():
        if not k.startswith("policy.4"):
            assert torch.equal(agent.actor.state_dict()[k], v), k
    for _ in range(3):  # move the offset away from 0
        agent.update(b, _expert(agent), 0)
    spy = _ConstantHeads([0.0, 0.0])
    agent.critic = spy
    obs_aug = b.obs.float()
    h = agent._encode(agent.encoder, obs_aug).detach()
    with torch.no_grad():  # std 0: the actor's sample is its mean
        expect = bp.residual_action(agent._bc_action(obs_aug), agent.actor.mean(h), 0.2)
    agent.update_actor(h, obs_aug, _expert(agent), 0)
    torch.testing.assert_close(spy.seen[0], expect)  # the critic reads the executed action
    assert not torch.allclose(expect, agent._bc_action(obs_aug))  # the offset moved


def test_residual_critic_input_is_bc_plus_scaled_offset_by_hand():
    agent = _with_bc(_agent(residual_scale=0.1, stddev_schedule=0.0, regularizer=None))
    with torch.no_grad():  # a known offset: the last layer's bias, weights 0
        agent.actor.policy[-1].bias.copy_(torch.tensor([0.5, -2.0]))
    spy = _ConstantHeads([0.0, 0.0])
    agent.critic = spy
    obs = torch.randn(4, 6)
    agent.update_actor(obs, obs, None, 0)
    with torch.no_grad():
        base = agent.bc_actor.mean(obs)
    offset = torch.tanh(torch.tensor([0.5, -2.0])).expand(4, 2)
    torch.testing.assert_close(spy.seen[0], torch.clamp(base + 0.1 * offset, -1, 1))


def test_residual_composes_the_td_targets_and_the_penaltys_actions():
    """The critic scores executed actions everywhere: the TD target's next action and the
    conservative penalty's policy action are BC's plus the scaled offset too."""
    agent = _with_bc(
        _agent(residual_scale=0.1, stddev_schedule=0.0, regularizer=None, conservative_weight=1.0)
    )
    with torch.no_grad():  # a known offset: the last layer's bias, weights 0
        agent.actor.policy[-1].bias.copy_(torch.tensor([0.5, -2.0]))
    agent.critic, agent.critic_target = _ConstantHeads([0.0, 0.0]), _ConstantHeads([0.0, 0.0])
    agent.critic_opt = torch.optim.SGD([agent.critic.w], lr=0.0)
    b = _batch(agent)
    agent.update_critic(b.obs, b.action, b.reward, b.discount, b.next_obs, 0)
    offset = torch.tanh(torch.tensor([0.5, -2.0])).expand(len(b.obs), 2)
    with torch.no_grad():
        next_expect = bp.residual_action(agent.bc_actor.mean(b.next_obs), offset, 0.1)
        pi_expect = bp.residual_action(agent.bc_actor.mean(b.obs), offset, 0.1)
    torch.testing.assert_close(agent.critic_target.seen[0], next_expect)
    torch.testing.assert_close(agent.critic.seen[0], b.action)  # the replay's, as stored
    torch.testing.assert_close(agent.critic.seen[1], pi_expect)


# ------------------------------------------------------------------ ensemble
def test_ensemble_target_is_the_min_over_the_drawn_heads():
    agent = _agent(num_critics=5, target_min_of=2, critic_layer_norm=True)
    assert agent.critic.num_q == 5 and isinstance(agent.critic.q1[1], torch.nn.LayerNorm)
    draws = [tuple(agent._target_subset()) for _ in range(300)]
    assert all(len(set(d)) == 2 and all(0 <= i < 5 for i in d) for d in draws)
    assert {i for d in draws for i in d} == set(range(5)) and len(set(draws)) > 5
    agent.critic_target = _ConstantHeads([5.0, 1.0, 3.0, 4.0, 2.0])
    agent._target_subset = lambda: [3, 2]  # heads valued 4 and 3: the target bootstraps 3
    b = _batch(agent)
    m = agent.update_critic(b.obs, b.action, b.reward, b.discount, b.next_obs, 0)
    expect = (b.reward + b.discount * 3.0).mean()
    assert m["train/critic_target_q"].item() == pytest.approx(expect.item(), rel=1e-6)
    assert _agent()._target_subset() is None  # twin critic: both heads, no draw
    with pytest.raises(ConfigError, match="target_min_of"):
        _agent(num_critics=2, target_min_of=3)


def test_actor_reads_the_mean_of_the_ensemble_with_actor_q_mean():
    agent = _agent(num_critics=3, actor_q="mean", regularizer=None)
    agent.critic = _ConstantHeads([1.0, 2.0, 6.0])
    obs = torch.randn(4, 6)
    m = agent.update_actor(obs, obs, None, 0)
    assert m["train/actor_q"].item() == pytest.approx(3.0)


def test_q_filter_spread_of_an_ensemble_is_max_minus_min():
    from rot.agents.regularizers import QFilter

    agent = _with_bc(_agent(num_critics=3, regularizer=QFilter(spread=1.0)))
    agent.critic = _ConstantHeads([1.0, 2.0, 6.0])  # |Q1 - Q2| would be 1
    obs = torch.randn(4, 6)
    m = agent.update_actor(obs, obs, _expert(agent, 4), 0)
    assert m["bc/q_spread"].item() == pytest.approx(5.0)


# ------------------------------------------------------------------ Cal-QL floor
def discounted_return_to_go(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """The reference: ``(T,)`` rewards -> ``G_t = sum_{k=t}^{T-1} gamma^(k-t) r_k``, backwards."""
    out, running = np.zeros(len(rewards)), 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = float(rewards[t]) + gamma * running
        out[t] = running
    return out.astype(np.float32)


def test_return_to_go_by_hand_and_in_batches():
    torch.testing.assert_close(
        torch.from_numpy(discounted_return_to_go(np.array([1.0, 2.0, 3.0]), 0.5)),
        torch.tensor([1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3, 3.0]),
    )
    from tiny import feature_episode

    from rot.data.replay import ReplayBuffer
    from rot.obs_spec import ObsSpec

    spec = ObsSpec("features", (3,), 1)
    replay = ReplayBuffer(64, spec, 1, nstep=3, discount=0.5)
    ep = feature_episode(np.zeros((5, 3), np.float32))
    ep.rewards = np.array([1.0, 2.0, 3.0, 4.0], np.float32)
    replay.add_episode(ep)
    torch.manual_seed(0)
    idx_rng = copy.deepcopy(replay.rng)
    batch = replay.sample(64, reward_scale=2.0, mc_return=True)
    idx = replay._valid_idx[idx_rng.integers(len(replay._valid_idx), size=64)]  # the same draw
    rtg = discounted_return_to_go(ep.rewards, 0.5)  # slot t holds o_t: G_t
    torch.testing.assert_close(batch.mc_return[:, 0], torch.from_numpy(2 * rtg[replay.pos[idx]]))
    assert replay.sample(4).mc_return is None
    # the current discount, as the n-step returns (a schedule, or a resume that re-adds the
    # episodes before it sets the discount): nothing is frozen at add time
    replay.set_discount(0.9)
    rtg = discounted_return_to_go(ep.rewards, 0.9)
    torch.testing.assert_close(replay.return_to_go(idx), rtg[replay.pos[idx]])
    # a wrapped ring: the episode's slots run past the end of the buffer
    wrapped = ReplayBuffer(8, spec, 1, nstep=3, discount=0.5)
    wrapped.add_episode(ep)  # slots 0-4
    wrapped.add_episode(ep)  # slots 5, 6, 7, 0, 1
    starts = np.array([5, 6, 7, 0])
    np.testing.assert_allclose(
        wrapped.return_to_go(starts), discounted_return_to_go(ep.rewards, 0.5), rtol=1e-6
    )


def test_calibrated_penalty_reads_the_batch_returns():
    agent = _agent(conservative_weight=1.0, conservative_floor="mc_return", regularizer=None)
    assert agent.needs_mc_return
    b = _batch(agent)
    agent.critic = _ConstantHeads([0.0, 0.0])
    agent.critic_opt = torch.optim.SGD([torch.nn.Parameter(torch.zeros(1))], lr=0.0)
    m = agent.update_critic(
        b.obs, b.action, b.reward, b.discount, b.next_obs, 0, mc_return=b.mc_return
    )
    # Q = 0 everywhere: the gap is sum_i max(0, G) - 0 = 2 * mean(max(G, 0))
    expect = 2 * torch.clamp(b.mc_return, min=0).mean()
    assert m["train/conservative_gap"].item() == pytest.approx(expect.item(), rel=1e-6)
    with pytest.raises(ValueError, match="Monte-Carlo returns"):
        _agent(conservative_weight=1.0, conservative_floor="mc_return").update(
            b._replace(mc_return=None), None, 0, update_actor=False
        )


@pytest.mark.parametrize("floor", ["none", "mc_return"])
def test_conservative_penalty_enters_the_critic_step_times_its_weight(floor):
    """One SGD step (lr 1) on a critic that is ``v_i + w`` everywhere: the weight-c penalty adds
    ``-c * d gap / dw`` to ``w``. CQL's gap ``Q(a_pi) - Q(a_data)`` has no gradient in ``w``;
    Cal-QL's ``max(Q(a_pi), G) - Q(a_data)`` has ``-1`` per head where ``G > Q = 0``."""
    b = _batch(_agent(conservative_weight=1.0, conservative_floor="mc_return"))
    assert (b.mc_return > 0).any() and (b.mc_return < 0).any()

    def w_after(weight, floor):
        agent = _agent(conservative_weight=weight, conservative_floor=floor, regularizer=None)
        agent.critic, agent.critic_target = _ConstantHeads([0.0, 0.0]), _ConstantHeads([1.0, 2.0])
        agent.critic_opt = torch.optim.SGD([agent.critic.w], lr=1.0)
        agent.update_critic(b.obs, b.action, b.reward, b.discount, b.next_obs, 0,
                            mc_return=b.mc_return)  # fmt: skip
        return agent.critic.w.item()

    td_only = w_after(0.0, "none")
    expect = 0.0 if floor == "none" else 2 * 0.5 * (b.mc_return > 0).float().mean().item()
    assert w_after(0.5, floor) - td_only == pytest.approx(expect, abs=1e-6)


# ------------------------------------------------------------------ EMA eval actor
def test_ema_encoder_follows_the_live_encoder_on_pixels():
    tau = 0.1
    agent = _with_bc(_agent("pixels", eval_actor="ema", eval_actor_tau=tau))
    start = {k: v.clone() for k, v in agent.encoder.state_dict().items()}
    ema = dict(start)
    for step in range(2):
        agent.update(_batch(agent), _expert(agent), step)
        live = agent.encoder.state_dict()
        ema = {k: (1 - tau) * ema[k] + tau * live[k] for k in ema}
    assert any(not torch.equal(start[k], v) for k, v in agent.encoder.state_dict().items())
    for k, v in agent.encoder_ema.state_dict().items():
        torch.testing.assert_close(v, ema[k], rtol=1e-5, atol=1e-6)


# ------------------------------------------------------------------ EMA eval actor
def test_ema_actor_weights_after_k_updates_by_hand():
    tau = 0.1
    agent = _with_bc(_agent(eval_actor="ema", eval_actor_tau=tau))
    ema = {k: v.clone() for k, v in agent.actor.state_dict().items()}
    for step in range(3):
        agent.update(_batch(agent), _expert(agent), step)
        live = agent.actor.state_dict()
        ema = {k: (1 - tau) * ema[k] + tau * live[k] if ema[k].is_floating_point() else live[k]
               for k in ema}  # fmt: skip
    for k, v in agent.actor_ema.state_dict().items():
        torch.testing.assert_close(v, ema[k], rtol=1e-5, atol=1e-6)
    obs = np.random.default_rng(1).standard_normal(6).astype(np.float32)
    with torch.no_grad():
        by_hand = agent.actor_ema.mean(torch.as_tensor(obs)[None])[0].numpy()
        live_action = agent.actor.mean(torch.as_tensor(obs)[None])[0].numpy()
    np.testing.assert_allclose(agent.act(obs, 0, eval_mode=True), by_hand, rtol=1e-6)
    assert not np.allclose(by_hand, live_action)
    assert agent.eval_policies == ("agent", "live")
    np.testing.assert_allclose(agent.act(obs, 0, True, policy="live"), live_action, rtol=1e-6)
    # saved and loaded with the agent
    other = _agent(eval_actor="ema", eval_actor_tau=tau)
    other.load_state_dict(copy.deepcopy(agent.state_dict()))
    np.testing.assert_allclose(other.act(obs, 0, eval_mode=True), by_hand, rtol=1e-6)


def test_lever_settings_are_checked():
    for kw, match in [
        ({"ibrl_act": "greedy"}, "agent.ibrl_act must be one of"),
        ({"ibrl_beta": 0.0}, "agent.ibrl_beta must be a number > 0, got 0.0"),
        ({"residual_scale": -0.1}, "agent.residual_scale"),
        ({"eval_actor": "polyak"}, "agent.eval_actor must be one of"),
        ({"eval_actor_tau": 0.0}, "agent.eval_actor_tau"),
        ({"conservative_floor": "v"}, "agent.conservative_floor must be one of"),
        ({"actor_q": "max"}, "agent.actor_q must be one of"),
    ]:
        with pytest.raises(ConfigError, match=match):
            _agent(**kw)
    agent = _agent(ibrl_act="soft")
    with pytest.raises(ValueError, match="load_bc"):
        agent.act(np.zeros(6, np.float32), 0, eval_mode=False)


# ------------------------------------------------------------------ end to end, exact resume
LEVERS = {
    "ibrl": ["agent.ibrl_act=soft", "agent.ibrl_bootstrap=hard"],
    "residual": ["agent.residual_scale=0.2"],
    "ensemble": ["agent.num_critics=4", "agent.critic_layer_norm=true", "agent.actor_q=mean"],
    "cal_ql": ["agent.conservative_weight=0.5", "agent.conservative_floor=mc_return"],
    "ema": ["agent.eval_actor=ema"],
    "utd": ["update_repeat=2"],
    "critic_warmup": ["critic_warmup_frames=126"],
    "dense_evals_early_stop": [
        "dense_eval_every_frames=126",
        "dense_eval_frames=252",
        "early_stop_threshold=0.0",  # always reached: stops after 3 counted evals
    ],
}
ALL_LEVERS = [o for name, o in LEVERS.items() if name != "dense_evals_early_stop" for o in o]
# every lever alone is a slow test; in the default suite: all of them at once (below) and these
SLOW = {"ibrl", "residual", "ensemble", "cal_ql", "ema", "utd", "critic_warmup"}
RUN = ["num_seed_frames=252", "num_train_frames=756", "eval_every_frames=378"]


def _compose(name, overrides):
    from hydra import compose, initialize_config_dir

    from rot import paths

    with initialize_config_dir(config_dir=str(paths.REPO_ROOT / "cfgs"), version_base="1.3"):
        return compose(name, overrides)


@pytest.fixture(scope="module")
def bc_weights(tmp_path_factory):
    from tiny import TINY

    from rot.training.bc import pretrain_bc

    root = tmp_path_factory.mktemp("bc")
    for obs_type in ("features", "pixels"):
        overrides = [*TINY, f"obs_type={obs_type}", "bc_steps=5", "eval_every_steps=5"]
        pretrain_bc(_compose("pretrain_bc", [*overrides, f"weights_dir={root}"]), root / obs_type)
    return root


def _rows(path):
    import csv

    with open(path) as f:  # wall-clock columns differ between any two runs
        return [
            {k: v for k, v in r.items() if not k.startswith("time/")} for r in csv.DictReader(f)
        ]


def _killed_and_resumed_equals_uninterrupted(cfg, tmp_path, monkeypatch, kill_after_saves=2):
    from rot.training.trainer import Trainer

    ref = Trainer(cfg, tmp_path / "ref")
    ref.train()
    trainer = Trainer(cfg, tmp_path / "run")
    saves, real_save, real_end = [], trainer.save, trainer._end_episode

    def save():
        saves.append(trainer.frame)
        return real_save()

    def end_episode(episode):
        real_end(episode)  # a row and an episode file after the checkpoint, then the run dies
        if len(saves) >= kill_after_saves:
            raise KeyboardInterrupt

    monkeypatch.setattr(trainer, "save", save)
    monkeypatch.setattr(trainer, "_end_episode", end_episode)
    with pytest.raises(KeyboardInterrupt):
        trainer.train()
    resumed = Trainer(cfg, tmp_path / "run", resume_from=tmp_path / "run" / "checkpoints" / "last")
    assert resumed.frame == saves[-1] > 0
    resumed.train()
    for name in ("eval.csv", "train.csv"):
        assert _rows(tmp_path / "run" / name) == _rows(tmp_path / "ref" / name), name
    return ref, resumed


def _lever_cfg(obs_type, overrides, weights):
    from tiny import TINY

    return _compose(
        "train_rot",
        [*TINY, "method=rot", f"obs_type={obs_type}", *RUN, "save_every_frames=252",
         f"weights_dir={weights}", *overrides],
    )  # fmt: skip


@pytest.mark.parametrize(
    "lever",
    [pytest.param(k, marks=pytest.mark.slow) if k in SLOW else k for k in LEVERS],
)
def test_each_lever_trains_and_resumes_exactly_on_features(
    lever, bc_weights, tmp_path, monkeypatch
):
    cfg = _lever_cfg("features", LEVERS[lever], bc_weights)
    ref, _ = _killed_and_resumed_equals_uninterrupted(cfg, tmp_path, monkeypatch)
    evals, train = _rows(tmp_path / "ref" / "eval.csv"), _rows(tmp_path / "ref" / "train.csv")
    assert all(math.isfinite(float(r["episode_reward"])) for r in evals)
    header = set(train[0]) | {k for r in train for k, v in r.items() if v}
    if lever == "ema":  # the EMA changes no training: the same rows as the live actor's run
        plain = _lever_cfg("features", [], bc_weights)
        from rot.training.trainer import Trainer

        Trainer(plain, tmp_path / "plain").train()
        plain_train = _rows(tmp_path / "plain" / "train.csv")
        assert [{k: v for k, v in r.items() if not k.startswith("eval")} for r in train] == [
            {k: v for k, v in r.items() if not k.startswith("eval")} for r in plain_train
        ]
        live = [r["live_success_rate"] for r in evals]
        assert live == [r["success_rate"] for r in _rows(tmp_path / "plain" / "eval.csv")]
    if lever == "ibrl":
        assert {"ibrl/bc_chosen_act", "ibrl/bc_chosen_target"} <= header
        assert "actor_success_rate" in evals[0]  # the actor alone, the second column
    if lever == "cal_ql":
        assert "conservative_gap" in header
    actor_updates, critic_updates = (
        int(opt.state[next(iter(net.parameters()))]["step"])
        for opt, net in (
            (ref.agent.actor_opt, ref.agent.actor),
            (ref.agent.critic_opt, ref.agent.critic),
        )
    )
    if lever == "residual":  # the executed action is BC's plus the scaled offset
        assert ref.agent.settings.residual_scale == 0.2 and ref.agent.needs_bc_policy
    if lever == "ensemble":
        assert ref.agent.critic.num_q == 4
        assert any(isinstance(m, torch.nn.LayerNorm) for m in ref.agent.critic.q1.modules())
    if lever == "critic_warmup":  # 126 frames of critic-only updates (one every 4 frames) first
        assert critic_updates - actor_updates == 126 // 4
    elif lever != "utd":
        assert critic_updates == actor_updates
    if lever == "utd":  # updates due at steps 126, 128, .., 376 (frames 252-752): 126, twice
        param = next(iter(ref.agent.critic.parameters()))
        assert int(ref.agent.critic_opt.state[param]["step"]) == 2 * 126
    if lever == "dense_evals_early_stop":
        frames = [int(r["frame"]) for r in evals]
        dense = [int(r["frame"]) for r in evals if float(r["dense"]) == 1.0]
        assert dense == [504]  # 252 + 126 k for k = 1, 2; 378 is a regular eval
        # counted: frame 0 (the BC policy), 378 and 756; the streak starts at 0
        assert frames == [0, 378, 504, 756] and ref.frames_to_target == 0


def test_all_levers_update_act_and_reload_on_pixels():
    kw = dict(
        ibrl_act="soft", ibrl_bootstrap="hard", residual_scale=0.2, num_critics=4,
        critic_layer_norm=True, actor_q="mean", conservative_weight=0.5,
        conservative_floor="mc_return", eval_actor="ema",
    )  # fmt: skip
    agent = _with_bc(_agent("pixels", **kw))
    for step in range(3):
        metrics = agent.update(_batch(agent), _expert(agent), step)
    for key in ("ibrl/bc_chosen_target", "train/conservative_gap", "bc/lambda"):
        assert math.isfinite(metrics[key]), key
    obs = _batch(agent, 1).obs[0].numpy()
    other = _agent("pixels", **kw)
    other.load_state_dict(copy.deepcopy(agent.state_dict()))
    for policy in agent.eval_policies:  # agent (EMA + IBRL), actor, live
        a = agent.act(obs, 0, eval_mode=True, policy=policy)
        np.testing.assert_allclose(other.act(obs, 0, eval_mode=True, policy=policy), a)
        assert a.shape == (2,) and np.all(np.abs(a) <= 1)


@pytest.mark.parametrize("obs_type", ["features", pytest.param("pixels", marks=pytest.mark.slow)])
def test_all_levers_together_train_and_resume_exactly(obs_type, bc_weights, tmp_path, monkeypatch):
    cfg = _lever_cfg(obs_type, ALL_LEVERS, bc_weights)
    _killed_and_resumed_equals_uninterrupted(cfg, tmp_path, monkeypatch)
    train = _rows(tmp_path / "ref" / "train.csv")
    header = {k for r in train for k, v in r.items() if v}
    assert {"ibrl/bc_chosen_act", "ibrl/bc_chosen_target", "conservative_gap"} <= header


@pytest.mark.slow
@pytest.mark.parametrize("lever", [k for k in LEVERS if k != "dense_evals_early_stop"])
def test_each_lever_trains_and_resumes_exactly_on_pixels(lever, bc_weights, tmp_path, monkeypatch):
    cfg = _lever_cfg("pixels", LEVERS[lever], bc_weights)
    _killed_and_resumed_equals_uninterrupted(cfg, tmp_path, monkeypatch)


@pytest.mark.slow
def test_the_cost_on_observation_dims_trains_and_resumes_exactly(bc_weights, tmp_path, monkeypatch):
    """``rewarder.observation_dims`` through Hydra, the trainer and a kill: the rows of an
    uninterrupted run, and the rewarder compares those dims only."""
    from rot.rewarders.target import ObservationDims

    dims = ["rewarder.features=observation", "rewarder.observation_dims=[0,2]"]
    cfg = _lever_cfg("features", [*dims, "rewarder.cost=euclidean"], bc_weights)
    ref, resumed = _killed_and_resumed_equals_uninterrupted(cfg, tmp_path, monkeypatch)
    for trainer in (ref, resumed):
        assert isinstance(trainer.rewarder.target, ObservationDims)
        assert trainer.rewarder.target.dims.tolist() == [0, 2]
    train = _rows(tmp_path / "ref" / "train.csv")
    returns = [float(r["ot/return"]) for r in train if r.get("ot/return")]
    assert returns and all(math.isfinite(x) for x in returns)
