"""Copy the small, committed part of sweep runs (eval.csv, the resolved config, train.csv
gzipped) into benchmarks/results/<name>/, leaving checkpoints, episodes and traces behind.

    python benchmarks/keep_results.py runs/bench/handoff_pilot/sweep \
        benchmarks/results/handoff_pilot/runs
"""

from __future__ import annotations

import argparse
import gzip
import shutil
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", help="a folder of run directories")
    parser.add_argument("out", help="where the copies go (one folder per run)")
    args = parser.parse_args()
    runs = sorted(p.parent for p in Path(args.sweep).rglob("eval.csv"))
    for run in runs:
        dest = Path(args.out) / run.relative_to(args.sweep)
        (dest / ".hydra").mkdir(parents=True, exist_ok=True)
        shutil.copy(run / "eval.csv", dest / "eval.csv")
        for name in ("config.yaml", "hydra.yaml", "overrides.yaml"):
            if (run / ".hydra" / name).is_file():
                shutil.copy(run / ".hydra" / name, dest / ".hydra" / name)
        if (run / "train.csv").is_file():
            with open(run / "train.csv", "rb") as src, gzip.open(dest / "train.csv.gz", "wb") as f:
                shutil.copyfileobj(src, f)
    print(f"{len(runs)} runs -> {args.out}")


if __name__ == "__main__":
    main()
