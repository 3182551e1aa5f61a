"""Studies as data (``rot/launch/study.py``): the YAML's checks, the missing runs and their
multiruns by
hand, the shipped study files, ``report`` through ``scripts/plot.py`` with a study's ``report:``
options, and a tiny study run, resumed, tidied and reported end to end."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rot.errors import ConfigError, UserError
from rot.launch.study import (
    PLOT,
    STUDIES,
    RunSpec,
    Study,
    batches,
    missing,
    multirun_command,
    plot_command,
    report,
)

ROOT = Path(__file__).resolve().parents[1]
BASE = {
    "name": "s",
    "suite": "metaworld",
    "tasks": ["drawer_close", "hammer"],
    "seeds": [1, 2],
    "frames": 504,
    "arms": {"rot": ["method=rot"], "ibrl": ["method=rot", "agent.ibrl_act=hard"]},
}


def test_study_checks_its_keys_once():
    s = Study.from_dict(BASE)
    assert s.frames == {"drawer_close": 504, "hammer": 504}
    for bad, match in [
        ({"methods": []}, "unknown keys \\['methods'\\]"),
        ({"frames": {"hammer": 10}}, "'frames' must be a positive integer or one per task"),
        ({"frames": 0}, "'frames' must be"),
        ({"arms": {"a/b": []}}, "'arms' must name groups"),
        ({"per_task": {"door_open": ["x=1"]}}, "'per_task' names tasks not in 'tasks'"),
    ]:
        with pytest.raises(ConfigError, match=match):
            Study.from_dict({**BASE, **bad})
    for bad in (["--profile"], ["--out", "/abs.png"], ["--profile=../up.png"], "--ours rot"):
        with pytest.raises(ConfigError, match="'report'"):
            Study.from_dict({**BASE, "report": bad})
    with pytest.raises(ConfigError, match="'seeds' is missing"):
        Study.from_dict({k: v for k, v in BASE.items() if k != "seeds"})
    with pytest.raises(ConfigError, match="no study 'nope'"):
        Study.load("nope")


def test_missing_runs_and_their_multiruns_by_hand(tmp_path):
    study = Study.from_dict(
        {**BASE, "frames": {"drawer_close": 504, "hammer": 756}, "per_task": {"hammer": ["x=1"]}}
    )
    assert [r.name for r in study.runs()][:3] == [
        "drawer_close_rot_s1", "drawer_close_rot_s2", "hammer_rot_s1",
    ]  # fmt: skip
    evals = tmp_path / "evals.csv"
    with evals.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["group", "method", "suite", "task", "seed", "frame"])
        w.writerow(["rot", "rot", "metaworld", "hammer", 2, 0])
        w.writerow(["ibrl", "rot", "metaworld", "drawer_close", 1, 0])
    todo = missing(study, evals)
    assert RunSpec("rot", "hammer", 2) not in todo and len(todo) == 6
    # rot: drawer_close seeds 1-2 (504 frames), hammer seed 1 (756, its own keys); ibrl likewise
    assert batches(study, todo) == [
        ("rot", ["drawer_close"], [1, 2]),
        ("rot", ["hammer"], [1]),
        ("ibrl", ["drawer_close"], [2]),
        ("ibrl", ["hammer"], [1, 2]),
    ]
    same = Study.from_dict(BASE)  # one budget: both tasks in one grid
    assert batches(same, same.runs()) == [
        ("rot", ["drawer_close", "hammer"], [1, 2]),
        ("ibrl", ["drawer_close", "hammer"], [1, 2]),
    ]
    cmd = multirun_command(study, "ibrl", ["hammer"], [1, 2], tmp_path, ROOT, ["hydra/launcher=x"])
    assert cmd[1:3] == [str(ROOT / "scripts" / "train_rot.py"), "-m"]
    for item in ("task=hammer", "seed=1,2", "num_train_frames=756", "x=1", "agent.ibrl_act=hard",
                 "pretrain_missing_bc=true", "hydra/launcher=x",
                 f"hydra.sweep.dir={tmp_path / 'sweep'}",
                 "hydra.sweep.subdir=${task.name}_ibrl_s${seed}"):  # fmt: skip
        assert item in cmd, item


def test_blocks_run_every_arm_of_a_task_and_seed_together_and_tidy_whole_blocks(tmp_path):
    study = Study.from_dict({**BASE, "seeds": [1, 2, 3], "blocks": 2})
    assert [r.name for r in study.runs()][:6] == [
        "drawer_close_rot_s1", "drawer_close_rot_s2", "drawer_close_ibrl_s1",
        "drawer_close_ibrl_s2", "drawer_close_rot_s3", "drawer_close_ibrl_s3",
    ]  # fmt: skip
    assert batches(study, study.runs())[:4] == [
        ("rot", ["drawer_close"], [1, 2]),
        ("ibrl", ["drawer_close"], [1, 2]),
        ("rot", ["drawer_close"], [3]),
        ("ibrl", ["drawer_close"], [3]),
    ]
    todo = [r for r in study.runs() if r != RunSpec("rot", "drawer_close", 1)]
    assert batches(study, todo)[:2] == [
        ("rot", ["drawer_close"], [2]),
        ("ibrl", ["drawer_close"], [1, 2]),
    ]
    runs = {("rot", "hammer", 1), ("ibrl", "hammer", 1), ("rot", "hammer", 2)}
    assert study.whole_blocks(runs) == {("rot", "hammer", 1), ("ibrl", "hammer", 1)}
    for bad in (0, "2", True):
        with pytest.raises(ConfigError, match="'blocks' must be an integer >= 1"):
            Study.from_dict({**BASE, "blocks": bad})


def test_every_study_file_loads_and_names_task_configs():
    """Every benchmarks/studies YAML: it loads, is named after its file, and names task configs
    that exist; a converted study (``report:``) has its results folder with an evals.csv."""
    files = sorted(STUDIES.glob("*.yaml"))
    assert len(files) >= 20
    for path in files:
        study = Study.load(path.stem)
        assert study.name == path.stem
        assert (ROOT / "cfgs" / "suite" / f"{study.suite}.yaml").is_file(), path.stem
        for task in study.tasks:
            assert (ROOT / "cfgs" / "task" / f"{task}.yaml").is_file(), (path.stem, task)
        if study.report is not None:
            assert (ROOT / "benchmarks" / "results" / study.name / "evals.csv").is_file()


def tiny_evals(path: Path, groups=("rot", "ibrl")) -> None:
    """A tidy evals.csv (rot/analysis/tidy.py) of two groups x two seeds on one task, 4 evals
    each."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["group", "method", "suite", "task", "seed", "first_update_frame", "frame",
                    "success_rate", "success_rate_strict", "episode_reward"])  # fmt: skip
        for g, lift in zip(groups, (0.2, 0.0), strict=True):
            for seed in (1, 2):
                for i, frame in enumerate((0, 2500, 5000, 7500)):
                    v = min(1.0, 0.3 + lift * i + 0.05 * seed)
                    w.writerow([g, "rot", "metaworld", "drawer_close", seed, 2500, frame, v, v, v])


