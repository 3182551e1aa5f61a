"""Loss functions against hand computations."""

import math

import pytest
import torch

from rot.agents import losses
from rot.agents.regularizers import FixedWeight, LinearSchedule, QFilter


def test_td_target_by_hand():
    r = torch.tensor([[1.0], [2.0]])
    d = torch.tensor([[0.9], [0.0]])
    y = losses.td_target(r, d, [torch.tensor([[3.0], [5.0]]), torch.tensor([[4.0], [1.0]])])
    torch.testing.assert_close(y, torch.tensor([[1 + 0.9 * 3], [2.0]]))
    # an ensemble's subset of three heads: the minimum of the three
    heads = [
        torch.tensor([[3.0], [5.0]]),
        torch.tensor([[4.0], [1.0]]),
        torch.tensor([[2.5], [9.0]]),
    ]
    y = losses.td_target(r, d, heads)
    torch.testing.assert_close(y, torch.tensor([[1 + 0.9 * 2.5], [2.0]]))


def test_reduce_q_min_and_mean():
    heads = [
        torch.tensor([[1.0], [4.0]]),
        torch.tensor([[3.0], [0.0]]),
        torch.tensor([[2.0], [2.0]]),
    ]
    torch.testing.assert_close(losses.reduce_q(heads, "min"), torch.tensor([[1.0], [0.0]]))
    torch.testing.assert_close(losses.reduce_q(heads, "mean"), torch.tensor([[2.0], [2.0]]))
    with pytest.raises(ValueError, match="unknown Q reduction"):
        losses.reduce_q(heads, "max")


def test_critic_loss_is_sum_of_mses():
    q1, q2, y = (
        torch.tensor([[1.0], [2.0]]),
        torch.tensor([[0.0], [4.0]]),
        torch.tensor([[1.0], [1.0]]),
    )
    loss, m = losses.critic_loss([q1, q2], y)
    assert loss.item() == pytest.approx((0 + 1) / 2 + (1 + 9) / 2)
    loss3, _ = losses.critic_loss([q1, q2, y], y)  # a third head on the target adds nothing
    assert loss3.item() == pytest.approx(loss.item())
    assert "train/critic_loss" in m


def test_bc_losses_and_their_equivalence():
    mu = torch.tensor([[0.1, -0.2], [0.5, 0.0]], requires_grad=True)
    a = torch.tensor([[0.0, 0.0], [0.4, 0.3]])
    sq = ((0.1**2 + 0.2**2) + (0.1**2 + 0.3**2)) / 2
    assert losses.bc_loss(mu, a, "mse", 0.1).item() == pytest.approx(sq)
    nll = losses.bc_loss(mu, a, "gaussian_nll", 0.1)
    ref = -torch.distributions.Normal(mu, 0.1).log_prob(a).sum(-1).mean()
    assert nll.item() == pytest.approx(ref.item(), rel=1e-6)
    # 0.03 * NLL(sigma=0.1) has the gradient of 1.5 * MSE (the documented equivalence)
    (g_nll,) = torch.autograd.grad(0.03 * nll, mu)
    (g_mse,) = torch.autograd.grad(1.5 * losses.bc_loss(mu, a, "mse", 0.1), mu)
    torch.testing.assert_close(g_nll, g_mse)
    assert nll.item() == pytest.approx(50 * sq + 2 * (math.log(0.1) + 0.5 * math.log(2 * math.pi)))
    with pytest.raises(ValueError, match="unknown bc loss 'l1'"):
        losses.bc_loss(mu, a, "l1", 0.1)


def test_conservative_penalty_by_hand():
    q1_pi, q2_pi = torch.tensor([[1.0], [3.0]]), torch.tensor([[2.0], [0.0]])
    q1_d, q2_d = torch.tensor([[0.5], [1.0]]), torch.tensor([[1.0], [1.0]])
    # rows: (1 - 0.5) + (2 - 1) = 1.5 and (3 - 1) + (0 - 1) = 1.0; mean 1.25
    gap = losses.conservative_penalty([q1_pi, q2_pi], [q1_d, q2_d])
    assert gap.item() == pytest.approx(1.25)


def test_calibrated_conservative_penalty_floor_by_hand():
    """Cal-QL: the pushed-down values are max(Q(s, a_pi), V(s)) with V the Monte-Carlo return."""
    q1_pi, q2_pi = torch.tensor([[1.0], [3.0]], requires_grad=True), torch.tensor([[2.0], [0.0]])
    q1_d, q2_d = torch.tensor([[0.5], [1.0]]), torch.tensor([[1.0], [1.0]])
    floor = torch.tensor([[1.5], [-1.0]])
    # row 0: max(1, 1.5) - 0.5 + max(2, 1.5) - 1 = 1 + 1 = 2; row 1: (3 - 1) + (0 - 1) = 1; mean 1.5
    gap = losses.conservative_penalty([q1_pi, q2_pi], [q1_d, q2_d], floor)
    assert gap.item() == pytest.approx(1.5)
    # below the floor the push-down stops: no gradient reaches Q1(s_0, a_pi) = 1 < 1.5
    (grad,) = torch.autograd.grad(gap, q1_pi)
    torch.testing.assert_close(grad, torch.tensor([[0.0], [0.5]]))


def test_qfilter_weight():
    q_pi = torch.tensor([[1.0], [2.0], [3.0], [4.0]])
    q_bc = torch.tensor([[2.0], [2.0], [0.0], [5.0]])  # strictly greater on rows 0 and 3
    assert losses.qfilter_weight(q_pi, q_bc).item() == pytest.approx(0.5)
    # margin 1.5: also rows 1 (2 + 1.5 > 2); row 2 (0 + 1.5 < 3) stays off
    assert losses.qfilter_weight(q_pi, q_bc, margin=1.5).item() == pytest.approx(0.75)
    assert losses.qfilter_weight(q_pi, q_bc, margin=3.5).item() == pytest.approx(1.0)


def test_actor_loss_weights():
    q = torch.tensor([[2.0], [4.0]])
    bc = torch.tensor(0.5)
    # the Q-filter's and a schedule's coefficients: (1 - lambda, alpha * lambda), lambda 0.25
    q_coef, bc_coef = QFilter(alpha=0.03).coefficients(0.25)
    loss, m = losses.actor_loss(q, bc, q_coef, bc_coef)
    assert loss.item() == pytest.approx(0.75 * -3.0 + 0.03 * 0.25 * 0.5)
    assert m["bc/loss"].item() == 0.5
    assert LinearSchedule(alpha=0.03).coefficients(0.25) == (q_coef, bc_coef)
    # the fixed weight: -Q + alpha * BC, whatever lambda
    loss, _ = losses.actor_loss(q, bc, *FixedWeight(alpha=0.03).coefficients(0.25))
    assert loss.item() == pytest.approx(-3.0 + 0.03 * 0.5)
    loss, _ = losses.actor_loss(q, None)
    assert loss.item() == pytest.approx(-3.0)


def test_normalize_q_divides_by_the_detached_mean_abs_q():
    from rot.agents.losses import actor_loss

    q = torch.tensor([[2.0], [-4.0]], requires_grad=True)
    loss, _ = actor_loss(q, None, normalize_q=True)
    assert float(loss.detach()) == pytest.approx(1.0 / 3.0)  # -mean(Q) / mean|Q| = 1/3
    loss.backward()
    # the denominator is detached: d/dQ_i = -1 / (B * mean|Q|) = -1/6
    assert q.grad.flatten().tolist() == pytest.approx([-1 / 6, -1 / 6], rel=1e-6)
