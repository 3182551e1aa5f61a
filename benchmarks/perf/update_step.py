"""Agent update step: ours vs a 2022-code-style update vs the FLOP floor, in one process.

Paper-sized agent (Table 1): hidden 1024, feature 50, batch 256, BC term with the soft Q-filter
(expert batch 256). Features: 39-dim state, 4-dim action (Meta-World); pixels: 9x84x84.

- ours: :meth:`rot.agents.DDPGAgent.update`.
- 2022-style: the same networks and losses, but what the 2022 code did: plain (for-loop) Adam,
  the actor step also computing the critic's weight gradients, a per-parameter soft update and one
  ``.item()`` host sync per metric.
- floor: every matmul/convolution kernel of one update (forward and backward, recorded with a
  dispatch mode), each timed alone on the same shapes; their sum is the time an update cannot
  beat with these kernels. FLOPs from ``torch.utils.flop_counter``.

    python benchmarks/perf/update_step.py [--obs features|pixels|both] [--repeats 30]
    python benchmarks/perf/update_step.py --allocators default,tuned  # each in its own process
    python benchmarks/perf/update_step.py --obs pixels --bf16  # + ours with bf16 convolutions
    python benchmarks/perf/update_step.py --levers --hidden 256  # issue 27's levers vs default

Reports ms per update (median, range), GFLOP per update, the floor and the ratios.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from collections import Counter

import torch
from timing import fmt, sync, time_ms
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils.flop_counter import FlopCounterMode

from rot.agents import DDPGAgent, losses
from rot.agents.regularizers import QFilter
from rot.data.replay import Batch, ExpertBatch
from rot.obs_spec import ObsSpec

TABLE1 = dict(
    lr=1e-4,
    feature_dim=50,
    hidden_dim=1024,
    critic_target_tau=0.01,
    stddev_schedule=0.1,
    stddev_clip=0.3,
)
REGULARIZER = dict(alpha=0.03, loss="gaussian_nll", sigma=0.1)  # Table 1's soft Q-filter


class Agent2022(DDPGAgent):
    """What the 2022 code's update did differently (same maths)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        lr = TABLE1["lr"]
        if self.encoder_opt is not None:
            self.encoder_opt = torch.optim.Adam(self.encoder.parameters(), lr=lr, foreach=False)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=lr, foreach=False)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=lr, foreach=False)

    @staticmethod
    def _floats(metrics):
        return {k: float(v.item()) for k, v in metrics.items()}  # one sync per metric

    @torch.no_grad()
    def soft_update_target(self):
        t = self.settings.critic_target_tau
        for p, tp in zip(self.critic.parameters(), self.critic_target.parameters(), strict=True):
            tp.data.copy_(t * p.data + (1 - t) * tp.data)

    def update_actor(self, h, obs_aug, expert, step, replay_action=None):
        # the critic keeps requires_grad: backward also computes its weight gradients
        std = self._stddev(step)
        action = self.actor(h, std).sample(clip=self.settings.stddev_clip)
        q = torch.min(*self.critic(h, action))
        reg = self.regularizer
        with torch.no_grad():
            h_expert = self.encoder(self.aug(expert.obs.float()))
            q_bc = torch.min(*self.critic(h, self._bc_policy_action(obs_aug)))
        bc = reg.bc_loss(self.actor.mean(h_expert), expert.action)
        weight = reg.weight(q.detach(), q_bc, step)
        loss, metrics = losses.actor_loss(q, bc, *reg.coefficients(weight))
        self.actor_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.actor_opt.step()
        return metrics


def _make(obs: str, cls, device, batch_size: int, bf16_encoder: bool = False, **agent_kw):
    spec = ObsSpec.features(39) if obs == "features" else ObsSpec.pixels(84, 3)
    obs_shape = spec.shape
    agent = cls(
        spec, (4,), device, bf16_encoder=bf16_encoder,
        regularizer=QFilter(**REGULARIZER), **{**TABLE1, **agent_kw},
    )  # fmt: skip
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    g = torch.Generator().manual_seed(0)

    def x(n):
        if obs == "features":
            return torch.randn(n, *obs_shape, generator=g)
        return torch.randint(0, 256, (n, *obs_shape), generator=g, dtype=torch.uint8)

    b = batch_size
    batch = Batch(
        obs=x(b).to(device),
        action=(torch.rand(b, 4, generator=g) * 2 - 1).to(device),
        reward=torch.randn(b, 1, generator=g).to(device),
        discount=torch.full((b, 1), 0.99**3).to(device),
        next_obs=x(b).to(device),
        mc_return=torch.randn(b, 1, generator=g).to(device),
    )
    expert = ExpertBatch(x(b).to(device), (torch.rand(b, 4, generator=g) * 2 - 1).to(device))
    return agent, batch, expert


