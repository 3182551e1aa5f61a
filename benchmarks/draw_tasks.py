"""Issue 27's seeded draw of new Meta-World tasks for the matrix: from the tasks whose scripted
expert succeeds on at least ``--min-success`` of 50 variations within the episode
(``benchmarks/results/metaworld_tasks/table.md``) and that no committed study has used, ``--n``
drawn with ``numpy.random.default_rng(--seed)``. The seed and the result are written down in
RESULTS 10.3 before any run.

    python benchmarks/draw_tasks.py --seed 27 --n 5
"""

from __future__ import annotations

import argparse
import csv
import re
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def eligible(min_success: int, for_study: str = "matrix") -> tuple[list[str], set[str]]:
    """``(eligible tasks, used tasks)``: tasks at or above ``min_success``/50 that no study but
    ``for_study`` (the one the draw is for: its own runs of the drawn tasks do not count, so the
    draw stays the same once they are committed) has used."""
    table = (RESULTS / "metaworld_tasks" / "table.md").read_text().splitlines()
    success = {}
    for line in table:
        m = re.match(r"\| (\w+) \| \d+ \| \w+ \| [\d.]+ \((\d+)/50\)", line)
        if m:
            success[m.group(1)] = int(m.group(2))
    used = set()
    for f in RESULTS.glob("*/evals*.csv"):
        if f.parent.name == for_study:
            continue
        with f.open() as fh:
            used |= {row["task"] for row in csv.DictReader(fh)}
    return sorted(t for t, k in success.items() if k >= min_success and t not in used), used


def main() -> None:
    import numpy as np

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=27)
    parser.add_argument("--n", type=int, default=5)
    parser.add_argument("--min-success", type=int, default=45)
    parser.add_argument("--for-study", default="matrix", help="the study the draw is for")
    args = parser.parse_args()
    pool, used = eligible(args.min_success, args.for_study)
    drawn = np.random.default_rng(args.seed).choice(pool, size=args.n, replace=False)
    print(f"used by a study: {', '.join(sorted(used))}")
    print(f"eligible ({len(pool)}): {', '.join(pool)}")
    print(f"drawn (seed {args.seed}): {', '.join(sorted(drawn.tolist()))}")


if __name__ == "__main__":
    main()
