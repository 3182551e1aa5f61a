"""OT core against POT (an independent reference) and hand computations."""

import numpy as np
import ot as pot
import pytest
import torch

from rot.ot import cosine_cost, euclidean_cost, ot_rewards, sinkhorn


def _uniform(n):
    return np.full(n, 1.0 / n)


@pytest.mark.parametrize("n,m,eps", [(63, 63, 0.1), (40, 70, 0.05), (25, 10, 0.2)])
@pytest.mark.parametrize("num_iters", [1, 7, 100])
def test_plan_matches_pot_sinkhorn_knopp(n, m, eps, num_iters):
    # Costs in [0, 1] with eps >= 0.05: POT's plain kernel does not underflow in float64.
    cost = torch.rand(n, m, dtype=torch.float64)
    plan = sinkhorn(cost.float(), epsilon=eps, num_iters=num_iters)
    ref = pot.sinkhorn(
        _uniform(n), _uniform(m), cost.numpy(), eps, numItermax=num_iters, stopThr=0.0
    )
    np.testing.assert_allclose(plan.double().numpy(), ref, rtol=1e-4, atol=1e-9)


@pytest.mark.parametrize("num_iters", [3, 100])
def test_plan_matches_pot_log_domain_at_eps_001_cosine_range(num_iters):
    # Cosine costs reach 2: exp(-C/eps) = exp(-200) underflows float32. Compare with POT's
    # log-domain solver (float64) after the same number of iterations.
    cost = 2.0 * torch.rand(63, 63, dtype=torch.float64)
    plan = sinkhorn(cost.float(), epsilon=0.01, num_iters=num_iters)
    with pytest.warns(UserWarning) if num_iters < 1000 else _null():
        ref = pot.bregman.sinkhorn_log(
            _uniform(63), _uniform(63), cost.numpy(), 0.01, numItermax=num_iters, stopThr=0.0
        )
    np.testing.assert_allclose(plan.double().numpy(), ref, rtol=1e-3, atol=1e-7)
    # rewards are what matter downstream
    r = ot_rewards(cost.float(), plan).double().numpy()
    r_ref = -(ref * cost.numpy()).sum(-1)
    np.testing.assert_allclose(r, r_ref, rtol=1e-4, atol=1e-7)


class _null:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_no_mass_lost_where_plain_float32_kernel_underflows():
    cost = 1.0 + torch.rand(63, 63)  # all costs in [1, 2]
    plain_kernel = torch.exp(-cost / 0.01)  # what a plain float32 implementation builds
    assert plain_kernel.sum() < 1e-30  # it underflows (to denormals at best): the case is real
    plan = sinkhorn(cost, epsilon=0.01, num_iters=100)
    assert torch.isfinite(plan).all()
    assert plan.sum().item() == pytest.approx(1.0, abs=1e-5)


def test_marginals():
    cost = cosine_cost(torch.randn(50, 8), torch.randn(30, 8))
    plan = sinkhorn(cost, epsilon=0.01, num_iters=100)
    # the last half-step scales rows: each agent step carries exactly 1/n
    np.testing.assert_allclose(plan.sum(-1).numpy(), 1 / 50, rtol=1e-5)
    # columns converge towards 1/m
    np.testing.assert_allclose(plan.sum(-2).numpy(), 1 / 30, rtol=0.1)
    assert (plan >= 0).all()


def test_batched_equals_loop():
    cost = 2 * torch.rand(4, 20, 25)
    batched = sinkhorn(cost, 0.01, 50)
    for i in range(4):
        torch.testing.assert_close(batched[i], sinkhorn(cost[i], 0.01, 50), rtol=1e-5, atol=1e-8)


def test_cosine_and_euclidean_cost_by_hand():
    x = torch.tensor([[1.0, 0.0], [0.0, 2.0]])
    y = torch.tensor([[1.0, 1.0], [-3.0, 0.0]])
    c = cosine_cost(x, y)
    s = 1 / np.sqrt(2)
    expected = torch.tensor([[1 - s, 2.0], [1 - s, 1.0]], dtype=torch.float32)
    torch.testing.assert_close(c, expected)
    e = euclidean_cost(x, y)
    torch.testing.assert_close(
        e,
        torch.tensor([[1.0, 4.0], [np.sqrt(2), np.sqrt(13)]], dtype=torch.float32),
        rtol=1e-5,
        atol=1e-5,
    )


def test_rewards_equal_diag_formulation():
    cost = 2 * torch.rand(30, 40)
    plan = sinkhorn(cost, 0.01, 100)
    torch.testing.assert_close(ot_rewards(cost, plan), -torch.diag(plan @ cost.T))


def test_identical_trajectory_gets_best_reward():
    t = torch.linspace(0, 1, 60)
    expert = torch.stack([torch.cos(3 * t), torch.sin(3 * t), t], -1)
    same = expert.clone()
    shifted = expert + torch.tensor([0.3, -0.2, 0.1])
    other = expert[:, [1, 0, 2]]  # a different path (OT ignores order, so not a reversal)
    scores = []
    for agent in (same, shifted, other):
        c = cosine_cost(agent, expert)
        scores.append(ot_rewards(c, sinkhorn(c, 0.01, 100)).sum().item())
    assert scores[0] > scores[1] and scores[0] > scores[2]
    assert scores[0] == pytest.approx(0.0, abs=1e-2)  # entropic blur to neighbours only


def test_bad_arguments():
    with pytest.raises(ValueError):
        sinkhorn(torch.rand(3, 3), num_iters=0)
    with pytest.raises(ValueError):
        sinkhorn(torch.rand(3, 3), epsilon=0.0)