def _time_updates(agent, batch, expert, repeats: int, device) -> list[float]:
    return time_ms(lambda: agent.update(batch, expert, step=10_000), repeats, device=device)[0]


KERNELS = {
    torch.ops.aten.mm.default,
    torch.ops.aten.addmm.default,
    torch.ops.aten.bmm.default,
    torch.ops.aten.convolution.default,
    torch.ops.aten.convolution_backward.default,
}


class _KernelRecorder(TorchDispatchMode):
    """Records each matmul/convolution call as (op, argument specs)."""

    def __init__(self) -> None:
        super().__init__()
        self.calls: Counter = Counter()

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        if func in KERNELS:
            self.calls[(func, _spec(args))] += 1
        return func(*args, **(kwargs or {}))


def _spec(args):
    out = []
    for a in args:
        if isinstance(a, torch.Tensor):
            out.append(("T", tuple(a.shape), tuple(a.stride()), a.dtype, str(a.device)))
        elif isinstance(a, list | tuple):
            out.append(("L", tuple(a)))
        else:
            out.append(("V", a))
    return tuple(out)


def _materialize(spec):
    args = []
    for kind, *rest in spec:
        if kind == "T":
            shape, stride, dtype, device = rest
            t = torch.empty_strided(shape, stride, dtype=dtype, device=device)
            args.append(t.normal_() if t.is_floating_point() else t.zero_())
        elif kind == "L":
            args.append(list(rest[0]))
        else:
            args.append(rest[0])
    return args


def _floor_ms(agent, batch, expert, device, repeats: int = 20) -> tuple[float, int]:
    """Sum over the update's matmul/conv kernels of each one's median time alone."""
    recorder = _KernelRecorder()
    with recorder:
        agent.update(batch, expert, step=10_000)
    total = 0.0
    for (func, spec), count in recorder.calls.items():
        args = _materialize(spec)
        for _ in range(2):
            sync(device)
            t0 = time.perf_counter()
            func(*args)
            sync(device)
        slow = time.perf_counter() - t0 > 0.05  # big convolutions: fewer repeats
        times = []
        for _ in range(5 if slow else repeats):
            sync(device)
            t0 = time.perf_counter()
            func(*args)
            sync(device)
            times.append(time.perf_counter() - t0)
        total += count * statistics.median(times)
    return 1e3 * total, sum(recorder.calls.values())


def _gflop(agent, batch, expert) -> float:
    counter = FlopCounterMode(display=False)
    with counter:
        agent.update(batch, expert, step=10_000)
    return counter.get_total_flops() / 1e9


def _peak(device) -> float:
    """GFLOP/s of a 1024^3 fp32 matmul (median of 20)."""
    a = torch.randn(1024, 1024, device=device)
    b = torch.randn(1024, 1024, device=device)
    times, _ = time_ms(lambda: a @ b, 20, device=device)
    return 2 * 1024**3 / (statistics.median(times) / 1e3) / 1e9


