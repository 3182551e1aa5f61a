"""Learning test (slow; 48 min on one Zen 1 core): ROT improves over its BC start on drawer-close.

Run with ``make test-slow``. BC from 1 demo, then ROT for 30k frames (features, the default method);
the claim tested is the paper's: finetuning beats the BC policy it starts from. The BC policy is the
frame-0 eval of the same run (the same 20 fixed eval episodes). The score is the run's headline
score, the mean of its last 3 evals >= 2500 frames apart (``last_k_score``: the final eval, 27.5k
and 25k frames), not its best eval; it must be at least 0.15 above the start (the threshold
written before the run that calibrated it: 0.45 -> 0.97, benchmarks/results/reproducibility/NOTES.md
3).
"""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from rot.training.eval_schedule import last_k_score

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
    frames = [int(r["frame"]) for r in rows]
    values = [float(r["success_rate"]) for r in rows]
    score = last_k_score(frames, values)  # the tables' last-3 score
    curve = ", ".join(f"{f}: {v:.2f}" for f, v in zip(frames, values, strict=True))
    assert score >= bc + 0.15, f"BC {bc:.2f}, ROT last-3 {score:.2f}; evals {curve}"
