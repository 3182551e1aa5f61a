"""A killed run continues from its last checkpoint exactly: same curves as an uninterrupted run,
no duplicated or missing log rows; the episode store; run-dir resolution."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from tiny import TINY as TINY_BASE

from rot.data.episode import Episode
from rot.data.episode_store import EpisodeStore
from rot.training import checkpoint, resume
from rot.training.trainer import Trainer

ROOT = Path(__file__).resolve().parents[1]
CFGS = str(ROOT / "cfgs")
TINY = [
    *TINY_BASE,
    "method=ot",  # random init: no BC checkpoint needed; OT rewarder state is exercised
]


def _cfg(*extra):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", [*TINY, *extra])


def _rows(path, drop_time=True):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if drop_time:  # wall-clock columns differ between any two runs
        rows = [{k: v for k, v in r.items() if not k.startswith("time/")} for r in rows]
    return rows


RUN = [
    "num_seed_frames=252",
    "num_train_frames=1260",
    "eval_every_frames=378",
    "save_every_frames=252",
]


@pytest.mark.parametrize(
    "ring",
    [
        [],
        # 200 slots, episodes of 64: the episode after the checkpoint overwrites one the
        # checkpoint lists, so its file must outlive the overwrite until the next save
        ["replay_buffer_size=200"],
    ],
    ids=["replay_never_full", "replay_overwrites_after_the_checkpoint"],
)
def test_interrupted_run_resumes_exactly(tmp_path, monkeypatch, ring):
    ref_dir, run_dir = tmp_path / "ref", tmp_path / "run"
    Trainer(_cfg(*RUN, *ring), ref_dir).train()

    trainer = Trainer(_cfg(*RUN, *ring), run_dir)
    saves, real_save, real_end = [], trainer.save, trainer._end_episode

    def save():
        saves.append(trainer.frame)
        return real_save()

    def end_episode(episode):
        real_end(episode)  # logs a row and writes an episode file after the checkpoint ...
        if len(saves) >= 3:
            raise KeyboardInterrupt  # ... then the run dies

    monkeypatch.setattr(trainer, "save", save)
    monkeypatch.setattr(trainer, "_end_episode", end_episode)
    with pytest.raises(KeyboardInterrupt):
        trainer.train()
    killed_at = saves[-1]
    assert 0 < killed_at < 1260
    assert len(_rows(run_dir / "train.csv")) > killed_at // 126  # a row past the checkpoint

    ckpt = run_dir / "checkpoints" / "last"
    listed = [k[0] for k in checkpoint.load(ckpt)["store"]["kept"]]
    if ring:  # the episode after the checkpoint pushed one the checkpoint lists out of the ring
        assert trainer.store.kept[0][0] > listed[0]
    resumed = Trainer(_cfg(*RUN, *ring), run_dir, resume_from=ckpt)
    assert resumed.frame == killed_at and resumed.episode == killed_at // 126
    if not ring:
        assert len(resumed.replay) == len(trainer.replay) - 63  # the extra one is not replayed
    resumed.train()
    assert _rows(run_dir / "eval.csv") == _rows(ref_dir / "eval.csv")
    assert _rows(run_dir / "train.csv") == _rows(ref_dir / "train.csv")
    assert sorted(p.name for p in (run_dir / "episodes").glob("*.npz")) == sorted(
        p.name for p in (ref_dir / "episodes").glob("*.npz")
    )
    assert _stems(run_dir / "episodes") == [k[0] for k in resumed.store.kept]  # no leak


def test_resuming_a_finished_run_does_nothing(tmp_path):
    run_dir = tmp_path / "run"
    first = Trainer(_cfg(*RUN), run_dir).train()
    rows = _rows(run_dir / "eval.csv", drop_time=False)
    again = Trainer(_cfg(*RUN), run_dir, resume_from=run_dir / "checkpoints" / "last").train()
    assert again == first and _rows(run_dir / "eval.csv", drop_time=False) == rows


def test_a_run_resumed_past_its_budget_still_ends_on_a_final_eval(tmp_path):
    """Killed after its last checkpoint but before the final eval, or resumed with a smaller
    num_train_frames: the final eval is run at the checkpoint's frame and logged, once."""
    run_dir, ckpt = tmp_path / "run", tmp_path / "run" / "checkpoints" / "last"
    Trainer(_cfg(*RUN[:1], "num_train_frames=630", *RUN[2:]), run_dir).train()
    rows = _rows(run_dir / "eval.csv")
    smaller = [*RUN[:1], "num_train_frames=504", *RUN[2:], "final_eval_episodes=2"]
    metrics = Trainer(_cfg(*smaller), run_dir, resume_from=ckpt).train()
    after = _rows(run_dir / "eval.csv")
    assert after[:-1] == rows and after[-1]["frame"] == rows[-1]["frame"]
    assert float(after[-1]["num_episodes"]) == 2 == metrics["eval/num_episodes"]
    Trainer(_cfg(*smaller), run_dir, resume_from=ckpt).train()  # it has its final eval now
    assert _rows(run_dir / "eval.csv") == after