def test_report_command_of_a_study_with_report_options(tmp_path, monkeypatch):
    """``report:``: plot.py is run in the results folder with the study's options (file options in
    the study folder), its stdout is table.md; ``to`` writes elsewhere and reads the same CSV."""
    import subprocess as sp

    study = Study.from_dict(
        {**BASE, "report": ["--reference", "rot", "--profile", "profiles.png", "--reps=10"]}
    )
    assert plot_command(study, "s/evals.csv") == [
        sys.executable, str(PLOT), "s/evals.csv", "--out", "s/curves.png",
        "--reference", "rot", "--profile", "s/profiles.png", "--reps=10",
    ]  # fmt: skip
    moved = Study.from_dict({**BASE, "report": ["--out=c.png", "--ours", "ibrl"]})
    assert plot_command(moved, "e")[3:] == ["--out", "s/c.png", "--ours", "ibrl"]
    results = tmp_path / "results"
    tiny_evals(results / "s" / "evals.csv")
    calls = []

    def fake_run(cmd, cwd, env, stdout):
        calls.append((cmd, Path(cwd)))
        return sp.CompletedProcess(cmd, 0, stdout=b"the table\n")

    monkeypatch.setattr("rot.launch.study.subprocess.run", fake_run)
    assert report(study, results) == results / "s" / "table.md"
    assert (results / "s" / "table.md").read_bytes() == b"the table\n"
    assert calls[-1] == (plot_command(study, "s/evals.csv"), results)
    other = tmp_path / "other"
    assert report(study, results, to=other) == other / "s" / "table.md"
    assert calls[-1] == (plot_command(study, str((results / "s" / "evals.csv").resolve())), other)
    monkeypatch.setattr(
        "rot.launch.study.subprocess.run", lambda cmd, **kw: sp.CompletedProcess(cmd, 2, stdout=b"")
    )
    with pytest.raises(UserError, match="plot.py exited 2"):
        report(study, results)


def test_report_runs_plot_with_the_report_options(tmp_path):
    """The real plot.py on a tiny CSV (few bootstrap resamples): the table names the figures in
    the study folder, ``--reference`` and ``--profile`` took effect; without ``report:`` the
    ranking table as before."""
    results = tmp_path / "results"
    tiny_evals(results / "s" / "evals.csv")
    options = ["--reference", "ibrl", "--profile", "profiles.png", "--reps", "20"]
    table = report(Study.from_dict({**BASE, "report": options}), results).read_text()
    assert table.startswith(
        "4 runs; expert success_rate: {'drawer_close': 1.0}; curves: s/curves.png"
    )
    assert "P(method > ibrl)" in table and "performance profiles: s/profiles.png" in table
    assert (results / "s" / "curves.png").is_file() and (results / "s" / "profiles.png").is_file()
    plain = Study.from_dict({**BASE, "tasks": ["drawer_close"], "frames": 504})
    table = report(plain, results, reps=20).read_text()
    assert table.startswith("# s: 4 runs\n") and "last-3 IQM" in table


