"""The later works' rewarders against ROT's, per episode, in one process (issue 14).

ROT's OT rewarder (``sinkhorn_cosine``, the reference) vs the same with TemporalOT's mask
(``mask_k=10``), its context cost (3 frames), both, OTR's squash, and PWIL, on random-walk
feature trajectories (the episode follows demo 0) at two sizes: Meta-World's 63 steps x 1 demo and
DMC's 500 steps x 10 demos, 50-dim target features (an identity target: the cost of the rewards,
not of an encoder).

    python benchmarks/successor_rewarders.py [--repeats 15]

Reports ms per episode, median (range), and each one's ratio to ROT's median.
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np
import torch
from timing import fmt, time_ms

VARIANTS = {
    "rot (sinkhorn_cosine)": ("ot", {}),
    "temporal_mask (k=10)": ("ot", {"mask_k": 10}),
    "context_cost (w=3)": ("ot", {"context_window": 3}),
    "temporal_ot (both)": ("ot", {"mask_k": 10, "context_window": 3}),
    "otr (squash=exp)": ("ot", {"squash": "exp"}),
    "pwil": ("pwil", {}),
}


def main() -> None:
    from rot.data.episode import Episode
    from rot.obs_spec import ObsSpec
    from rot.rewarders import OTRewarder, PWILRewarder

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print("| steps x demos | rewarder | ms / episode, median (range) | vs ROT |")
    print("|---|---|---|---|")
    for t, n in ((63, 1), (500, 10)):
        demos = np.cumsum(0.2 * rng.normal(size=(n, t + 1, 50)), axis=1).astype(np.float32)
        obs = demos[0] + 0.05 * rng.normal(size=demos[0].shape).astype(np.float32)
        episode = Episode(
            features=obs,
            pixels=None,
            actions=np.zeros((t, 1), np.float32),
            env_rewards=np.zeros(t, np.float32),
            successes=np.zeros(t, bool),
        )
        fp = torch.nn.Identity()
        base = None
        for name, (kind, settings) in VARIANTS.items():
            cls = OTRewarder if kind == "ot" else PWILRewarder
            rw = cls(demos, fp, ObsSpec.features(50), "cpu", **settings)
            times, _ = time_ms(
                lambda rw=rw, ep=episode, fp=fp: rw.relabel(ep, fp, frames=0), args.repeats
            )
            median = statistics.median(times)
            base = base or median
            print(f"| {t} x {n} | {name} | {fmt(times)} | {median / base:.2f}x |")


if __name__ == "__main__":
    main()
