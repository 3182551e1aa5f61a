"""plot.py on synthetic eval.csv files: curves PNG and the frames-to-90% table."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from rot.analysis import plotting

ROOT = Path(__file__).resolve().parents[1]
FRAMES = [0, 10000, 20000, 40000, 80000]


def _run(root, method, seed, success, task="drawer_close", with_hydra=True):
    d = root / f"{method}_{task}_s{seed}"
    (d / ".hydra").mkdir(parents=True)
    cfg = {
        "seed": seed,
        "task": {"name": task},
        "suite": {"name": "metaworld"},
        "demo_dir": "expert_demos",
        "demo_path": None,
    }
    (d / ".hydra" / "config.yaml").write_text(yaml.safe_dump(cfg))
    if with_hydra:
        choices = {"hydra": {"runtime": {"choices": {"method": method}}}}
        (d / ".hydra" / "hydra.yaml").write_text(yaml.safe_dump(choices))
    rows = ["frame,step,episode_reward,success_rate"]
    rows += [f"{f},{f // 2},0.0,{s}" for f, s in zip(FRAMES, success, strict=True)]
    (d / "eval.csv").write_text("\n".join(rows) + "\n")
    return d


@pytest.fixture()
def sweep(tmp_path):
    # seed means: rot 0.5, 0.6, 0.9 (20k) ...; ot first reaches 0.9 at 80k; bc never
    _run(tmp_path, "rot", 1, [0.4, 0.5, 0.8, 1.0, 1.0])
    _run(tmp_path, "rot", 2, [0.6, 0.7, 1.0, 1.0, 1.0])
    _run(tmp_path, "ot", 1, [0.0, 0.1, 0.3, 0.8, 0.9])
    _run(tmp_path, "ot", 2, [0.0, 0.2, 0.4, 0.6, 0.95])
    _run(tmp_path, "bc_ot", 1, [0.5, 0.5, 0.5, 0.5, 0.5])
    _bc_run(tmp_path, 1, [0.6, 0.95])  # BC reaches 0.95 offline: no online frames, not ranked
    return tmp_path


def _bc_run(root, seed, success):
    d = _run(root, "unused", seed, [0.0] * len(FRAMES), with_hydra=False)
    cfg = yaml.safe_load((d / ".hydra" / "config.yaml").read_text())
    (d / ".hydra" / "config.yaml").write_text(yaml.safe_dump({**cfg, "bc_steps": 2000}))
    rows = ["frame,step,episode_reward,success_rate"]
    rows += [f"0,{1000 * (i + 1)},0.0,{s}" for i, s in enumerate(success)]
    (d / "eval.csv").write_text("\n".join(rows) + "\n")


def test_aggregate_and_table(sweep):
    runs = [plotting.load_run(p) for p in plotting.find_runs([sweep])]
    assert sorted({r.method for r in runs}) == ["bc", "bc_ot", "ot", "rot"]
    curves = plotting.aggregate(runs)
    frames, mean, std = curves[("drawer_close", "rot")]
    np.testing.assert_allclose(mean, [0.5, 0.6, 0.9, 1.0, 1.0])
    np.testing.assert_allclose(std, [0.1, 0.1, 0.1, 0.0, 0.0], atol=1e-12)
    frames, mean, _ = curves[("drawer_close", "bc")]
    assert frames.tolist() == [0] and mean.tolist() == [0.95]  # the last BC eval
    expert = {"drawer_close": 1.0}
    (row,) = plotting.speedup_table(curves, expert, 0.9)
    assert row["frames"] == "20000" and row["second"] == "ot"
    assert row["second_frames"] == "80000" and row["speedup"] == "4.00"
    # if no other method gets there, the speedup is a lower bound
    without_ot = {k: v for k, v in curves.items() if k[1] != "ot"}
    (row,) = plotting.speedup_table(without_ot, expert, 0.9)
    assert row["second"] == "bc_ot" and row["second_frames"] == ">80000"
    assert row["speedup"] == ">4.00"
    # a negative expert score (a cost: Reacher's return) has no fraction to reach
    assert plotting.speedup_table(curves, {"drawer_close": -3.8}, 0.9) == []
    summary = plotting.method_summary(curves, {"drawer_close": -3.8}, 0.9)
    rot_row = next(x for x in summary.splitlines() if x.startswith("| drawer_close | ROT |"))
    assert rot_row.split(" | ")[3] == "n/a"
    assert plotting.fraction_target(-3.8, 0.9) is None
    assert plotting.fraction_target(0.0, 0.9) is None
    assert plotting.fraction_target(2.0, 0.9) == 0.9 * 2.0


def test_plot_script_writes_png_and_table(sweep, tmp_path):
    out = tmp_path / "curves.png"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "plot.py"), str(sweep), "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "expert success_rate: {'drawer_close': 1.0}" in proc.stdout  # from the shipped demos
    assert "| drawer_close | rot | 20000 | ot | 80000 | 4.00 |" in proc.stdout
    # every method: seeds, frames to 90%, first / last (frame) / best seed-mean eval
    assert "| drawer_close | ROT | 2 | 20000 | 0.50 ± 0.10 | 1.00 ± 0.00 (80000) | 1.00 |" in (
        proc.stdout
    )
    assert "| drawer_close | OT | 2 | 80000 | 0.00 ± 0.00 |" in proc.stdout
    assert "| drawer_close | BC | 1 | offline | 0.95 ± 0.00 |" in proc.stdout
    assert "| drawer_close | BC+OT | 1 | >80000 | 0.50 ± 0.00 |" in proc.stdout


def test_bad_paths_and_metric(tmp_path, sweep):
    with pytest.raises(FileNotFoundError, match="no eval.csv"):
        plotting.find_runs([_empty(tmp_path)])
    with pytest.raises(FileNotFoundError, match="neither a run directory"):
        plotting.find_runs([tmp_path / "missing"])
    run = plotting.find_runs([sweep])[0]
    with pytest.raises(ValueError, match="no 'return' column"):
        plotting.load_run(run, "return")


def _empty(root):
    d = root / "nothing_here"
    d.mkdir()
    return d


def test_tidy_keeps_the_runs_an_earlier_file_holds(tmp_path):
    """``write_tidy(keep=...)``: runs whose directories are gone come from the earlier tidy CSV,
    a run in both from its directory; the result reads back run for run."""
    import csv

    from rot.analysis import tidy

    first, second = tmp_path / "first", tmp_path / "second"
    _run(first, "rot", 1, [0.4, 0.5, 0.8, 1.0, 1.0])
    _run(first, "ot", 1, [0.0, 0.1, 0.3, 0.8, 0.9])
    earlier = tmp_path / "earlier.csv"
    assert tidy.write_tidy([first], earlier) == 2
    _run(second, "rot", 1, [0.4, 0.6, 0.6, 0.6, 0.6])  # rerun: this one wins
    _run(second, "rot", 2, [0.6, 0.7, 1.0, 1.0, 1.0])
    out = tmp_path / "evals.csv"
    assert tidy.write_tidy([second], out, keep=earlier) == 3
    runs = {(r.method, r.seed): r for r in tidy.load_tidy(out)}
    assert sorted(runs) == [("ot", 1), ("rot", 1), ("rot", 2)]
    np.testing.assert_allclose(runs["rot", 1].values, [0.4, 0.6, 0.6, 0.6, 0.6])
    np.testing.assert_allclose(runs["ot", 1].values, [0.0, 0.1, 0.3, 0.8, 0.9])
    with open(out) as f:
        assert len(list(csv.DictReader(f))) == 3 * len(FRAMES)
    assert tidy.write_tidy([second], out, keep=out) == 3  # in place: the file is its own keep
    before = out.read_bytes()

    def killed(self, rows):  # a kill while the rows are written
        raise KeyboardInterrupt

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(csv.DictWriter, "writerows", killed)
        with pytest.raises(KeyboardInterrupt):
            tidy.write_tidy([first], out, keep=out)
    assert out.read_bytes() == before  # the file is whole: the new one is written aside first
    bad = tmp_path / "bad.csv"
    bad.write_text("group,method,suite,task,seed,first_update_frame,frame,episode_reward\n")
    with pytest.raises(ValueError, match="columns"):
        tidy.write_tidy([second], out, keep=bad)