@pytest.mark.parametrize("every_arm", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_shipped_study_files_load_and_compose(every_arm):
    """Every committed study: it loads, and its last arm's overrides (slow: each arm's) compose
    with train_rot (81 arms, 0.4 s a compose)."""
    from hydra import compose, initialize_config_dir

    files = sorted(STUDIES.glob("*.yaml"))
    assert {"levers_pilot", "paper_table"} <= {p.stem for p in files}
    with initialize_config_dir(config_dir=str(ROOT / "cfgs"), version_base="1.3"):
        for path in files:
            study = Study.load(path.stem)
            arms = list(study.arms.items())
            for arm, overrides in arms if every_arm else arms[-1:]:
                for task in study.tasks[:1]:
                    extra = [*study.common, *study.per_task.get(task, []), *overrides]
                    where = [f"suite={study.suite}", f"obs_type={study.obs_type}", f"task={task}"]
                    cfg = compose("train_rot", [*where, *extra])
                    assert cfg.task.name == task, (path.stem, arm)


@pytest.mark.slow
def test_a_tiny_study_runs_resumes_tidies_and_reports(tmp_path):
    import yaml

    study_file = tmp_path / "tiny_study.yaml"
    results = tmp_path / "results"
    study_file.write_text(
        yaml.safe_dump(
            {
                "name": "tiny_study",
                "suite": "metaworld",
                "tasks": ["drawer_close"],
                "seeds": [1, 2],
                "frames": 504,
                "common": [
                    "device=cpu",
                    "agent.hidden_dim=16",
                    "agent.feature_dim=8",
                    "batch_size=8",
                    "num_eval_episodes=1",
                    "use_tensorboard=false",
                    "num_seed_frames=252",
                    "eval_every_frames=126",
                    "+bc_steps=20",
                    "+eval_every_steps=20",
                ],  # fmt: skip
                "arms": {"rot": ["method=rot"], "ema": ["method=rot", "agent.eval_actor=ema"]},
                "split": {"ema": ["live_", "ema_live"]},
            }
        )
    )
    out = tmp_path / "out"

    def study(command, *options):
        cmd = [sys.executable, "-m", "rot.launch.study", command, str(study_file), *options,
               "--out", str(out), "--results", str(results)]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=900)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
        return proc.stdout + proc.stderr

    assert "4 of 4 runs missing" in study("missing")
    log = study("run", "--launcher", "basic")
    assert "0 of 4 runs done; 4 to run" in log and "4 of 4 runs through" in log
    for name in ("drawer_close_rot_s1", "drawer_close_ema_s2"):
        assert (out / "sweep" / name / "eval.csv").is_file()
    assert "6 runs ->" in study("tidy")  # the ema directories give two runs each (split)
    with (results / "tiny_study" / "evals.csv").open() as f:
        groups = {(r["group"], r["seed"]) for r in csv.DictReader(f)}
    assert groups == {(g, s) for g in ("rot", "ema", "ema_live") for s in ("1", "2")}
    # the live column of the EMA arm is the plain run: the same training, the same eval episodes
    assert "0 of 4 runs missing" in study("missing")
    assert "4 of 4 runs done; 0 to run" in study("run", "--launcher", "basic")
    study("report")
    table = (results / "tiny_study" / "table.md").read_text()
    assert table.startswith("# tiny_study: 6 runs\n") and "last-3 IQM" in table
    # blocks: a (task, seed) whose arms did not all finish is not tidied (rerun whole)
    raw = yaml.safe_load(study_file.read_text())
    study_file.write_text(yaml.safe_dump({**raw, "blocks": 1}))
    (out / "sweep" / "drawer_close_ema_s2" / "eval.csv").unlink()  # as if cut short
    (results / "tiny_study" / "evals.csv").unlink()
    assert "3 runs ->" in study("tidy")  # seed 1's block: rot and ema; seed 2's is not whole
    with (results / "tiny_study" / "evals.csv").open() as f:
        seeds = {(r["group"], r["seed"]) for r in csv.DictReader(f)}
    assert seeds == {("rot", "1"), ("ema", "1"), ("ema_live", "1")}


def test_local_run_refills_each_slot_as_soon_as_a_run_ends(tmp_path, monkeypatch):
    """With ``jobs=2``, each run is a batch of its own and starts as soon as a slot is free: when
    seed 2 ends, the next run (ibrl seed 1) starts while seed 1 of the same multirun is still
    going, and no more than two runs are ever going. A run starts beside another only once the
    other's job has started (its BC pretraining is over): a run directory left from an earlier
    session does not count. A failed run is counted."""
    import os

    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1, 2, 3], "blocks": 2})
    log = tmp_path / "log"
    old = tmp_path / "sweep" / "drawer_close_rot_s3"  # a killed run of an earlier session
    _finished_run_dir(old, 504, 126)
    os.utime(old / ".hydra" / "config.yaml", (1e9, 1e9))
    started: list[tuple[str, list[str], list[int]]] = []

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        started.append((arm, tasks, seeds))
        tag = f"{arm}{''.join(map(str, seeds))}"
        dirs = [str(out / "sweep" / f"{tasks[0]}_{arm}_s{s}") for s in seeds]
        script = (
            "import os, sys, time\n"
            f"open({str(log)!r}, 'a').write(f'{tag} begin {{time.monotonic()}}\\n')\n"
            "time.sleep(0.3)\n"  # the sweep callback pretraining BC
            f"for d in {dirs!r}: os.makedirs(d + '/.hydra', exist_ok=True); "
            "open(d + '/.hydra/config.yaml', 'w').write('num_train_frames: 504')\n"
            f"open({str(log)!r}, 'a').write(f'{tag} start {{time.monotonic()}}\\n')\n"
            f"time.sleep({3.0 if tag == 'rot1' else 0.5})\n"
            f"open({str(log)!r}, 'a').write(f'{tag} end {{time.monotonic()}}\\n')\n"
            f"sys.exit({int(tag == 'ibrl3')})\n"
        )
        return [sys.executable, "-c", script]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    failed = study_mod.run(study, tmp_path, tmp_path, [], results=tmp_path / "r", jobs=2)
    assert failed == 1
    arms_seeds = [(a, s[0]) for a, _, s in started]
    assert arms_seeds == [("rot", 1), ("rot", 2), ("ibrl", 1), ("ibrl", 2), ("rot", 3), ("ibrl", 3)]
    t = {}
    for line in log.read_text().split("\n")[:-1]:
        tag, what, when = line.split()
        t[(tag, what)] = float(when)
    assert t[("rot2", "end")] <= t[("ibrl1", "begin")] < t[("rot1", "end")]  # seed 2's slot
    for tag in ["rot2", "ibrl1", "ibrl2", "rot3", "ibrl3"]:
        going = [o for o in ["rot1", "rot2", "ibrl1", "ibrl2", "rot3", "ibrl3"] if o != tag
                 and t[(o, "begin")] <= t[(tag, "begin")] < t[(o, "end")]]  # fmt: skip
        assert len(going) <= 1, (tag, going)
        assert all(t[(o, "start")] <= t[(tag, "begin")] for o in going)  # after their BC
    assert t[("rot3", "start")] <= t[("ibrl3", "begin")]  # rot3's old directory did not count


