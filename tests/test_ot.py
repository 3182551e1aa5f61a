"""OT core against POT (an independent reference) and hand computations: the log-domain
reference ``rot.ot.sinkhorn`` (the GPU path) and the CPU kernel ``rot.ot.cpu_sinkhorn`` both."""

import numpy as np
import ot as pot
import pytest
import torch

import rot.ot.cpu_sinkhorn as cpu
from rot.ot import cosine_cost, euclidean_cost, ot_rewards, sinkhorn, sinkhorn_potentials
from rot.ot.cpu_sinkhorn import sinkhorn_cpu

SOLVERS = pytest.mark.parametrize("solve", [sinkhorn, sinkhorn_cpu], ids=["reference", "cpu"])


def _uniform(n):
    return np.full(n, 1.0 / n)


@SOLVERS
@pytest.mark.parametrize("n,m,eps", [(63, 63, 0.1), (40, 70, 0.05), (25, 10, 0.2)])
@pytest.mark.parametrize("num_iters", [1, 7, 100])
def test_plan_matches_pot_sinkhorn_knopp(n, m, eps, num_iters, solve):
    # Costs in [0, 1] with eps >= 0.05: POT's plain kernel does not underflow in float64.
    cost = torch.rand(n, m, dtype=torch.float64)
    plan = solve(cost.float(), epsilon=eps, num_iters=num_iters)
    ref = pot.sinkhorn(
        _uniform(n), _uniform(m), cost.numpy(), eps, numItermax=num_iters, stopThr=0.0
    )
    np.testing.assert_allclose(plan.double().numpy(), ref, rtol=1e-4, atol=1e-9)


@SOLVERS
@pytest.mark.parametrize("num_iters", [3, 100])
def test_plan_matches_pot_log_domain_at_eps_001_cosine_range(num_iters, solve):
    # Cosine costs reach 2: exp(-C/eps) = exp(-200) underflows float32. Compare with POT's
    # log-domain solver (float64) after the same number of iterations.
    cost = 2.0 * torch.rand(63, 63, dtype=torch.float64)
    plan = solve(cost.float(), epsilon=0.01, num_iters=num_iters)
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


@SOLVERS
def test_no_mass_lost_where_plain_float32_kernel_underflows(solve):
    cost = 1.0 + torch.rand(63, 63)  # all costs in [1, 2]
    plain_kernel = torch.exp(-cost / 0.01)  # what a plain float32 implementation builds
    assert plain_kernel.sum() < 1e-30  # it underflows (to denormals at best): the case is real
    plan = solve(cost, epsilon=0.01, num_iters=100)
    assert torch.isfinite(plan).all()
    assert plan.sum().item() == pytest.approx(1.0, abs=1e-5)


@SOLVERS
def test_marginals(solve):
    cost = cosine_cost(torch.randn(50, 8), torch.randn(30, 8))
    plan = solve(cost, epsilon=0.01, num_iters=100)
    # the last half-step scales rows: each agent step carries exactly 1/n
    np.testing.assert_allclose(plan.sum(-1).numpy(), 1 / 50, rtol=1e-5)
    # columns converge towards 1/m
    np.testing.assert_allclose(plan.sum(-2).numpy(), 1 / 30, rtol=0.1)
    assert (plan >= 0).all()


@SOLVERS
def test_batched_equals_loop(solve):
    cost = 2 * torch.rand(4, 20, 25)
    batched = solve(cost, 0.01, 50)
    for i in range(4):
        torch.testing.assert_close(batched[i], solve(cost[i], 0.01, 50), rtol=1e-5, atol=1e-8)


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


@SOLVERS
def test_identical_trajectory_gets_best_reward(solve):
    t = torch.linspace(0, 1, 60)
    expert = torch.stack([torch.cos(3 * t), torch.sin(3 * t), t], -1)
    same = expert.clone()
    shifted = expert + torch.tensor([0.3, -0.2, 0.1])
    other = expert[:, [1, 0, 2]]  # a different path (OT ignores order, so not a reversal)
    scores = []
    for agent in (same, shifted, other):
        c = cosine_cost(agent, expert)
        scores.append(ot_rewards(c, solve(c, 0.01, 100)).sum().item())
    assert scores[0] > scores[1] and scores[0] > scores[2]
    assert scores[0] == pytest.approx(0.0, abs=1e-2)  # entropic blur to neighbours only