@pytest.mark.slow  # 41 s; the exact resume in one process: test_interrupted_run_resumes_exactly
def test_sigkill_then_rerun_the_same_command(tmp_path):
    run_dir = tmp_path / "run"
    cmd = [
        sys.executable,
        str(ROOT / "scripts" / "train_rot.py"),
        *TINY,
        "num_seed_frames=252",
        "num_train_frames=3024",
        "eval_every_frames=504",
        "save_every_frames=252",
        f"hydra.run.dir={run_dir}",
    ]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    ckpts = run_dir / "checkpoints"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if ckpts.is_dir() and len([p for p in ckpts.iterdir() if p.name.isdigit()]) >= 4:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {int(p.name) for p in ckpts.iterdir() if p.name.isdigit()}
    assert max(before) < 3024

    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "resumed from" in done.stdout
    evals = [int(r["frame"]) for r in _rows(run_dir / "eval.csv")]
    assert evals == [0, 504, 1008, 1512, 2016, 2520, 3024]  # none missing, none twice
    episodes = [int(float(r["episode"])) for r in _rows(run_dir / "train.csv")]
    assert episodes == list(range(1, 25))  # 24 episodes of 126 frames, each logged once


def _episode(t, value):
    return Episode(
        features=np.full((t + 1, 3), value, np.float32),
        pixels=None,
        actions=np.zeros((t, 2), np.float32),
        env_rewards=np.zeros(t, np.float32),
        successes=np.zeros(t, bool),
        rewards=np.full(t, value, np.float32),
    )


def _stems(folder):
    return sorted(int(p.stem) for p in folder.glob("*.npz") if p.name[0] != ".")


def test_episode_store_prunes_what_the_ring_overwrote(tmp_path):
    store = EpisodeStore(tmp_path, capacity=10)
    for i in range(4):  # 4 slots each: episodes 0.. are overwritten once 3 newer ones exist
        store.add(i, _episode(3, float(i)), head=(4 * i) % 10)
    store.prune()  # a save
    assert [k[0] for k in store.kept] == [1, 2, 3]
    assert _stems(tmp_path) == [1, 2, 3]
    back = store.load(2)
    np.testing.assert_array_equal(back.rewards, np.full(3, 2.0, np.float32))
    store.keep_only(1)
    assert _stems(tmp_path) == [1]


def test_episode_store_keeps_overwritten_files_until_the_next_save(tmp_path):
    """The files the last checkpoint lists outlive the ring's overwrite until :meth:`prune`
    (after the next save), and a resume deletes what its checkpoint does not list."""

    def run(folder, saves):
        store = EpisodeStore(folder, capacity=10)
        for i in range(5):  # 4 slots each: 3 pushes 0 out of the ring, 4 pushes 1 out
            store.add(i, _episode(3, float(i)), head=(4 * i) % 10)
            if i in saves:
                saves[i] = store.state_dict()  # a checkpoint ...
                store.prune()  # ... then what it does not list goes
        return store

    # killed after episode 4, the last save after episode 2: its replay needs 0 and 1
    saves = {2: None}
    store = run(tmp_path / "a", saves)
    assert [k[0] for k in saves[2]["kept"]] == [0, 1, 2]
    assert [k[0] for k in store.kept] == [2, 3, 4]
    assert _stems(tmp_path / "a") == [0, 1, 2, 3, 4]
    (tmp_path / "a" / ".0000005.tmp.npz").write_bytes(b"")  # a write the kill cut off
    resumed = EpisodeStore(tmp_path / "a", capacity=10)
    resumed.load_state_dict(saves[2])
    resumed.keep_only(2)
    assert _stems(tmp_path / "a") == [0, 1, 2] and not list((tmp_path / "a").glob(".*"))
    np.testing.assert_array_equal(resumed.load(0).rewards, np.zeros(3, np.float32))

    # saves after episodes 2 and 4: the second lists 2, 3, 4, so 0 and 1 go
    saves = {2: None, 4: None}
    run(tmp_path / "b", saves)
    assert _stems(tmp_path / "b") == [2, 3, 4]

    # killed after the save of episode 4 was written, before its prune: a resume deletes 0, 1
    store = run(tmp_path / "c", {2: None})
    resumed = EpisodeStore(tmp_path / "c", capacity=10)
    resumed.load_state_dict(store.state_dict())
    resumed.keep_only(4)
    assert _stems(tmp_path / "c") == [2, 3, 4]