def test_pool_slots_are_shared_by_descriptor_and_by_process_and_freed_when_a_holder_dies(
    tmp_path,
):
    import subprocess
    import time

    from rot.launch.study import Pool

    pool = Pool(tmp_path / "pool", 2)
    every = pool.take(5)  # more than the pool has: all of it
    assert every is not None and len(every) == 2
    Pool.give_back(every)
    a = pool.take(1)
    assert a is not None and len(a) == 1
    assert pool.take(2) is None  # one slot left: none taken
    b = pool.take(1)  # a descriptor of its own: the same process does not share a slot
    assert b is not None and len(b) == 1
    assert pool.take(1) is None
    Pool.give_back(a + b)
    # another process holds one slot; killed, it frees it
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, os, time\n"
        f"fd = os.open({str(tmp_path / 'pool' / 'slot0')!r}, os.O_RDWR)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\nprint('held', flush=True)\ntime.sleep(60)\n"
    )], stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert holder.stdout.readline() == "held\n"
        assert pool.take(2) is None and (one := pool.take(1)) is not None
        Pool.give_back(one)
    finally:
        holder.kill()
        holder.wait()
    time.sleep(0.1)
    both = pool.take(2)
    assert both is not None and len(both) == 2
    Pool.give_back(both)
    with pytest.raises(UserError, match="pool must be >= 1, got 0"):
        Pool(tmp_path / "pool", 0)


def test_a_run_waits_for_a_pool_slot_that_another_runner_holds(tmp_path, monkeypatch):
    """Two jobs, but a pool of one slot, held by another runner for a while: the first run
    begins once that runner frees it, and the two runs never overlap."""
    import threading
    import time

    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1, 2], "arms":
                             {"rot": ["method=rot"]}})  # fmt: skip
    log = tmp_path / "log"

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        tag = f"{arm}{seeds[0]}"
        d = str(out / "sweep" / f"{tasks[0]}_{arm}_s{seeds[0]}")
        script = (
            "import os, time\n"
            f"os.makedirs({d!r} + '/.hydra', exist_ok=True)\n"
            f"open({d!r} + '/.hydra/config.yaml', 'w').write('num_train_frames: 504')\n"
            f"open({str(log)!r}, 'a').write(f'{tag} begin {{time.monotonic()}}\\n')\n"
            "time.sleep(0.4)\n"
            f"open({str(log)!r}, 'a').write(f'{tag} end {{time.monotonic()}}\\n')\n"
        )
        return [sys.executable, "-c", script]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    pool = study_mod.Pool(tmp_path / "pool", 1)
    other = pool.take(1)  # another runner's run
    assert other is not None
    freed = []

    def free_later():
        time.sleep(1.0)
        freed.append(time.monotonic())
        study_mod.Pool.give_back(other)

    threading.Thread(target=free_later).start()
    failed = study_mod.run(study, tmp_path, tmp_path, [], results=tmp_path / "r", jobs=2, pool=pool)
    assert failed == 0
    t = {tuple(line.split()[:2]): float(line.split()[2]) for line in log.read_text().splitlines()}
    assert t[("rot1", "begin")] >= freed[0]
    assert t[("rot1", "end")] <= t[("rot2", "begin")]  # one slot: one run at a time
    again = pool.take(1)  # the runner gave its slot back
    assert again is not None
    study_mod.Pool.give_back(again)


def _finished_run_dir(run_dir: Path, frames: int, last_frame: int, seed: int = 1) -> None:
    """A run directory as train_rot.py leaves it: its config and eval log."""
    (run_dir / ".hydra").mkdir(parents=True)
    (run_dir / ".hydra" / "config.yaml").write_text(
        f"task: {{name: drawer_close}}\nsuite: {{name: metaworld}}\nseed: {seed}\n"
        f"num_train_frames: {frames}\nnum_seed_frames: 250\n"
    )
    (run_dir / "eval.csv").write_text(f"frame,success_rate\n0,0.5\n{last_frame},0.75\n")


def _recorded_batches(monkeypatch) -> list[tuple[str, list[int]]]:
    """Have ``run`` record each batch it starts, ``(arm, seeds)``, and run nothing for it."""
    from rot.launch import study as study_mod

    started: list[tuple[str, list[int]]] = []

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        started.append((arm, seeds))
        return [sys.executable, "-c", "pass"]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    return started