@SOLVERS
def test_bad_arguments(solve):
    with pytest.raises(ValueError, match="num_iters must be >= 1, got 0"):
        solve(torch.rand(3, 3), num_iters=0)
    with pytest.raises(ValueError, match="epsilon must be > 0, got 0.0"):
        solve(torch.rand(3, 3), epsilon=0.0)
    with pytest.raises(ValueError, match="check_every must be >= 1, got 0"):
        solve(torch.rand(3, 3), check_every=0)


def _cosine_range_problem(n=63, m=63, seed=0):
    gen = torch.Generator().manual_seed(seed)
    return 2.0 * torch.rand(n, m, dtype=torch.float64, generator=gen)


@SOLVERS
def test_float64_plan_within_1e5_of_pot_log_domain(solve):
    # The rewarder's default precision: rewards within 1e-5 (relative to their largest) of POT's
    # float64 log-domain solver after the same 100 iterations, on an unconverged random problem.
    cost = _cosine_range_problem()
    plan = solve(cost, epsilon=0.01, num_iters=100)
    with pytest.warns(UserWarning):  # POT: not converged
        ref = pot.bregman.sinkhorn_log(
            _uniform(63), _uniform(63), cost.numpy(), 0.01, numItermax=100, stopThr=0.0
        )
    r, r_ref = ot_rewards(cost, plan).numpy(), -(ref * cost.numpy()).sum(-1)
    assert np.abs(r - r_ref).max() / np.abs(r_ref).max() < 1e-5


def test_check_interval_does_not_change_the_plan():
    cost = _cosine_range_problem(40, 55)
    every = sinkhorn_cpu(cost, 0.01, 100, check_every=1)
    for k in (7, 10, 100):
        torch.testing.assert_close(sinkhorn_cpu(cost, 0.01, 100, check_every=k), every)


@SOLVERS
def test_tolerance_stops_at_the_first_check_it_passes(solve):
    cost = _cosine_range_problem(30, 30)
    # iteration 1 plus one block of 10: the first check passes a loose tolerance
    torch.testing.assert_close(solve(cost, 0.01, 100, tol=10.0), solve(cost, 0.01, 11))
    # a tight tolerance on a problem that converges stops at a check, with the tolerance met and
    # the plan equal to the one of all 100 iterations
    t = torch.linspace(0, 1, 50, dtype=torch.float64)
    x = torch.stack([torch.cos(2 * t), torch.sin(2 * t), t], -1)
    c = cosine_cost(x, x + 0.01)
    early, full = solve(c, 0.1, 100, tol=1e-10), solve(c, 0.1, 100)
    stopped_at = [k for k in range(11, 100, 10) if torch.equal(early, solve(c, 0.1, k))]
    assert len(stopped_at) == 1
    assert (early.sum(-2) * 50 - 1).abs().max() < 1e-10
    torch.testing.assert_close(early, full, rtol=1e-8, atol=1e-14)


def test_overflow_between_checks_falls_back_to_per_iteration_checks(monkeypatch):
    calls = []
    real = cpu._iterate

    def counting(*args):
        calls.append(args[3])  # check_every
        return real(*args)

    monkeypatch.setattr(cpu, "_iterate", counting)
    # Costs up to 40 at eps=0.01 (a euclidean cost's range): float32 scalings absorbed only past
    # 1e30 and checked every 50 iterations overflow within a block.
    cost = 20.0 * _cosine_range_problem(63, 63, seed=0).float()
    plan = sinkhorn_cpu(cost, 0.01, 100, check_every=50, absorb_threshold=1e30)
    assert calls == [50, 1]  # the block overflowed and the plan was recomputed
    assert torch.isfinite(plan).all()
    assert plan.sum().item() == pytest.approx(1.0, abs=1e-5)  # no row lost
    reference = sinkhorn_cpu(cost, 0.01, 100, check_every=1)
    torch.testing.assert_close(plan, reference)


def test_float32_kernel_on_float64_costs_stays_within_1e6_of_float64():
    cost = _cosine_range_problem(3 * 63, 21, seed=1).reshape(3, 63, 21)
    full = sinkhorn(cost, 0.01, 100)
    mixed = sinkhorn_cpu(cost, 0.01, 100, kernel_dtype=torch.float32)
    assert mixed.dtype == torch.float64
    r, r_mixed = ot_rewards(cost, full), ot_rewards(cost, mixed)
    assert ((r - r_mixed).abs().max() / r.abs().max()).item() < 1e-6


