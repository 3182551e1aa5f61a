"""Every reward, and ADS's progress, the same on a GPU as on the CPU.

The CPU solves each Sinkhorn problem with the tuned kernel of :mod:`rot.ot.cpu_sinkhorn`; a GPU runs
the batched log-domain reference of :mod:`rot.ot` (with the band mask as an infinite cost), so the
two devices take different code paths to the same rewards. Skipped without CUDA; the GPU check
(``benchmarks/gpu.sh``) runs this module on the lent machine. Needs no POT.
"""

import numpy as np
import pytest
import torch
from tiny import feature_episode

from rot.obs_spec import ObsSpec
from rot.rewarders import OTRewarder, PWILRewarder, RewarderContext, StepwiseRewarder
from rot.training.discount_schedules import ProgressDiscount

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")

REWARDERS = {  # name: (class, settings): ROT's reward and each successor's setting of it
    "rot": (OTRewarder, {}),
    "rot_paper_scale": (OTRewarder, {"scale_rule": "first_episode"}),
    "temporal_mask": (OTRewarder, {"mask_k": 4}),
    "context_cost": (OTRewarder, {"context_window": 3}),
    "temporal_ot": (OTRewarder, {"mask_k": 4, "context_window": 3}),
    "otr": (OTRewarder, {"squash": "exp"}),
    "top_k": (OTRewarder, {"top_k": 2}),
    "pwil": (PWILRewarder, {}),
    "stepwise": (StepwiseRewarder, {}),
}


def _problem(seed: int = 0):
    """3 demos of 21 observations, 6-d features, a fixed random linear target, 3 episodes."""
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(size=(6, 21, 6)), axis=1).astype(np.float32) * 0.3
    target = torch.nn.Linear(6, 5)
    torch.nn.init.normal_(target.weight, generator=torch.Generator().manual_seed(seed))
    return walk[:3], walk[3:], target


def _target_on(device: str, target: torch.nn.Linear) -> torch.nn.Sequential:
    """The target feature processor on ``device``, with ``target``'s weights (every device's
    rewarder reads the same features)."""
    fp = torch.nn.Sequential(torch.nn.Linear(6, 5)).to(device)
    fp[0].load_state_dict(target.state_dict())
    return fp


@pytest.mark.parametrize("name", list(REWARDERS))
def test_rewards_on_cuda_equal_the_cpus(name):
    cls, settings = REWARDERS[name]
    demos, episodes, target = _problem()
    per_device = {}
    for device in ("cpu", "cuda"):
        fp = _target_on(device, target)
        rw = cls(demos, fp, ObsSpec.features(6), device, **settings)
        rows = []
        for obs in episodes:  # the first episode sets the paper's scale; the rest reuse it
            ep = feature_episode(obs)
            metrics = rw.relabel(ep, fp, frames=21)
            rows.append((ep.rewards.copy(), metrics))
        per_device[device] = rows
    for (cpu, m_cpu), (gpu, m_gpu) in zip(per_device["cpu"], per_device["cuda"], strict=True):
        assert gpu.dtype == cpu.dtype and gpu.shape == cpu.shape == (20,)
        np.testing.assert_allclose(gpu, cpu, rtol=1e-4, atol=1e-5 * np.abs(cpu).max())
        assert m_gpu.keys() == m_cpu.keys()
        if "ot/demo" in m_cpu:  # the same closest demo
            assert m_gpu["ot/demo"] == m_cpu["ot/demo"]


def test_ads_progress_on_cuda_equals_the_cpus():
    demos, episodes, target = _problem(1)
    trace = {}
    for device in ("cpu", "cuda"):
        fp = _target_on(device, target)
        rw = OTRewarder(RewarderContext(demos, fp, ObsSpec.features(6), device))
        ads = ProgressDiscount(0.99, 21, window_episodes=2, update_every_episodes=1)
        rows = []
        for obs in [*demos, *episodes]:  # the demos themselves advance the progress
            ep = feature_episode(obs)
            rw.relabel(ep, fp, frames=21)
            rows.append(ads.observe(ep, rw))
        trace[device] = rows
    assert trace["cuda"] == trace["cpu"]
    assert trace["cpu"][2]["ads/progress"] > trace["cpu"][0]["ads/progress"]  # demos advance it


LEVERS = {  # issue 27's agent levers: one update's metrics and the next act, on both devices
    "default": {},
    "ibrl": {"ibrl_act": "soft", "ibrl_bootstrap": "hard"},
    "residual": {"residual_scale": 0.2},
    "ensemble": {"num_critics": 4, "target_min_of": 2, "critic_layer_norm": True},
    "cal_ql": {"conservative_weight": 0.5, "conservative_floor": "mc_return"},
    "ema": {"eval_actor": "ema"},
}


@pytest.mark.parametrize("name", list(LEVERS))
def test_lever_updates_on_cuda_equal_the_cpus(name):
    """The same weights and batch on both devices give the same update metrics and actions
    (within float tolerance; the draws are made on the CPU and moved)."""
    import copy

    from rot.agents import DDPGAgent, ExpertBatch
    from rot.agents.regularizers import QFilter
    from rot.data.replay import Batch

    g = torch.Generator().manual_seed(0)
    b = 32
    data = [torch.randn(b, 6, generator=g) for _ in range(3)]
    act = torch.rand(b, 2, generator=g) * 2 - 1
    reward, mc = torch.randn(b, 1, generator=g), torch.randn(b, 1, generator=g)
    out = {}
    ref = None
    for device in ("cpu", "cuda"):
        agent = DDPGAgent(ObsSpec.features(6), (2,), device, hidden_dim=32, feature_dim=8,
                          regularizer=QFilter(), stddev_schedule=0.0, **LEVERS[name])  # fmt: skip
        if ref is None:
            ref = copy.deepcopy(agent.state_dict())
            bc = copy.deepcopy(
                {"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()}
            )
        agent.load_state_dict(ref)
        agent.load_bc(copy.deepcopy(bc), init=False)
        on = [x.to(device) for x in data]
        batch = Batch(on[0], act.to(device), reward.to(device), torch.full((b, 1), 0.97,
                      device=device), on[1], mc.to(device))  # fmt: skip
        expert = ExpertBatch(on[2], act.to(device))
        torch.manual_seed(1)  # the same draws (soft choice, subsets) on each device's CPU RNG
        metrics = agent.update(batch, expert, 0)
        out[device] = (metrics, agent.act(data[0][0].numpy(), 0, eval_mode=True))
    (m_cpu, a_cpu), (m_gpu, a_gpu) = out["cpu"], out["cuda"]
    for k, v in m_cpu.items():
        assert m_gpu[k] == pytest.approx(v, rel=1e-4, abs=1e-5), k
    np.testing.assert_allclose(a_gpu, a_cpu, rtol=1e-4, atol=1e-5)