def test_run_skips_finished_untidied_runs_and_stops_starting_at_until(tmp_path, monkeypatch):
    """A run that finished under ``out/sweep`` but is not in ``evals.csv`` is not started again;
    one cut short is, and so is one that finished with another ``num_train_frames``. With
    ``until`` in the past, no batch starts at all."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1, 2], "frames": 1000})
    sweep = tmp_path / "out" / "sweep"
    _finished_run_dir(sweep / "drawer_close_rot_s1", 1000, 1000)  # finished
    _finished_run_dir(sweep / "drawer_close_ibrl_s1", 1000, 500)  # killed halfway
    _finished_run_dir(sweep / "drawer_close_rot_s2", 500, 500)  # finished, for another budget
    started = _recorded_batches(monkeypatch)
    out, results = tmp_path / "out", tmp_path / "r"
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=2) == 0
    assert started == [("rot", [2]), ("ibrl", [1]), ("ibrl", [2])]  # rot seed 1 is done
    # the other budget's run is set aside, whole, so that rot seed 2 does not resume it
    assert not (sweep / "drawer_close_rot_s2").exists()
    assert (sweep / "_set_aside" / "drawer_close_rot_s2_f500" / "eval.csv").is_file()
    started.clear()
    past = study_mod.time.time() - 1.0
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=2, until=past) == 0
    assert started == []


def test_run_tidy_each_writes_every_finished_run_as_it_ends(tmp_path, monkeypatch, capsys):
    """With ``tidy_each``, ``evals.csv`` holds a run as soon as its batch ends: the second run
    finds the first one's rows there while it runs. A failed batch is not tidied."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1, 2], "frames": 1000,
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    out, results = tmp_path / "out", tmp_path / "r"
    target = results / "s" / "evals.csv"
    seen = tmp_path / "seen"

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        run_dir = out / "sweep" / f"{tasks[0]}_{arm}_s{seeds[0]}"
        script = (
            "import pathlib, sys\n"
            f"t = pathlib.Path({str(target)!r})\n"
            f"open({str(seen)!r}, 'a').write(f'{seeds[0]}:' + (t.read_text() if t.is_file() "
            "else '') + '|')\n"
            "sys.path.insert(0, " + repr(str(Path(__file__).parent)) + ")\n"
            "from test_study import _finished_run_dir\n"
            f"_finished_run_dir(pathlib.Path({str(run_dir)!r}), 1000, 1000, {seeds[0]})\n"
            f"sys.exit({int(seeds[0] == 2)})\n"  # seed 2's batch fails after writing its run
        )
        return [sys.executable, "-c", script]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    failed = study_mod.run(study, out, tmp_path, [], results=results, tidy_each=True)  # one job:
    assert failed == 1  # still one run a batch, one after the other
    first, second = seen.read_text().split("|")[:2]
    assert first == "1:" and second.startswith("2:group,") and ",drawer_close,1," in second
    assert study_mod.done_runs(target) == {("rot", "drawer_close", 1)}  # not the failed batch
    assert capsys.readouterr().out.count("tidied: ") == 1
    # a tidy that fails on something else counts as a failed batch, and the runner goes on
    target.write_text(  # a tidy CSV of other metrics: the runs' rows do not fit its columns
        "group,method,suite,task,seed,first_update_frame,frame,other_metric\n"
        "rot,rot,metaworld,drawer_close,9,250,0,0.5\n"
    )
    (out / "sweep" / "drawer_close_rot_s2").rename(out / "sweep" / "old_s2")
    seen.unlink()
    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [2, 3], "frames": 1000,
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    assert study_mod.run(study, out, tmp_path, [], results=results, tidy_each=True) == 2
    assert seen.read_text().count("|") == 2  # both runs started
    assert capsys.readouterr().out.count("tidy FAILED: ") == 1  # seed 2's batch failed itself