def run(obs: str, repeats: int, device: str, batch_size: int, label: str, bf16=False) -> None:
    torch.manual_seed(0)
    ours, batch, expert = _make(obs, DDPGAgent, device, batch_size, bf16_encoder=bf16)
    old, _, _ = _make(obs, Agent2022, device, batch_size)
    gflop, gflop_old = _gflop(ours, batch, expert), _gflop(old, batch, expert)
    floor, kernels = _floor_ms(ours, batch, expert, device)
    # interleave the two so that drift in machine speed hits both alike
    t_ours, t_old = [], []
    for _ in range(3):
        t_ours += _time_updates(ours, batch, expert, max(1, repeats // 3), device)
        t_old += _time_updates(old, batch, expert, max(1, repeats // 3), device)
    m_ours, m_old = statistics.median(t_ours), statistics.median(t_old)
    print(
        f"| {obs} | {label} | {gflop:.2f} ({gflop_old:.2f}) | {floor:.1f} ({kernels} kernels) | "
        f"{fmt(t_ours)} | {fmt(t_old)} | {m_ours / floor:.2f}x | {m_old / m_ours:.2f}x |",
        flush=True,
    )


# issue 27's levers (RESULTS 10.2) as the pilot runs them; "update_repeat=2" is two updates
LEVERS = {
    "default (rot)": {},
    "ibrl hard": dict(ibrl_act="hard", ibrl_bootstrap="hard"),
    "residual 0.2": dict(residual_scale=0.2),
    "cql": dict(conservative_weight=1.0),
    "cal_ql": dict(conservative_weight=1.0, conservative_floor="mc_return"),
    "layernorm": dict(critic_layer_norm=True),
    "ensemble 10 (LN, mean)": dict(
        num_critics=10, target_min_of=2, actor_q="mean", critic_layer_norm=True
    ),
    "ema eval actor": dict(eval_actor="ema"),
}


def run_levers(obs: str, repeats: int, device: str, batch_size: int, hidden: int) -> None:
    """ms per update of each lever against the default, interleaved in one process."""
    torch.manual_seed(0)
    agents = {
        name: _make(obs, DDPGAgent, device, batch_size, hidden_dim=hidden, **kw)
        for name, kw in LEVERS.items()
    }
    times: dict[str, list[float]] = {name: [] for name in agents}
    for _ in range(3):
        for name, (agent, batch, expert) in agents.items():
            times[name] += _time_updates(agent, batch, expert, max(1, repeats // 3), device)
    base = statistics.median(times["default (rot)"])
    print(f"| obs | lever (hidden {hidden}) | GFLOP/update | ms per update | x default |")
    print("|---|---|---|---|---|")
    for name, (agent, batch, expert) in agents.items():
        m = statistics.median(times[name])
        gflop = _gflop(agent, batch, expert)
        print(f"| {obs} | {name} | {gflop:.2f} | {fmt(times[name])} | {m / base:.2f}x |")
    print(f"| {obs} | update_repeat=2 | | | 2.00x (two updates) |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obs", default="both", choices=["features", "pixels", "both"])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--pixel-repeats", type=int, default=6)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--device", default="cpu")
    parser.add_argument(
        "--allocators",
        default=None,
        help="comma list of default,tuned: rerun this script once per allocator setting",
    )
    parser.add_argument("--bf16", action="store_true", help="also pixels with bf16_encoder=true")
    parser.add_argument("--levers", action="store_true", help="time issue 27's levers instead")
    parser.add_argument("--hidden", type=int, default=TABLE1["hidden_dim"], help="with --levers")
    parser.add_argument("--allocator", default="default", help=argparse.SUPPRESS)
    parser.add_argument("--no-header", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.allocators:
        _header(args.device)
        for name in args.allocators.split(","):
            cmd = [sys.argv[0], "--obs", args.obs, "--repeats", str(args.repeats)]
            cmd += ["--pixel-repeats", str(args.pixel_repeats), "--device", args.device]
            cmd += ["--batch-size", str(args.batch_size), "--allocator", name, "--no-header"]
            cmd += ["--bf16"] if args.bf16 else []
            subprocess.run([sys.executable, *cmd], check=True, env=os.environ.copy())
        return
    if args.allocator == "tuned":
        from rot.utils import tune_malloc

        if not tune_malloc():
            raise SystemExit("tune_malloc: glibc mallopt unavailable")
    if args.levers:
        for obs in ("features", "pixels") if args.obs == "both" else (args.obs,):
            reps = args.repeats if obs == "features" else args.pixel_repeats
            run_levers(obs, reps, args.device, args.batch_size, args.hidden)
        return
    if not args.no_header:
        _header(args.device)
    for obs in ("features", "pixels") if args.obs == "both" else (args.obs,):
        reps = args.repeats if obs == "features" else args.pixel_repeats
        run(obs, reps, args.device, args.batch_size, f"malloc {args.allocator}")
        if obs == "pixels" and args.bf16:
            label = f"malloc {args.allocator}, ours with bf16 encoder"
            run(obs, reps, args.device, args.batch_size, label, bf16=True)


def _header(device: str) -> None:
    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} threads, device {device}, "
        f"1024^3 fp32 matmul {_peak(device):.0f} GFLOP/s"
    )
    print(
        "| obs | setting | GFLOP/update (2022-style) | floor ms | ours ms | 2022-style ms | "
        "ours/floor | 2022/ours |"
    )
    print("|---|---|---|---|---|---|---|---|")


if __name__ == "__main__":
    main()
