"""DMC experts: train_expert.py (DrQ-v2, env reward, no demos) then collect_demos.py from it."""

import subprocess
import sys
from pathlib import Path

import pytest

from rot.data.demos import load_demos

ROOT = Path(__file__).resolve().parents[1]
TINY = ["device=cpu", "agent.hidden_dim=32", "agent.feature_dim=16", "batch_size=16"]


def _run(script, *args):
    cmd = [sys.executable, str(ROOT / "scripts" / script), *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def expert(tmp_path_factory):
    root = tmp_path_factory.mktemp("expert")
    path = root / "expert.pt"
    proc = _run(
        "train_expert.py",
        "suite=dmc",
        "task=cartpole_swingup",
        *TINY,
        "num_seed_frames=1000",
        "num_train_frames=3000",
        "eval_every_frames=3000",
        "num_eval_episodes=1",
        "final_eval_episodes=1",
        "use_tensorboard=false",
        f"expert_path={path}",
        f"demo_dir={root / 'no_demos_here'}",  # DrQ-v2 with the env reward reads no demos
        f"hydra.run.dir={root / 'run'}",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "expert eval return" in proc.stdout and path.is_file()
    return path


def test_collect_demos_from_trained_expert(expert, tmp_path):
    out = tmp_path / "demos.npz"
    common = ["suite=dmc", "task=cartpole_swingup", f"expert={expert}", "num_demos=2",
              f"hydra.run.dir={tmp_path / 'run'}"]  # fmt: skip
    proc = _run("collect_demos.py", *common, f"demo_path={out}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    demos = load_demos(out, suite="dmc", task="cartpole_swingup", require_pixels=True)
    assert demos.features.shape == (2, 501, 5) and demos.states.shape == (2, 501, 4)
    assert demos.pixels is None  # rendered from the states when a run needs them
    assert demos.actions.shape == (2, 500, 1)
    # a return threshold the expert cannot reach: bounded attempts, then a clear error
    proc = _run(
        "collect_demos.py", *common, "min_return=1e9", "max_attempts=2", f"demo_path={out}.x"
    )
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert "error: only 0 of 2 cartpole_swingup demos passed" in proc.stderr
    # an expert of another task is refused
    proc = _run("collect_demos.py", "suite=dmc", "task=walker_walk", f"expert={expert}",
                f"hydra.run.dir={tmp_path / 'run_walker'}")  # fmt: skip
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert any(
        line.startswith("error: ") and "was trained for task='cartpole_swingup'" in line
        for line in proc.stderr.splitlines()
    )
