"""The paper's Table 3 beside ours: frames to 90% per run, from a study's tidy CSV.

    python benchmarks/paper_table.py benchmarks/results/paper_table/evals.csv

Prints markdown (``rot.analysis.ranking.frames_to_target_markdown``): per task and method, frames
to 90%
(median and range over seeds, the early stop's rule), the paper's figure, the best last-3 score of
the runs that never got there, and the handoff drop.
"""

from __future__ import annotations

import argparse

# ROT's frames to 90% of the expert in the paper's Table 3 (Meta-World, pixels)
PAPER_TABLE3 = {
    "drawer_close": 20000,
    "hammer": 200000,
    "door_open": 400000,
    "bin_picking": 700000,
    "door_unlock": 1000000,
}


def main() -> None:
    from rot.analysis import ranking, tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", help="tidy CSVs or run directories")
    parser.add_argument("--threshold", type=float, default=0.9)
    parser.add_argument("--evals", type=int, default=3, help="counted evals at the threshold")
    args = parser.parse_args()
    runs = tidy.load_runs(args.paths)
    print(ranking.frames_to_target_markdown(runs, PAPER_TABLE3, args.threshold, args.evals))


if __name__ == "__main__":
    main()
