"""Copy the small, committed part of sweep runs (eval.csv and the resolved config; with
``--train`` train.csv gzipped, ~80 KB a run) into benchmarks/results/<name>/, leaving
checkpoints, episodes and traces behind.
Absolute paths in the configs are made relative to the repository root (``/x/y/runs/...`` ->
``runs/...``; the code roots themselves -> ``.``), so the copies name no machine.

    python benchmarks/keep_results.py runs/bench/handoff_pilot/sweep \
        benchmarks/results/handoff_pilot/runs
    python benchmarks/keep_results.py runs/bench/handoff_matrix/sweep \
        benchmarks/results/handoff_matrix/runs --only '*_rot_s?' '*_rot_paper_s?'
"""

from __future__ import annotations

import argparse
import fnmatch
import gzip
import re
import shutil
from pathlib import Path

_ROOTED = re.compile(
    r"(?<![\w/.-])(/[^\s'\",:\[\]=]+?)/(runs|cfgs|scripts|expert_demos|weights)(?=/|\b)"
)


def relative_paths(text: str) -> str:
    """Absolute paths below a checkout made relative to it (see the module docstring)."""
    roots = {m.group(1) for m in _ROOTED.finditer(text)}
    text = _ROOTED.sub(lambda m: m.group(2), text)
    for root in sorted(roots, key=len, reverse=True):
        text = re.sub(re.escape(root) + r"(?![\w/.-])", ".", text)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", help="a folder of run directories")
    parser.add_argument("out", help="where the copies go (one folder per run)")
    parser.add_argument("--train", action="store_true", help="also keep train.csv (gzipped)")
    parser.add_argument("--only", nargs="*", help="keep only runs whose folder name matches")
    args = parser.parse_args()
    runs = sorted(p.parent for p in Path(args.sweep).rglob("eval.csv"))
    if args.only:
        runs = [r for r in runs if any(fnmatch.fnmatch(r.name, pat) for pat in args.only)]
    for run in runs:
        dest = Path(args.out) / run.relative_to(args.sweep)
        (dest / ".hydra").mkdir(parents=True, exist_ok=True)
        shutil.copy(run / "eval.csv", dest / "eval.csv")
        for name in ("config.yaml", "hydra.yaml", "overrides.yaml"):
            if (run / ".hydra" / name).is_file():
                text = (run / ".hydra" / name).read_text()
                (dest / ".hydra" / name).write_text(relative_paths(text))
        if args.train and (run / "train.csv").is_file():
            with open(run / "train.csv", "rb") as src, gzip.open(dest / "train.csv.gz", "wb") as f:
                shutil.copyfileobj(src, f)
    print(f"{len(runs)} runs -> {args.out}")


if __name__ == "__main__":
    main()