def test_run_only_some_runs_and_the_longest_first(tmp_path, monkeypatch, capsys):
    """``only`` (``--tasks``, ``--seeds``) runs just those runs and counts only them;
    ``longest_first`` starts the largest budget first, the YAML's order among equal ones. An
    unknown task or seed is refused in one line."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "frames": {"drawer_close": 504, "hammer": 1000},
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    started: list[tuple[str, int]] = []

    def record(study, arm, tasks, seeds, out, code, launcher):
        started.extend((t, s) for t in tasks for s in seeds)
        return [sys.executable, "-c", "pass"]

    monkeypatch.setattr(study_mod, "multirun_command", record)
    out, results = tmp_path / "out", tmp_path / "r"
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=2) == 0
    assert started == [("drawer_close", 1), ("drawer_close", 2), ("hammer", 1), ("hammer", 2)]
    started.clear()
    study_mod.run(study, out, tmp_path, [], results=results, jobs=2, longest_first=True)
    assert started == [("hammer", 1), ("hammer", 2), ("drawer_close", 1), ("drawer_close", 2)]
    started.clear()
    capsys.readouterr()
    only = study_mod.select(study, ["hammer"], [2])
    study_mod.run(study, out, tmp_path, [], results=results, jobs=2, only=only)
    assert started == [("hammer", 2)]
    assert "0 of 1 runs done; 1 to run" in capsys.readouterr().out
    assert study_mod.select(study, None, None) is None
    assert len(study_mod.select(study, None, [1])) == 2
    with pytest.raises(ConfigError, match=r"has no task \['door_open'\]; its tasks"):
        study_mod.select(study, ["door_open"], None)
    with pytest.raises(ConfigError, match=r"has no seed \[7\]"):
        study_mod.select(study, None, [7])
    import yaml  # the command line: one clear line, nothing run

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({**BASE, "arms": {"rot": ["method=rot"]}}))
    for option, line in (("--seeds=1,x", "--seeds takes integers, got 'x'"),
                         ("--tasks=hammer,door", "has no task ['door']")):  # fmt: skip
        assert study_mod.main(["run", str(path), option, "--dry-run", "--out", str(out)]) == 1
        assert line in capsys.readouterr().err
    assert study_mod.main(["run", str(path), "--tasks=", "--dry-run", "--out", str(out)]) == 1
    assert "has no task ['']" in capsys.readouterr().err  # an empty list is not "all of them"
    missing_args = ["missing", str(path), "--tasks", "hammer", "--seeds", "2", "--out", str(out)]
    assert study_mod.main([*missing_args, "--results", str(results)]) == 0
    got = capsys.readouterr()
    assert got.out.split() == ["hammer_rot_s2"] and "1 of 1 runs missing" in got.err


def test_longest_first_keeps_a_blocks_arms_together_and_tidy_keeps_slurm_arrays(
    tmp_path, monkeypatch
):
    """With ``blocks``, ``longest_first`` moves whole tasks, by their arms' largest budget (an
    arm's own ``num_train_frames`` would otherwise pull it out of its blocks); with SLURM,
    ``tidy_each`` keeps a batch one array."""
    from rot.launch import study as study_mod

    started: list[tuple[str, str, list[int]]] = []

    def record(study, arm, tasks, seeds, out, code, launcher):
        started.append((arm, tasks[0], list(seeds)))
        return [sys.executable, "-c", "pass"]

    monkeypatch.setattr(study_mod, "multirun_command", record)
    arms = {"rot": ["method=rot"], "long": ["method=rot", "num_train_frames=600"]}
    study = Study.from_dict({**BASE, "frames": {"drawer_close": 504, "hammer": 1000},
                             "arms": arms, "blocks": 1})  # fmt: skip
    out, results = tmp_path / "out", tmp_path / "r"
    study_mod.run(study, out, tmp_path, [], results=results, longest_first=True, dry_run=True)
    blocks = [("rot", [1]), ("long", [1]), ("rot", [2]), ("long", [2])]
    assert started == [(a, t, s) for t in ("hammer", "drawer_close") for a, s in blocks]
    started.clear()
    plain = Study.from_dict({**BASE, "arms": {"rot": ["method=rot"]}})
    slurm = ["hydra/launcher=slurm"]
    study_mod.run(plain, out, tmp_path, slurm, results=results, dry_run=True, tidy_each=True)
    assert started == [("rot", "drawer_close", [1, 2])] and len(plain.tasks) == 2


def test_run_leaves_alone_a_run_that_another_process_is_writing(tmp_path, monkeypatch, capsys):
    """A run dir held by a live run (an earlier runner's, going on after its runner was stopped)
    is neither started again nor set aside, even when made for another budget; freed, it is."""
    import socket

    from rot.launch import study as study_mod
    from rot.training import resume

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1], "frames": 1000,
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    run_dir = tmp_path / "out" / "sweep" / "drawer_close_rot_s1"
    _finished_run_dir(run_dir, 500, 200)  # another budget, going
    started = _recorded_batches(monkeypatch)
    out, results = tmp_path / "out", tmp_path / "r"
    with resume.hold(run_dir):
        assert resume.in_use(run_dir) == f"{socket.gethostname()}:{os.getpid()}"
        assert study_mod.run(study, out, tmp_path, [], results=results, jobs=2) == 0
    log = capsys.readouterr().out
    assert started == [] and run_dir.is_dir()
    assert f"drawer_close_rot_s1 is going in another process ({socket.gethostname()}:" in log
    assert "0 of 1 runs done; 1 going in another process; 0 to run" in log
    assert resume.in_use(run_dir) is None and resume.in_use(tmp_path / "none") is None
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=2) == 0
    assert started == [("rot", [1])] and not run_dir.exists()  # set aside, then started


def test_until_that_passes_while_a_batch_waits_for_its_slots_stops_it(tmp_path, monkeypatch):
    """``until`` is checked once a batch's slots are free, not before it waits for them: with one
    slot, a batch that was waiting on the first one when ``until`` passed does not start."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1], "frames": 1000})
    started: list[str] = []

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        started.append(arm)
        for s in seeds:  # its run directory, as the sweep makes it once BC is pretrained
            (out / "sweep" / f"{tasks[0]}_{arm}_s{s}").mkdir(parents=True)
        return [sys.executable, "-c", "import time; time.sleep(1.0)"]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    until = study_mod.time.time() + 0.3
    out, results = tmp_path / "out", tmp_path / "r"
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=1, until=until) == 0
    assert len(started) == 1  # the second batch waited past ``until`` and did not start
    assert study_mod.time.time() >= until + 0.5  # the first one was let finish


def test_run_gives_each_job_its_threads(tmp_path, monkeypatch):
    """``threads`` reaches each job as ``OMP_NUM_THREADS`` and ``MKL_NUM_THREADS`` (one by
    default); fewer than one is refused with one line."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1], "frames": 1000,
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    seen = tmp_path / "threads"

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        env = "os.environ['OMP_NUM_THREADS'] + os.environ['MKL_NUM_THREADS']"
        script = f"import os; open({str(seen)!r}, 'a').write({env} + ' ')"
        return [sys.executable, "-c", script]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    results = tmp_path / "r"
    assert study_mod.run(study, tmp_path / "a", tmp_path, [], results=results) == 0
    assert study_mod.run(study, tmp_path / "b", tmp_path, [], results=results, threads=2) == 0
    assert seen.read_text() == "11 22 "
    with pytest.raises(UserError, match="threads must be >= 1, got 0"):
        study_mod.run(study, tmp_path / "c", tmp_path, [], results=results, threads=0)


def test_until_splits_batches_into_runs_so_it_is_seen_between_them(tmp_path, monkeypatch):
    """With ``until``, a multirun is cut into runs, one task and seed each, even with one job, so
    a run that would start inside a multirun after ``until`` does not."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "seeds": [1, 2, 3], "frames": 1000,
                             "arms": {"rot": ["method=rot"]}})  # fmt: skip
    started: list[tuple[list[str], list[int]]] = []

    def fake_command(study, arm, tasks, seeds, out, code, launcher):
        started.append((tasks, seeds))
        for t in tasks:
            for s in seeds:
                (out / "sweep" / f"{t}_{arm}_s{s}").mkdir(parents=True)
        return [sys.executable, "-c", "import time; time.sleep(2.0)"]

    monkeypatch.setattr(study_mod, "multirun_command", fake_command)
    out, results = tmp_path / "out", tmp_path / "r"
    assert batches(study, study.runs()) == [("rot", ["drawer_close", "hammer"], [1, 2, 3])]
    until = study_mod.time.time() + 3.0  # the second run starts at ~2 s, the third at ~4 s
    assert study_mod.run(study, out, tmp_path, [], results=results, jobs=1, until=until) == 0
    assert started == [(["drawer_close"], [1]), (["drawer_close"], [2])]