@pytest.mark.parametrize("tol", [0.0, 1e-3])
def test_cpu_kernel_equals_the_log_domain_reference(tol):
    # the reference is what a GPU runs: both paths give one plan, to float64 rounding
    cost = _cosine_range_problem(4 * 30, 30, seed=2).reshape(4, 30, 30)
    cost[1] *= 20.0  # a wide range: the log-domain start and absorptions
    cost[2] *= 0.1  # a narrow one: the one-exponential start
    # (a batch stops when all of its problems meet tol, the CPU kernel one problem at a time)
    reference = torch.stack([sinkhorn(c, 0.01, 60, tol=tol) for c in cost])
    torch.testing.assert_close(sinkhorn_cpu(cost, 0.01, 60, tol=tol), reference)
    mixed = sinkhorn_cpu(cost, 0.01, 60, tol=tol, kernel_dtype=torch.float32)
    torch.testing.assert_close(mixed, reference, rtol=1e-5, atol=1e-9)


def test_one_exponential_first_iteration_equals_the_log_domain_one():
    neg = -_cosine_range_problem(50, 40, seed=4) / 0.01  # float64, costs up to 2
    f, g, kernel = cpu.first_iteration(neg)
    f_ref, g_ref = sinkhorn_potentials(neg, 1)
    torch.testing.assert_close(f, f_ref)
    torch.testing.assert_close(g, g_ref)
    torch.testing.assert_close(kernel, torch.exp(neg + f_ref[:, None] + g_ref[None, :]))
    # where entries would underflow it declines, and the plan (log domain) still matches POT's
    assert cpu.first_iteration(neg.float()) is None  # float32: 200 eps > its safe range
    wide = 5.0 * _cosine_range_problem(30, 30, seed=5)  # costs up to 10: 1000 eps
    assert cpu.first_iteration(-wide / 0.01) is None
    with pytest.warns(UserWarning):
        ref = pot.bregman.sinkhorn_log(
            _uniform(30), _uniform(30), wide.numpy(), 0.01, numItermax=40, stopThr=0.0
        )
    np.testing.assert_allclose(sinkhorn_cpu(wide, 0.01, 40).numpy(), ref, rtol=1e-6, atol=1e-12)


def test_log_domain_potentials_by_hand():
    # 2 x 2, one iteration from f = log a: g_j = log b - logsumexp_i(f_i - C_ij/eps), then
    # f_i = log a - logsumexp_j(g_j - C_ij/eps); the plan's rows carry a = 1/2 exactly
    cost = torch.tensor([[0.0, 1.0], [2.0, 0.5]], dtype=torch.float64)
    neg = -cost / 0.5
    f0 = np.log([0.5, 0.5])
    g = np.log(0.5) - np.log(np.exp(f0[0] + neg[0].numpy()) + np.exp(f0[1] + neg[1].numpy()))
    f = np.log(0.5) - np.log(np.exp(g[0] + neg[:, 0].numpy()) + np.exp(g[1] + neg[:, 1].numpy()))
    f_ours, g_ours = sinkhorn_potentials(neg, 1)
    np.testing.assert_allclose(g_ours.numpy(), g, rtol=1e-12)
    np.testing.assert_allclose(f_ours.numpy(), f, rtol=1e-12)
    plan = sinkhorn(cost, 0.5, 1)
    np.testing.assert_allclose(plan.sum(-1).numpy(), [0.5, 0.5], rtol=1e-12)


@pytest.mark.parametrize("kernel_dtype", [torch.float64, torch.float32])
def test_frequent_absorption_keeps_the_plan(kernel_dtype):
    # scalings absorbed whenever they leave [0.1, 10]: the potentials carry the plan
    cost = _cosine_range_problem(40, 45, seed=6)
    with pytest.warns(UserWarning):
        ref = pot.bregman.sinkhorn_log(
            _uniform(40), _uniform(45), cost.numpy(), 0.01, numItermax=100, stopThr=0.0
        )
    plan = sinkhorn_cpu(
        cost, 0.01, 100, check_every=1, absorb_threshold=10.0, kernel_dtype=kernel_dtype
    )
    r, r_ref = ot_rewards(cost, plan).numpy(), -(ref * cost.numpy()).sum(-1)
    assert np.abs(r - r_ref).max() / np.abs(r_ref).max() < 1e-6


def test_sinkhorn_rewards_equal_rewards_of_the_plans():
    from rot.ot import sinkhorn_rewards

    cost = _cosine_range_problem(3 * 20, 25, seed=7).reshape(3, 20, 25)
    expected = ot_rewards(cost, sinkhorn(cost, 0.01, 50))
    torch.testing.assert_close(sinkhorn_rewards(cost, 0.01, 50), expected)
    torch.testing.assert_close(sinkhorn_rewards(cost[0], 0.01, 50), expected[0])
