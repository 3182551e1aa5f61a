"""OT rewarder: ours vs the 2022 ROT code's path, in one process, with a float64 reference.

2022 path (per demo): re-encode the episode and the demo, cosine cost in float32, to numpy,
``ot.sinkhorn(a, b, M, 0.01, numItermax=100)``, back to torch, ``-diag(P @ C^T)``.
Ours: :meth:`rot.rewarders.OTRewarder.rewards` (episode encoded once, demo features cached, one
batched log-stabilized Sinkhorn over all demos, ``-(P * C).sum(-1)``).
Reference: the same 100 iterations in float64 in the log domain (POT ``sinkhorn_log``).

    python benchmarks/ot_rewarder.py [--repeats 7] [--device cpu]

Reports ms per episode (median and range), the speedup, the largest reward error relative to the
float64 reference (max |r - r64| / max |r64|) and the plan's total mass (should be 1).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch


def _trajectories(rng, n, t, d, correlated: bool) -> np.ndarray:
    """``(n, t, d)``: random walks (neighbouring steps alike, as real trajectories) or i.i.d."""
    x = rng.normal(size=(n, t, d)).astype(np.float32)
    return np.cumsum(0.2 * x, axis=1) if correlated else x


def _pixel_trajectories(rng, n, t, correlated: bool) -> np.ndarray:
    """``(n, t, 9, 84, 84)`` uint8: smoothly drifting images, or i.i.d. noise frames."""
    if not correlated:
        return rng.integers(0, 256, (n, t, 9, 84, 84), dtype=np.uint8)
    base = rng.integers(0, 256, (n, 1, 9, 84, 84)).astype(np.float32)
    drift = np.linspace(0, 1, t, dtype=np.float32)[None, :, None, None, None]
    target = rng.integers(0, 256, (n, 1, 9, 84, 84)).astype(np.float32)
    return ((1 - drift) * base + drift * target).astype(np.uint8)


def _reference_2022(target, episode: torch.Tensor, demos: torch.Tensor) -> torch.Tensor:
    import ot

    from rot.ot import cosine_cost

    out, masses = [], []
    for demo in demos:
        with torch.no_grad():
            x, y = target(episode.float()), target(demo.float())  # re-encoded for every demo
            cost = cosine_cost(x, y)
        a = np.ones(len(x)) / len(x)
        b = np.ones(len(y)) / len(y)
        plan = ot.sinkhorn(a, b, cost.numpy(), 0.01, numItermax=100)
        masses.append(float(plan.sum()))
        plan = torch.from_numpy(plan).to(cost.dtype)
        out.append(-torch.diag(plan @ cost.T))
    return torch.stack(out), min(masses)


def _float64(target, episode, demos):
    import ot

    from rot.ot import cosine_cost

    with torch.no_grad():
        x = target(episode.float()).double()
        rewards = []
        for demo in demos:
            y = target(demo.float()).double()
            cost = cosine_cost(x, y)
            a = np.ones(len(x)) / len(x)
            b = np.ones(len(y)) / len(y)
            plan = ot.sinkhorn(
                a, b, cost.numpy(), 0.01, method="sinkhorn_log", numItermax=100, stopThr=0.0
            )
            rewards.append(-(torch.from_numpy(plan) * cost).sum(-1))
    return torch.stack(rewards)


def _time(fn, repeats: int) -> tuple[float, float, float, object]:
    fn()  # warm-up
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times), min(times), max(times), out


def _case(obs_type, t, n, correlated, rng, device, repeats) -> str:
    """One table row: time both paths on the same episode and demos, errors vs float64."""
    from rot import networks
    from rot.rewarders.ot import OTRewarder

    if obs_type == "features":
        d = 39
        encoder = networks.IdentityEncoder((d,))
        repr_dim = d
        demos = _trajectories(rng, n, t + 1, d, correlated)
        episode = demos[0] + 0.05 * rng.normal(size=demos[0].shape).astype(np.float32)
    else:
        encoder = networks.PixelEncoder((9, 84, 84))
        repr_dim = encoder.repr_dim
        demos = _pixel_trajectories(rng, n, t + 1, correlated)
        episode = demos[0]
    target = torch.nn.Sequential(encoder, networks.trunk(repr_dim, 50)).to(device)
    target.apply(networks.weight_init)
    ep = torch.as_tensor(episode, device=device)
    dm = torch.as_tensor(demos, device=device)
    rw = OTRewarder(demos, target, obs_type, 3, device, auto_scale=False)
    ours_ms, ours_lo, ours_hi, ours = _time(lambda: rw.rewards(ep), repeats)
    rw.demo_features()  # the cache is filled once per target refresh, not per episode
    old_ms, old_lo, old_hi, (old, mass_old) = _time(
        lambda: _reference_2022(target, ep.cpu(), dm.cpu()), max(1, repeats // 2)
    )
    ref = _float64(target.cpu(), ep.cpu(), dm.cpu())
    scale = ref.abs().max()
    err_ours = float((ours.cpu().double() - ref).abs().max() / scale)
    err_old = float((old.double() - ref).abs().max() / scale)
    kind = "correlated" if correlated else "random"
    return (
        f"| {obs_type} | {t}x{n} | {kind} | {ours_ms:.2f} ({ours_lo:.2f}-{ours_hi:.2f}) | "
        f"{old_ms:.1f} ({old_lo:.1f}-{old_hi:.1f}) | {old_ms / ours_ms:.1f}x | {err_ours:.1e} | "
        f"{err_old:.1e} | {mass_old:.3f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--only", default=None, help="a case name substring")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    cases = []
    for obs_type in ("features", "pixels"):
        for t, n in ((63, 1), (500, 10)):
            for correlated in (True, False):
                cases.append((obs_type, t, n, correlated))
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, device {args.device}")
    print(
        "| obs | T x demos | features | ours ms (range) | 2022 ms (range) | speedup | "
        "ours err | 2022 err | 2022 plan mass (min) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for obs_type, t, n, correlated in cases:
        name = f"{obs_type} {t}x{n} {'correlated' if correlated else 'random'}"
        if args.only and args.only not in name:
            continue
        print(_case(obs_type, t, n, correlated, rng, args.device, args.repeats), flush=True)


if __name__ == "__main__":
    main()
