"""Learning test (slow, ~10-15 min on 2 cores): ROT improves over its BC start on drawer-close.

Run with ``make test-slow``. BC from 1 demo, then ROT for 30k frames (features, the default method);
the claim tested is the paper's: finetuning beats the BC policy it starts from. The BC policy is the
frame-0 eval of the same run (same 20 eval episodes).
"""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_rot_improves_over_bc_on_drawer_close(tmp_path):
    common = [
        "suite=metaworld",
        "task=drawer_close",
        "obs_type=features",
        "num_demos=1",
        "seed=1",
        "device=cpu",
        "num_eval_episodes=20",
        f"weights_dir={tmp_path / 'w'}",
    ]
    for script, extra in (
        ("pretrain_bc.py", [f"hydra.run.dir={tmp_path / 'bc'}"]),
        (
            "train_rot.py",
            [
                "load_bc=true",
                "num_train_frames=30000",
                "eval_every_frames=2500",
                f"hydra.run.dir={tmp_path / 'rot'}",
            ],
        ),
    ):
        proc = subprocess.run(
            [sys.executable, str(ROOT / "scripts" / script), *common, *extra],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert proc.returncode == 0, proc.stderr[-3000:]
    with open(tmp_path / "rot" / "eval.csv") as f:
        rows = list(csv.DictReader(f))
    bc = float(rows[0]["success_rate"])
    after = [float(r["success_rate"]) for r in rows if int(r["frame"]) > 12000]
    best = max(after)
    assert best >= bc + 0.25, f"BC {bc:.2f}, ROT evals after the seed frames {after}"