def test_tidy_takes_only_runs_at_the_studys_budget_and_code(tmp_path):
    """``tidy`` leaves out a finished run made for another ``num_train_frames``, and refuses a
    sweep folder that records another commit than the study's ``code``."""
    from rot.launch import study as study_mod

    study = Study.from_dict({**BASE, "tasks": ["drawer_close"], "seeds": [1], "frames": 1000,
                             "code": "abc1234"})  # fmt: skip
    sweep = tmp_path / "out" / "sweep"
    _finished_run_dir(sweep / "drawer_close_rot_s1", 1000, 1000)
    _finished_run_dir(sweep / "drawer_close_ibrl_s1", 100000, 100000)  # another budget
    results = tmp_path / "r"
    assert study_mod.tidy(study, tmp_path / "out", results) == 1
    with (results / "s" / "evals.csv").open() as f:
        assert {r["group"] for r in csv.DictReader(f)} == {"rot"}
    (sweep / "code_commit").write_text("abc1234" + "0" * 33 + "\n")  # the study's: fine
    assert study_mod.tidy(study, tmp_path / "out", results) == 1
    (sweep / "code_commit").write_text("def5678" + "0" * 33 + "\n")
    with pytest.raises(ConfigError, match="holds runs of code def5678, not abc1234"):
        study_mod.tidy(study, tmp_path / "out", results)


def test_two_tidies_of_one_study_take_turns_and_keep_each_others_runs(tmp_path):
    """A tidy waits while another process holds the results folder (a second runner's tidy in
    its read-merge-replace), then keeps that one's run: no lock file is left in the folder."""
    import subprocess as sp
    import time

    from rot.launch import study as study_mod

    study_dict = {**BASE, "tasks": ["drawer_close"], "seeds": [1, 2], "frames": 1000}
    study = Study.from_dict(study_dict)
    results = tmp_path / "r"
    _finished_run_dir(tmp_path / "a" / "sweep" / "drawer_close_rot_s1", 1000, 1000)
    _finished_run_dir(tmp_path / "b" / "sweep" / "drawer_close_rot_s2", 1000, 1000, seed=2)
    held, released = tmp_path / "held", tmp_path / "released"
    # the other runner's tidy of seed 1, slowed down by 1 s inside the lock
    script = f"""import time
from pathlib import Path
from rot.launch import study as s
from rot.locks import waited_folder
st = s.Study.from_dict({study_dict!r})
run = Path({str(tmp_path / "a" / "sweep" / "drawer_close_rot_s1")!r})
with waited_folder(Path({str(results / "s")!r})):
    Path({str(held)!r}).touch()
    time.sleep(1.0)
    s._tidy_into(st, [run], {{r.name: r for r in st.runs()}}, run.parent,
                 Path({str(results / "s" / "evals.csv")!r}))
    Path({str(released)!r}).write_text(repr(time.time()))
"""
    other = sp.Popen([sys.executable, "-c", script], cwd=ROOT)
    deadline = time.time() + 60
    while not held.exists() and other.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    assert held.exists(), "the other tidy never held the folder"
    assert study_mod.tidy(study, tmp_path / "b", results) == 2  # seed 1's run kept
    done = time.time()
    assert other.wait(60) == 0
    assert float(released.read_text()) <= done  # it waited for the other to end
    with (results / "s" / "evals.csv").open() as f:
        assert {r["seed"] for r in csv.DictReader(f)} == {"1", "2"}
    assert sorted(p.name for p in (results / "s").iterdir()) == ["evals.csv"]


def test_run_refuses_a_checkout_or_sweep_of_another_commit(tmp_path):
    """``check_code``: a study with ``code:`` runs only a clean checkout of that commit;
    ``check_sweep_commit``: a sweep folder records its code's commit and refuses another."""
    from rot.launch.study import check_code, check_sweep_commit

    repo = tmp_path / "code"
    repo.mkdir()

    def git(*args):
        subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)

    git("init", "-q")
    (repo / "f.txt").write_text("one\n")
    git("add", "f.txt")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()  # fmt: skip
    pinned = Study.from_dict({**BASE, "code": head[:7]})
    assert check_code(pinned, repo, pinned=True) == head
    assert check_code(Study.from_dict(BASE), repo, pinned=False) is None  # no code: key
    with pytest.raises(ConfigError, match=f"its code is 0000000, --code {repo} is at {head[:7]}"):
        check_code(Study.from_dict({**BASE, "code": "0000000"}), repo, pinned=True)
    (repo / "f.txt").write_text("two\n")
    with pytest.raises(ConfigError, match="uncommitted changes"):
        check_code(pinned, repo, pinned=True)
    with pytest.raises(ConfigError, match="not a git checkout"):
        check_code(pinned, tmp_path / "elsewhere", pinned=True)
    sweep = tmp_path / "sweep"
    check_sweep_commit(sweep, head, write=True)
    assert (sweep / "code_commit").read_text() == head + "\n"
    check_sweep_commit(sweep, head[:7])  # the same commit, short
    with pytest.raises(ConfigError, match=f"holds runs of code {head[:7]}, not 1111111"):
        check_sweep_commit(sweep, "1111111" + "0" * 33)


