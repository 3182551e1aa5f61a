"""Multirun sweeps check (or make) their BC checkpoints before any job starts."""

import subprocess
import sys
import time
from pathlib import Path

from hydra import compose, initialize_config_dir
from tiny import TINY

from rot.launch import sweep
from rot.launch.sweep import job_overrides, pretrain_overrides

ROOT = Path(__file__).resolve().parents[1]
CFGS = str(ROOT / "cfgs")


def test_job_grid_and_the_overrides_bc_pretraining_takes():
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        cfg = compose("train_rot", return_hydra_config=True)
        cfg.hydra.overrides.task = ["method=rot,ot", "seed=1,2", "agent.hidden_dim=64"]
        jobs = job_overrides(cfg)
        base = compose("pretrain_bc")
    assert len(jobs) == 4 and ["method=ot", "seed=2", "agent.hidden_dim=64"] in jobs
    job = [
        "method=rdac",
        "seed=3",
        "agent.hidden_dim=64",
        "num_train_frames=9",
        "+bc_steps=7",
        "hydra.sweep.dir=/x",
        "~save_video",
    ]
    assert pretrain_overrides(job, base) == ["seed=3", "agent.hidden_dim=64", "bc_steps=7"]
    # keys whose pretrain_bc default is null are BC's too: its demos and where it writes
    job = ["demo_path=d.npz", "bc_checkpoint=w/bc.pt", "final_eval_episodes=5", "load_bc=true"]
    assert pretrain_overrides(job, base) == job[:3]


def _sweep(tmp_path, *extra):
    cmd = [
        sys.executable,
        str(ROOT / "scripts" / "train_rot.py"),
        "-m",
        "method=rot,ot",
        "seed=7",
        *TINY,
        "num_seed_frames=126",
        "num_train_frames=252",
        "+bc_steps=20",
        f"weights_dir={tmp_path / 'weights'}",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        *extra,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)


def test_sweep_stops_before_any_job_then_pretrains_missing_bc(tmp_path):
    bc = tmp_path / "weights" / "metaworld_features" / "drawer_close" / "seed7" / "bc.pt"
    proc = _sweep(tmp_path)
    assert proc.returncode != 0
    assert "1 BC checkpoint(s) this sweep needs do not exist" in proc.stderr
    assert "python scripts/pretrain_bc.py seed=7 device=cpu agent.hidden_dim=32" in proc.stderr
    assert not (tmp_path / "sweep" / "0_rot_drawer_close_s7").exists()  # no job started

    proc = _sweep(tmp_path, "pretrain_missing_bc=true")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert bc.is_file()
    assert (tmp_path / "sweep" / "bc" / "0_bc_drawer_close_features_s7" / "eval.csv").is_file()
    for job in ("0_rot_drawer_close_s7", "1_ot_drawer_close_s7"):
        assert (tmp_path / "sweep" / job / "eval.csv").is_file()


def test_sweeps_at_once_pretrain_a_checkpoint_once(tmp_path, monkeypatch):
    """Another process holds the checkpoint's lock, then writes it: ``pretrain_here`` waits for
    the lock and skips that checkpoint, and pretrains the one nobody made."""
    made, other = tmp_path / "w" / "a" / "bc.pt", tmp_path / "w" / "b" / "bc.pt"
    made.parent.mkdir(parents=True)
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import fcntl, sys, time\n"
         f"f = open({str(made) + '.lock'!r}, 'a'); fcntl.flock(f, fcntl.LOCK_EX)\n"
         "print('locked', flush=True); time.sleep(1.0)\n"
         f"open({str(made)!r}, 'w').write('x')\n"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert holder.stdout.readline().strip() == "locked"
    calls = []
    monkeypatch.setattr(sweep, "pretrain_job", lambda o, d, e: calls.append(e))
    start = time.monotonic()
    sweep.pretrain_here([(["seed=1"], "d1", str(made)), (["seed=2"], "d2", str(other))])
    assert time.monotonic() - start > 0.5  # it waited for the holder
    assert holder.wait(timeout=10) == 0
    assert calls == [str(other)]
