"""Are this checkout's CPU OT rewards bit-identical to another commit's? (a refactor's check)

    git worktree add /tmp/rot_old <commit>
    python benchmarks/same_ot_rewards.py --old /tmp/rot_old

Solves 5 random problems (1-10 demos, 30-501 steps, cost ranges 0.5-40 at eps=0.01) at every
precision the rewarder offers (float64, float32 kernel, float32 kernel with tol, float32 costs)
with both checkouts' ``rot.ot.sinkhorn_rewards``; prints how many of the 20 are bit-identical and
the largest relative difference, and exits 1 unless all are.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
SHAPES = [
    (1, 64, 64, 2.0),
    (10, 501, 501, 2.0),
    (3, 40, 70, 20.0),
    (5, 63, 63, 0.5),
    (2, 30, 30, 40.0),
]
VARIANTS = [
    ("float64", {}, torch.float64),
    ("mixed", {"kernel_dtype": torch.float32}, torch.float64),
    ("mixed tol", {"tol": 1e-6, "kernel_dtype": torch.float32}, torch.float64),
    ("float32", {}, torch.float32),
]


def _rewards(root: Path, costs: list[torch.Tensor]) -> list[torch.Tensor]:
    """Every (problem, variant)'s rewards from the ``rot`` package under ``root``."""
    for name in [k for k in sys.modules if k == "rot" or k.startswith("rot.")]:
        del sys.modules[name]
    sys.path.insert(0, str(root))
    try:
        ot = importlib.import_module("rot.ot")
        assert Path(ot.__file__).resolve().is_relative_to(root.resolve()), ot.__file__
        return [
            ot.sinkhorn_rewards(c.to(dtype), 0.01, 100, **kw)
            for c in costs
            for _, kw, dtype in VARIANTS
        ]
    finally:
        sys.path.remove(str(root))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path, required=True, help="a checkout of the other commit")
    args = parser.parse_args()
    gen = torch.Generator().manual_seed(0)
    costs = [s * torch.rand(b, n, m, dtype=torch.float64, generator=gen) for b, n, m, s in SHAPES]
    old, new = _rewards(args.old, costs), _rewards(ROOT, costs)
    same = sum(torch.equal(a, b) for a, b in zip(old, new, strict=True))
    worst = max(float((a - b).abs().max() / a.abs().max()) for a, b in zip(old, new, strict=True))
    print(f"bit-identical: {same}/{len(old)}; largest relative difference {worst:.1e}")
    sys.exit(0 if same == len(old) else 1)


if __name__ == "__main__":
    main()
