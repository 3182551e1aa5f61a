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


def test_missing_runs_lists_what_a_tidy_csv_does_not_hold_finished(tmp_path):
    """benchmarks/missing_runs.py (what successor_rewards.sh runs with KEEP=): finished runs are
    skipped, unfinished ones are missing, renamed groups are matched, whole-matrix seeds share a
    line and tasks missing the same values share one."""
    header = "group,method,suite,task,seed,first_update_frame,frame,success_rate\n"
    rows = [  # (group, task, seed, last frame)
        ("rot", "a", 1, 100), ("pwil", "a", 1, 100), ("rot", "b", 1, 100), ("pwil", "b", 1, 100),
        ("rot", "a", 2, 100), ("pwil", "a", 2, 50),  # seed 2: pwil on a stopped at 50
    ]  # fmt: skip
    text = header + "".join(
        f"{g},rot,metaworld,{t},{s},10,{f},0.5\n" for g, t, s, last in rows for f in (0, last)
    )
    (tmp_path / "evals.csv").write_text(text)
    args = ["--seeds", "1,2,3,4", "--tasks", "a,b", "--frames", "100"]
    out = _run("missing_runs.py", str(tmp_path / "evals.csv"), *args,
               "--values", "sinkhorn_cosine,pwil", "--rename", "sinkhorn_cosine=rot")  # fmt: skip
    assert out.splitlines() == [
        "2 a pwil",
        "2 b sinkhorn_cosine,pwil",
        "3,4 a,b sinkhorn_cosine,pwil",
    ]
    # without the rename, no run of sinkhorn_cosine is found; a missing CSV: everything
    out = _run("missing_runs.py", str(tmp_path / "evals.csv"), *args, "--values", "sinkhorn_cosine")
    assert out.splitlines() == ["1,2,3,4 a,b sinkhorn_cosine"]
    out = _run("missing_runs.py", str(tmp_path / "none.csv"), *args, "--values", "ads")
    assert out.splitlines() == ["1,2,3,4 a,b ads"]