def test_a_missing_episode_file_is_one_clear_error(tmp_path):
    from rot.errors import MissingFileError

    store = EpisodeStore(tmp_path, capacity=10)
    store.add(0, _episode(3, 0.0), head=0)
    store.path(0).unlink()
    with pytest.raises(MissingFileError, match="episode file the checkpoint lists is missing"):
        store.load(0)


def test_run_dir_resolution(tmp_path):
    cfg = _cfg()
    fresh = tmp_path / "20260101_000000_ot_s1"
    assert resume.resolve(cfg, fresh, "ot") == (fresh, None)
    done = tmp_path / "20250101_000000_ot_s1"
    (done / "checkpoints" / "last").mkdir(parents=True)
    (done / "checkpoints" / "last" / "state.pt").write_bytes(b"x")
    assert resume.resolve(cfg, done, "ot") == (done, done / "checkpoints" / "last")
    (fresh / ".hydra").mkdir(parents=True)
    (fresh / "train_rot.log").write_text("")  # Hydra's job log
    cfg.resume = True  # a new timestamped dir: continue the newest earlier ot/s1 run
    assert resume.resolve(cfg, fresh, "ot") == (done, done / "checkpoints" / "last")
    assert not fresh.exists()  # the Hydra dir of this start is removed
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        resume.resolve(cfg, tmp_path / "x_rot_s1", "rot")
    cfg.resume = False
    with pytest.raises(FileExistsError, match="already holds a run"):
        resume.resolve(cfg, done, "ot")


def test_a_run_dir_is_held_by_one_run_at_a_time(tmp_path):
    import re
    import socket

    from rot.errors import RunDirError

    me = f"{socket.gethostname()}:{os.getpid()}"
    live = tmp_path / "20260101_000000_ot_s1"
    with resume.hold(live):
        assert (live / resume.LOCK_FILE).read_text() == f"{me}\n"
        with pytest.raises(RunDirError, match=rf"in use by another run \({re.escape(me)}\)"):
            with resume.hold(live):  # a second open file: refused even in this process
                pass
    with resume.hold(live):  # freed at the end of the block
        pass
    # a live run's logs (no checkpoint yet: resolve would clear them), held by another process:
    # refused with its pid, and nothing of it is cleared; killed, it frees the dir
    for name in resume.LOG_FILES:
        (live / name).write_text("frame\n0\n")
    (live / "episodes").mkdir()
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys; from pathlib import Path; from rot.training import resume\n"
        f"with resume.hold(Path({str(live)!r})):\n"
        "    print('held', flush=True); sys.stdin.read()\n"
    )], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert holder.stdout.readline() == "held\n"
        theirs = re.escape(f"{socket.gethostname()}:{holder.pid}")
        with pytest.raises(RunDirError, match=rf"^{re.escape(str(live))} is in use by another "
                                              rf"run \({theirs}\); wait") as refused:  # fmt: skip
            with resume.claimed(_cfg(), live, "ot"):
                pass
        assert "\n" not in str(refused.value)
        assert all((live / name).read_text() == "frame\n0\n" for name in resume.LOG_FILES)
        assert (live / "episodes").is_dir()
        # the script, with other keys: refused before Hydra or the run writes the live config
        (live / ".hydra").mkdir()
        (live / ".hydra" / "config.yaml").write_text("num_train_frames: 1260\n")
        other = subprocess.run([sys.executable, str(ROOT / "scripts" / "train_rot.py"), *TINY,
                                "num_train_frames=999", f"hydra.run.dir={live}"],
                               capture_output=True, text=True, cwd=ROOT)  # fmt: skip
        assert other.returncode == 1
        who = f"{socket.gethostname()}:{holder.pid}"
        assert other.stderr.startswith(f"error: {live} is in use by another run ({who}); wait")
        assert (live / ".hydra" / "config.yaml").read_text() == "num_train_frames: 1260\n"
        assert sorted(p.name for p in (live / ".hydra").iterdir()) == ["config.yaml"]
    finally:
        holder.kill()
        holder.wait()
    with resume.claimed(_cfg(), live, "ot") as (run_dir, checkpoint):
        assert (run_dir, checkpoint) == (live, None)  # now cleared: a run that never saved
    assert not (live / "train.csv").exists()


