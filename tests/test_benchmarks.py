"""The benchmark scripts that benchmarks/gpu.sh runs still run (tiny settings, CPU): a GPU session
is 15 minutes and cannot be spent on a script broken by an API change."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(script, *args):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
        env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def test_update_step_benchmark_runs():
    out = _run("update_step.py", "--obs", "features", "--repeats", "2", "--batch-size", "8")
    row = [line for line in out.splitlines() if line.startswith("| features | malloc default |")]
    assert len(row) == 1 and row[0].count("|") == 9  # ours and the 2022-style update both timed


def test_ot_rewarder_benchmark_runs():
    out = _run("ot_rewarder.py", "--repeats", "1", "--only", "features 63x1 shipped")
    row = [line for line in out.splitlines() if line.startswith("| features | 63x1 | shipped |")]
    assert len(row) == 1
    # the plans' minimum mass (ours, 2022's): no mass lost
    assert row[0].rstrip(" |").split("|")[-2:] == [" 1.0000 ", " 1.0000"]