def test_a_run_killed_before_its_final_eval_is_not_finished(tmp_path):
    """The eval at a run's budget falls inside an episode; the trainer then ends the episode and
    logs its final eval (here T = 63 steps, action repeat 2: 126 frames an episode, so 50022).
    A run killed in between is not finished, nor one whose last eval has fewer episodes than
    ``final_eval_episodes``."""
    from rot.launch.study import finished

    def run_dir(name, last_frame, episodes=50, final=None):
        d = tmp_path / name
        (d / ".hydra").mkdir(parents=True)
        (d / ".hydra" / "config.yaml").write_text(
            "task: {name: hammer}\nsuite: {name: metaworld, action_repeat: 2}\nseed: 1\n"
            f"num_train_frames: 50000\nnum_eval_episodes: 50\n"
            f"final_eval_episodes: {final or 'null'}\n"
        )
        rows = ["frame,success_rate,episode_length,num_episodes", "0,0.5,63.0,50.0",
                "50000,0.75,63.0,50.0"]  # fmt: skip
        if last_frame != 50000:
            rows.append(f"{last_frame},0.8,63.0,{episodes}.0")
        (d / "eval.csv").write_text("\n".join(rows) + "\n")
        return d

    assert finished(run_dir("done", 50022), 50000)
    assert not finished(run_dir("killed", 50000))  # its budget's eval, not the final one
    assert not finished(run_dir("fewer", 50022, episodes=50, final=100))
    assert finished(run_dir("more", 50022, episodes=100, final=100))


def test_until_is_the_next_time_the_clock_shows_it():
    import datetime as dt

    from rot.launch.study import parse_until

    now = dt.datetime(2026, 12, 18, 17, 30).timestamp()
    assert parse_until("18:40", now) == dt.datetime(2026, 12, 18, 18, 40).timestamp()
    assert parse_until("08:05", now) == dt.datetime(2026, 12, 19, 8, 5).timestamp()  # tomorrow
    iso = "2026-12-20T06:00"
    assert parse_until(iso, now) == dt.datetime(2026, 12, 20, 6, 0).timestamp()
    for bad in ("25:00", "soon", "18h40"):
        with pytest.raises(ConfigError, match="--until takes HH:MM"):
            parse_until(bad, now)


def test_a_runs_budget_is_the_last_num_train_frames_override():
    from rot.launch.study import budget

    study = Study.from_dict(
        {
            **BASE,
            "frames": {"drawer_close": 1000, "hammer": 2000},
            "common": ["num_train_frames=3000"],
            "per_task": {"hammer": ["num_train_frames=4000"]},
            "arms": {"rot": ["method=rot"], "long": ["method=rot", "num_train_frames=5000"]},
        }
    )
    assert budget(study, RunSpec("rot", "drawer_close", 1)) == 3000
    assert budget(study, RunSpec("rot", "hammer", 1)) == 4000
    assert budget(study, RunSpec("long", "hammer", 1)) == 5000
    plain = Study.from_dict(BASE)
    assert budget(plain, RunSpec("rot", "hammer", 2)) == 504


def test_one_runner_a_study(tmp_path, monkeypatch, capsys):
    """``run`` holds ``<out>/.runner.lock`` while it runs: a second runner of the study is refused
    in one line (a dry run takes no lock); runners of another study are not."""
    import re
    import socket

    import yaml

    from rot.launch import study as study_mod

    study_file = tmp_path / "s.yaml"
    study_file.write_text(yaml.safe_dump(BASE))
    out = tmp_path / "out"
    me = f"{socket.gethostname()}:{os.getpid()}"
    busy = rf"study s is being run into {re.escape(str(out))} by another runner \({re.escape(me)}\)"
    seen = []

    def fake_run(study, out, *args):  # what a second runner would meet meanwhile
        with pytest.raises(UserError, match=rf"^{busy}; one runner a study"):
            with study_mod.one_runner(study, out):
                pass
        other = Study.from_dict({**BASE, "name": "t"})
        with study_mod.one_runner(other, tmp_path / "other"):
            seen.append(study.name)
        return 0

    monkeypatch.setattr(study_mod, "run", fake_run)
    argv = ["run", str(study_file), "--out", str(out), "--results", str(tmp_path / "r")]
    assert study_mod.main(argv) == 0 and seen == ["s"]
    assert (out / ".runner.lock").read_text() == f"{me}\n"
    capsys.readouterr()
    with study_mod.one_runner(Study.from_dict(BASE), out):  # freed when the runner ended
        assert study_mod.main(argv) == 1 and seen == ["s"]  # a second runner: refused
    err = capsys.readouterr().err
    assert re.fullmatch(rf"error: {busy}; one runner a study .*\n", err), err
    (out / ".runner.lock").unlink()
    monkeypatch.setattr(study_mod, "run", lambda *args: 0)
    assert study_mod.main([*argv, "--dry-run"]) == 0
    assert not (out / ".runner.lock").exists()