def test_a_resume_clears_what_a_killed_save_left(tmp_path):
    """A kill during a checkpoint write leaves its temporary file; the run's next start, holding
    the dir, removes it (and the frame dir it was alone in), and keeps every whole checkpoint."""
    run = tmp_path / "run"
    ckpts = run / "checkpoints"
    for frame, files in {"500": ["state.pt"], "1000": ["state.pt.123.tmp"],
                         "1500": ["state.pt", "state.pt.456.tmp"]}.items():  # fmt: skip
        (ckpts / frame).mkdir(parents=True)
        for name in files:
            (ckpts / frame / name).write_bytes(b"x")
    os.symlink("1500", ckpts / "last")
    with resume.claimed(_cfg(), run, "ot") as (run_dir, checkpoint):
        assert (run_dir, checkpoint) == (run, ckpts / "last")
        kept = sorted(str(p.relative_to(ckpts)) for p in ckpts.glob("*/*"))
        assert kept == ["1500/state.pt", "500/state.pt", "last/state.pt"]
        assert sorted(p.name for p in ckpts.iterdir()) == ["1500", "500", "last"]


def test_resume_true_holds_the_earlier_run_it_continues(tmp_path):
    from rot.errors import RunDirError

    cfg = _cfg()
    cfg.resume = True
    done = tmp_path / "20250101_000000_ot_s1"
    (done / "checkpoints" / "last").mkdir(parents=True)
    (done / "checkpoints" / "last" / "state.pt").write_bytes(b"x")
    fresh = tmp_path / "20260101_000000_ot_s1"
    (fresh / ".hydra").mkdir(parents=True)
    (fresh / "train_rot.log").write_text("")  # Hydra's job log
    with resume.claimed(cfg, fresh, "ot") as (run_dir, checkpoint):
        assert (run_dir, checkpoint) == (done, done / "checkpoints" / "last")
        assert not fresh.exists()  # what its start made (Hydra's files, the lock) removed
        with pytest.raises(RunDirError, match="in use by another run"):
            with resume.hold(done):
                pass
    with resume.hold(done):
        pass


def test_resume_true_writes_the_config_that_continues_it_in_the_earlier_dir(tmp_path):
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf, open_dict

    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        full = compose("train_rot", [*TINY, "resume=true"], return_hydra_config=True)
    fresh, earlier = tmp_path / "20260101_000000_ot_s1", tmp_path / "20250101_000000_ot_s1"
    with open_dict(full):
        full.hydra.runtime.output_dir = str(fresh)
    cfg = OmegaConf.masked_copy(full, [k for k in full if k != "hydra"])
    HydraConfig.instance().set_config(full)
    try:
        resume.save_config(earlier, cfg)  # what trained() does once the resumed run is built
        saved = OmegaConf.load(earlier / ".hydra" / "hydra.yaml").hydra
        assert saved.runtime.output_dir == str(earlier)  # not the command's removed dir
        assert HydraConfig.get().runtime.output_dir == str(fresh)  # the job's own is untouched
        assert OmegaConf.load(earlier / ".hydra" / "config.yaml").resume is True
        assert sorted(p.name for p in (earlier / ".hydra").iterdir()) == [
            "config.yaml", "hydra.yaml", "overrides.yaml"]  # fmt: skip
    finally:
        HydraConfig.instance().cfg = None  # the next test's claimed() sees no Hydra job
