"""Studies as data: a YAML names a study's runs; one runner runs, lists, tidies and reports them.

``benchmarks/studies/<name>.yaml``::

    name: levers_pilot
    code: 0e78e8f            # the commit the runs use (a worktree of it: ``--code DIR``)
    suite: metaworld
    obs_type: features
    tasks: [drawer_close, hammer]
    seeds: [1, 2, 3]
    frames: 50000            # or per task: {drawer_close: 30000, hammer: 220000}
    common: [num_demos=1, agent.hidden_dim=256, eval_every_frames=5000]   # every run's keys
    arms:                    # group name -> its overrides (a method preset and/or keys)
      rot: [method=rot]
      ibrl: [method=rot, agent.ibrl_act=hard, agent.ibrl_bootstrap=hard]
    per_task: {hammer: [eval_every_frames=10000]}   # optional: a task's own keys
    split: {rot: [live_, rot_ema]}   # optional: tidy's second eval policy of a group
    weights: runs/bench/paper_table/weights   # optional: the BC checkpoints' folder
    report: [--reference, rot, --profile, profiles.png]   # optional: scripts/plot.py's options
    blocks: 2                # optional: run and tidy in (task, seed) blocks of this many seeds
    notes: "..."             # optional: what the keys cannot say (phases, reused runs, ...)

With ``blocks: k``, every arm of a (task, seed) starts from the same BC checkpoint (BC pretraining
is not bit-identical across CPUs, and ``runs/`` may not outlive a session): ``run`` goes task by
task, ``k`` seeds at a time, every arm of those before the next, and ``tidy`` writes a (task,
seed) only once every arm of it has finished (a block cut short goes on from its finished runs and
their BC checkpoint while ``runs/`` lasts, in a later session too, and is rerun whole if it does
not).

``python -m rot.launch.study run <name>`` runs what ``benchmarks/results/<name>/evals.csv`` does
not hold yet, arm by arm, as Hydra multiruns of ``scripts/train_rot.py`` (``hydra/launcher=local``
with ``--jobs``, or ``--launcher slurm``; the sweep callback pretrains the missing BC checkpoints,
``rot/launch/sweep.py``). Locally with ``--jobs`` > 1, each run is its own one-run multirun,
started as soon as one of the ``--jobs`` slots is free, so no core idles while runs are left (a
lone seed, a run that stops early, the last run of a multirun); ``--pool N`` shares N slots
with the other runners given it (:class:`Pool`), so studies of different code fill the cores
together; a second runner of one study is refused (:func:`one_runner`), and so is a second run of
one run dir (:func:`rot.training.resume.hold`). Rerun it to continue: killed runs resume from
their checkpoints, and runs that finished but are not tidied yet are not started again. A run
directory made for another ``num_train_frames`` is set aside (``<out>/sweep/_set_aside/``), never
resumed. With ``code:``, ``run`` refuses a ``--code`` checkout
at another commit or with uncommitted changes, and the sweep folder records the commit
(``code_commit``): ``run`` and ``tidy`` refuse runs of another one. ``--until HH:MM`` starts no
batch after that time (the ones going finish; batches are then one run each): a session or
allocation that ends at a known time stops between runs, not in them (with SLURM, between
batches).

``run --tidy`` tidies as each run ends (below; locally, batches are then one run each; with
SLURM, as each array ends), so that a study whose ``runs/`` may not outlive the session keeps
every finished run in a file to commit. ``run --tasks a,b --seeds 1,2`` runs only those of the
study's runs (a session too short for all of them, a task first); ``run --longest-first``
starts the largest budgets first, so that the longest run does not start last.

``missing`` lists those runs; ``tidy`` writes the finished ones into ``evals.csv``, keeping the
ones already there; ``report`` writes ``table.md`` from it: with ``report:``, ``scripts/plot.py``
with those options (run in ``benchmarks/results``: ``<name>/evals.csv --out <name>/curves.png
<options>``, its stdout the table, ``--out`` / ``--profile`` paths relative to the study folder),
without it the ranking table (``rot.analysis.ranking``). ``report --all`` reports every study that
has a ``report:`` key and an ``evals.csv``; ``--to DIR`` writes the table and figures under
``DIR/<name>/`` instead (to compare with the committed ones). Run directories:
``<out>/sweep/<task>_<arm>_s<seed>`` (``--out``, default ``runs/bench/<name>``).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import os
import shlex
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from rot.errors import ConfigError, MissingFileError, UserError
from rot.locks import held, taken, waited_folder
from rot.paths import REPO_ROOT
from rot.training.resume import in_use

STUDIES = REPO_ROOT / "benchmarks" / "studies"
RESULTS = REPO_ROOT / "benchmarks" / "results"
KEYS = {"name", "code", "suite", "obs_type", "tasks", "seeds", "frames", "common", "per_task",
        "arms", "split", "weights", "report", "blocks", "notes"}  # fmt: skip
PLOT = REPO_ROOT / "scripts" / "plot.py"
STUDY_PATHS = ("--out", "--profile")  # plot.py's options naming files: in the study folder
POOL = REPO_ROOT / "runs" / ".pool"  # --pool's slot files


@dataclass(frozen=True)
class RunSpec:
    """One run of a study: its group (arm), task and seed."""

    arm: str
    task: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.task}_{self.arm}_s{self.seed}"


@dataclass
class Study:
    """A study's runs (module docstring). Every field is checked once, in :meth:`from_dict`."""

    name: str
    suite: str
    tasks: list[str]
    seeds: list[int]
    frames: dict[str, int]
    arms: dict[str, list[str]]
    obs_type: str = "features"
    common: list[str] = field(default_factory=list)
    code: str | None = None
    per_task: dict[str, list[str]] = field(default_factory=dict)
    split: dict[str, tuple[str, str]] = field(default_factory=dict)
    weights: str | None = None
    report: list[str] | None = None  # scripts/plot.py's options; None: the ranking table
    blocks: int | None = None  # seeds per (task, seed) block (module docstring); None: by arm

    @classmethod
    def from_dict(cls, raw: dict, where: str = "study") -> Study:
        unknown = set(raw) - KEYS
        if unknown:
            raise ConfigError(f"{where}: unknown keys {sorted(unknown)}; known: {sorted(KEYS)}")
        for key in ("name", "suite", "tasks", "seeds", "frames", "arms"):
            if key not in raw:
                raise ConfigError(f"{where}: '{key}' is missing")
        tasks = [str(t) for t in raw["tasks"]]
        frames = raw["frames"]
        frames = {t: int(frames) for t in tasks} if isinstance(frames, int) else dict(frames)
        if set(frames) != set(tasks) or not all(int(f) > 0 for f in frames.values()):
            raise ConfigError(
                f"{where}: 'frames' must be a positive integer or one per task {tasks}, "
                f"got {raw['frames']!r}"
            )
        arms = {str(a): [str(o) for o in ov] for a, ov in dict(raw["arms"]).items()}
        bad = [a for a in arms if not a or "/" in a or a.startswith("_")]
        if not arms or bad:
            raise ConfigError(f"{where}: 'arms' must name groups (no '/', no leading '_'): {bad}")
        split = {str(g): (str(p), str(o)) for g, (p, o) in dict(raw.get("split") or {}).items()}
        per_task = {
            str(t): [str(o) for o in ov] for t, ov in dict(raw.get("per_task") or {}).items()
        }
        stray = sorted(set(per_task) - set(tasks))
        if stray:
            raise ConfigError(f"{where}: 'per_task' names tasks not in 'tasks': {stray}")
        report = raw.get("report")
        if report is not None:
            if not isinstance(report, list):
                raise ConfigError(
                    f"{where}: 'report' must be a list of plot.py options: {report!r}"
                )
            report = [str(o) for o in report]
            _study_paths(report, where)  # checks the file options
        blocks = raw.get("blocks")
        if blocks is not None and (
            not isinstance(blocks, int) or isinstance(blocks, bool) or blocks < 1
        ):
            raise ConfigError(f"{where}: 'blocks' must be an integer >= 1, got {blocks!r}")
        return cls(
            name=str(raw["name"]),
            suite=str(raw["suite"]),
            tasks=tasks,
            seeds=[int(s) for s in raw["seeds"]],
            frames={t: int(f) for t, f in frames.items()},
            arms=arms,
            obs_type=str(raw.get("obs_type", "features")),
            common=[str(o) for o in raw.get("common") or []],
            code=None if raw.get("code") is None else str(raw["code"]),
            per_task=per_task,
            split=split,
            weights=raw.get("weights"),
            report=report,
            blocks=blocks,
        )

    @classmethod
    def load(cls, name_or_path: str | Path) -> Study:
        """``benchmarks/studies/<name>.yaml`` or a YAML path."""
        import yaml

        path = Path(name_or_path)
        if not path.suffix:
            path = STUDIES / f"{name_or_path}.yaml"
        if not path.is_file():
            known = sorted(p.stem for p in STUDIES.glob("*.yaml"))
            raise ConfigError(f"no study {name_or_path!r} ({path}); known: {known}")
        with path.open() as f:
            return cls.from_dict(yaml.safe_load(f) or {}, str(path))

    def runs(self) -> list[RunSpec]:
        """Every run, in the order they are run in: arm by arm, or with ``blocks`` task by
        task, a block of seeds at a time, every arm of it."""
        if self.blocks is None:
            return [RunSpec(a, t, s) for a in self.arms for t in self.tasks for s in self.seeds]
        chunks = [self.seeds[i : i + self.blocks] for i in range(0, len(self.seeds), self.blocks)]
        return [
            RunSpec(a, t, s)
            for t in self.tasks
            for chunk in chunks
            for a in self.arms
            for s in chunk
        ]

    def whole_blocks(self, runs: set[tuple[str, str, int]]) -> set[tuple[str, str, int]]:
        """The ``(arm, task, seed)`` of ``runs`` whose (task, seed) has every arm in ``runs``."""
        arms = set(self.arms)
        have: dict[tuple[str, int], set[str]] = defaultdict(set)
        for arm, task, seed in runs:
            have[(task, seed)].add(arm)
        return {(a, t, s) for a, t, s in runs if arms <= have[(t, s)]}


def done_runs(evals_csv: Path) -> set[tuple[str, str, int]]:
    """(group, task, seed) of the runs a tidy CSV holds (``tidy`` writes only finished ones)."""
    if not evals_csv.is_file():
        return set()
    with evals_csv.open() as f:
        return {(r["group"], r["task"], int(r["seed"])) for r in csv.DictReader(f)}


def missing(study: Study, evals_csv: Path) -> list[RunSpec]:
    """The study's runs ``evals_csv`` does not hold."""
    done = done_runs(evals_csv)
    return [r for r in study.runs() if (r.arm, r.task, r.seed) not in done]


def batches(study: Study, runs: list[RunSpec]) -> list[tuple[str, list[str], list[int]]]:
    """``(arm, tasks, seeds)`` multiruns covering ``runs``, in their order: one grid per arm and
    task budget (frames and per-task keys), tasks missing the same seeds together (fewer, larger
    multiruns keep the parallel jobs busy); with ``blocks``, one per arm and block (a task's
    seeds of one block), block after block."""
    if study.blocks is not None:
        out: list[tuple[str, list[str], list[int]]] = []
        for r in runs:  # runs() order: task, block, arm, seed
            chunk = study.seeds.index(r.seed) // study.blocks
            if (
                out
                and out[-1][0] == r.arm
                and out[-1][1] == [r.task]
                and (study.seeds.index(out[-1][2][0]) // study.blocks == chunk)
            ):
                out[-1][2].append(r.seed)
            else:
                out.append((r.arm, [r.task], [r.seed]))
        return out
    by_task: dict[tuple[str, str], list[int]] = defaultdict(list)
    for r in runs:
        by_task[(r.arm, r.task)].append(r.seed)
    grids: dict[tuple, list[str]] = defaultdict(list)
    for (arm, task), seeds in by_task.items():
        budget = (study.frames[task], tuple(study.per_task.get(task, [])))
        grids[(arm, budget, tuple(seeds))].append(task)
    return [(arm, tasks, list(seeds)) for (arm, _, seeds), tasks in grids.items()]


def multirun_command(
    study: Study,
    arm: str,
    tasks: list[str],
    seeds: list[int],
    out: Path,
    code: Path,
    launcher: list[str],
) -> list[str]:
    """The ``train_rot.py -m`` command of one batch (its tasks share a budget)."""
    weights = Path(study.weights) if study.weights else out / "weights"
    if not weights.is_absolute():
        weights = REPO_ROOT / weights
    return [
        sys.executable, str(code / "scripts" / "train_rot.py"), "-m",
        f"suite={study.suite}", f"obs_type={study.obs_type}", f"task={','.join(tasks)}",
        f"seed={','.join(str(s) for s in seeds)}", f"num_train_frames={study.frames[tasks[0]]}",
        f"weights_dir={weights}", *study.common, *study.per_task.get(tasks[0], []),
        *study.arms[arm], *launcher,
        "pretrain_missing_bc=true", f"hydra.sweep.dir={out / 'sweep'}",
        f"hydra.sweep.subdir=${{task.name}}_{arm}_s${{seed}}",
    ]  # fmt: skip


class Pool:
    """``size`` slots that the runners on one machine share (``--pool N``): slot ``i`` is an
    exclusive ``flock`` on ``<folder>/slot<i>``, held by a runner while one of its runs goes (the
    runs do not inherit it) and freed by the OS when the runner ends, killed or not. So runners of
    several studies, each with its own code, fill the cores together: when one's run ends early,
    another's next run takes its slot."""

    def __init__(self, folder: Path, size: int) -> None:
        if size < 1:
            raise UserError(f"pool must be >= 1, got {size}")
        folder.mkdir(parents=True, exist_ok=True)
        self.folder, self.size = folder, size

    def take(self, k: int) -> list[int] | None:
        """The descriptors of ``min(k, size)`` slots, now locked, or None (none taken) when
        fewer are free."""
        fds: list[int] = []
        for i in range(self.size):
            if (fd := taken(self.folder / f"slot{i}")) is None:
                continue
            fds.append(fd)
            if len(fds) == min(k, self.size):
                return fds
        for fd in fds:
            os.close(fd)
        return None

    @staticmethod
    def give_back(fds: list[int]) -> None:
        for fd in fds:
            os.close(fd)  # closing the descriptor frees its lock


def one_runner(study: Study, out: Path) -> contextlib.AbstractContextManager[None]:
    """Held while a runner runs ``study`` into ``out`` (:func:`rot.locks.held` on
    ``<out>/.runner.lock``): a second runner of it is refused in one line, as it would start the
    runs the first one has going. Runners of other studies share the cores with ``--pool``."""

    def busy(who: str) -> str:
        return (
            f"study {study.name} is being run into {out} by another runner ({who}); one runner "
            f"a study (--pool shares the cores with another study's runner)"
        )

    return held(out / ".runner.lock", busy)


def run(
    study: Study,
    out: Path,
    code: Path,
    launcher: list[str],
    dry_run: bool = False,
    results: Path = RESULTS,
    jobs: int = 1,
    until: float | None = None,
    commit: str | None = None,
    threads: int = 1,
    pool: Pool | None = None,
    tidy_each: bool = False,
    only: set[RunSpec] | None = None,
    longest_first: bool = False,
) -> int:
    """Run the missing runs, batch by batch; returns how many batches failed.

    Runs that finished under ``out/sweep`` but are not in ``evals.csv`` yet (not tidied) are not
    started again, nor are runs that another process is writing
    (:func:`rot.training.resume.in_use`: an earlier runner's, going on after it was stopped); a
    run directory made for another ``num_train_frames`` is set aside (:func:`set_aside`), so that
    it is not resumed. ``commit``: the code's commit, checked against and written to
    ``out/sweep/code_commit`` (:func:`check_sweep_commit`). With ``until`` (a ``time.time()``), no
    batch starts after it.

    With ``jobs`` > 1 (the local launcher) or with ``until``, each run is a batch of its own (one
    task, one seed), started in order as soon as a slot is free, so that ``jobs`` runs are going
    at once until the last ones: a run that ends early (a short budget, an early stop) frees its
    slot for the next run, whatever multirun the next run would have shared, and ``until`` is
    seen between runs. A batch starts beside others only once their jobs have started (they have
    written their run directories' ``.hydra/config.yaml`` since they were launched: a directory
    left from an earlier session does not count): the sweep callback has then pretrained the BC
    checkpoints they share, so two sweeps never pretrain one, whatever the code of ``--code`` (its
    own lock, :func:`rot.locks.waited`, ``sweep.checkpoint_lock`` before, may be missing from an
    older one). With one job, no ``until`` and no local ``tidy_each``, a batch is a whole
    multirun of :func:`batches` (one SLURM array).

    ``threads``: torch's threads per job (``OMP_NUM_THREADS``). One by default, so that ``jobs``
    single-thread runs share the cores; ``--jobs 1 --threads 2`` gives a long run both of them.

    ``pool``: a batch also waits for as many of the pool's slots as it has jobs (:class:`Pool`),
    held until it ends: runners of other studies on the same pool share them.

    ``tidy_each``: with a local launcher each run is a batch of its own (as with ``jobs`` > 1;
    with SLURM a batch stays one array, so the runs still go in parallel), and :func:`tidy`
    follows every batch that ends well, so that each finished run is in
    ``results/<name>/evals.csv`` (a file to commit) as soon as it ends, not only while ``out``
    lasts: a study whose ``runs/`` may not outlive a session loses only its runs going (with
    ``blocks``, also the finished runs of a block not yet whole, as :func:`tidy` writes whole
    blocks only; with SLURM, those of the array going). A tidy that fails otherwise than on a
    :class:`UserError` counts as a failed batch; the runs going carry on. Two tidies of the
    study at once (a second ``--out``, or a ``tidy`` by hand) take turns (:func:`tidy`).

    ``only``: run just these of the study's runs (:func:`select`: ``--tasks``, ``--seeds``).
    ``longest_first``: start the runs with the largest budget first (stable: the YAML's order
    among equal budgets), so that with ``jobs`` > 1 the longest run does not start last, which
    shortens the time to the last run's end (the classic longest-processing-time order). With
    ``blocks``, whole tasks move, by their arms' largest budget: a block's arms stay together."""
    if threads < 1:
        raise UserError(f"threads must be >= 1, got {threads}")
    if commit is not None:
        check_sweep_commit(out / "sweep", commit, write=not dry_run)
    todo = missing(study, results / study.name / "evals.csv")
    todo = [r for r in todo if only is None or r in only]
    total = len([r for r in study.runs() if only is None or r in only])
    elsewhere = {r: who for r in todo if (who := in_use(out / "sweep" / r.name))}
    for r, who in elsewhere.items():  # an earlier runner's run, going on after its runner ended
        print(f"[study {study.name}] {r.name} is going in another process ({who}): not started",
              flush=True)  # fmt: skip
    todo = [r for r in todo if r not in elsewhere]
    for r in todo:
        set_aside(out / "sweep" / r.name, budget(study, r), dry_run)
    untidied = [r for r in todo if finished(out / "sweep" / r.name, budget(study, r))]
    todo = [r for r in todo if r not in untidied]
    more = f" ({len(untidied)} of them finished, not tidied yet)" if untidied else ""
    more += f"; {len(elsewhere)} going in another process" if elsewhere else ""
    done = total - len(todo) - len(elsewhere)
    print(f"[study {study.name}] {done} of {total} runs done{more}; {len(todo)} to run",
          flush=True)  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(code), "OMP_NUM_THREADS": str(threads),
           "MKL_NUM_THREADS": str(threads)}  # fmt: skip
    failed, started = 0, done
    # each batch going: its process, what, slots, runs, run dirs, start time, pool slots held
    going: list[tuple[subprocess.Popen, str, int, int, list[Path], float, list[int]]] = []

    def free() -> int:
        return jobs - sum(g[2] for g in going)

    def collect() -> None:  # the batches that have ended
        nonlocal failed, started
        for item in [g for g in going if g[0].poll() is not None]:
            going.remove(item)
            proc, what, _, n, _, _, slots_held = item
            Pool.give_back(slots_held)
            if proc.returncode != 0:
                failed += 1
                print(f"[study {study.name}] FAILED: {what}", flush=True)
            started += n
            print(f"[study {study.name}] {started} of {total} runs through", flush=True)
            if tidy_each and proc.returncode == 0 and not dry_run:
                try:
                    kept = tidy(study, out, results)
                    print(f"[study {study.name}] tidied: {kept} runs -> "
                          f"{results / study.name / 'evals.csv'}", flush=True)  # fmt: skip
                except UserError as e:  # nothing whole to write yet (``blocks``): go on
                    print(f"[study {study.name}] not tidied: {e}", flush=True)
                except Exception as e:  # noqa: BLE001 - the runs going must not lose their runner
                    failed += 1
                    print(f"[study {study.name}] tidy FAILED: {type(e).__name__}: {e}", flush=True)

    def reap(room: int) -> None:  # wait until ``room`` slots are free
        while going and free() < room:
            collect()
            if going and free() < room:
                time.sleep(0.2)

    plan = batches(study, todo)
    if longest_first:  # a batch's runs share a budget (batches() groups them by it)

        def longest(b: tuple[str, list[str], list[int]]) -> int:
            arms = list(study.arms) if study.blocks is not None else [b[0]]  # blocks: a task's
            return -max(budget(study, RunSpec(a, b[1][0], b[2][0])) for a in arms)

        plan.sort(key=longest)
    slurm = "hydra/launcher=slurm" in launcher
    if jobs > 1 or until is not None or (tidy_each and not slurm):  # one run a batch: a slot is
        # refilled as soon as it frees, and a run is tidied as soon as it ends
        plan = [(arm, [t], [s]) for arm, tasks, seeds in plan for t in tasks for s in seeds]
    for arm, tasks, seeds in plan:
        n = len(seeds) * len(tasks)
        slots = max(1, min(n, jobs))
        reap(slots)
        while any(g[0].poll() is None and not all(launched(d, g[5]) for d in g[4]) for g in going):
            time.sleep(0.2)  # the batches going are still pretraining their BC checkpoints
        slots_held: list[int] = []
        if pool is not None and not dry_run:  # the shared slots: others' runs may hold them
            while (got := pool.take(slots)) is None and (until is None or time.time() < until):
                collect()
                time.sleep(0.5)
            slots_held = got or []
        if until is not None and time.time() >= until:  # checked once the slots are free
            Pool.give_back(slots_held)
            left = total - started - sum(g[3] for g in going)
            print(f"[study {study.name}] --until {time.strftime('%H:%M', time.localtime(until))} "
                  f"reached: no more batches start ({left} runs left; run again to continue)",
                  flush=True)  # fmt: skip
            break
        cmd = multirun_command(study, arm, tasks, seeds, out, code, launcher)
        what = f"{arm} {','.join(tasks)} seeds {seeds}"
        print(f"[study {study.name}] {what}: {shlex.join(cmd)}", flush=True)
        if dry_run:
            continue
        dirs = [out / "sweep" / RunSpec(arm, t, s).name for t in tasks for s in seeds]
        t0 = time.time()
        proc = subprocess.Popen(cmd, env=env, cwd=REPO_ROOT)
        going.append((proc, what, slots, n, dirs, t0, slots_held))
    reap(jobs)  # every slot free: all done
    return failed


def select(study: Study, tasks: list[str] | None, seeds: list[int] | None) -> set[RunSpec] | None:
    """The study's runs of ``tasks`` and ``seeds`` (None: all of them); a task or seed the study
    does not have is a :class:`ConfigError`. None when neither is given."""
    if tasks is None and seeds is None:
        return None
    for name, given, have in (("task", tasks, study.tasks), ("seed", seeds, study.seeds)):
        unknown = [x for x in given or [] if x not in have]
        if unknown:
            raise ConfigError(f"study {study.name} has no {name} {unknown}; its {name}s: {have}")
    runs = study.runs()
    return {
        r for r in runs if (tasks is None or r.task in tasks) and (seeds is None or r.seed in seeds)
    }


def launched(run_dir: Path, since: float) -> bool:
    """Whether the job of ``run_dir`` has started since ``since`` (a ``time.time()``): its
    ``.hydra/config.yaml`` is written when the job starts, after the sweep callback (by the run
    once it holds its dir, :func:`rot.training.resume.save_config`; by Hydra in code before it)."""
    try:
        return (run_dir / ".hydra" / "config.yaml").stat().st_mtime >= since - 1.0
    except FileNotFoundError:
        return False


def budget(study: Study, spec: RunSpec) -> int:
    """The ``num_train_frames`` a run of ``spec`` is given: the study's ``frames``, unless its
    ``common``, ``per_task`` or arm overrides set it (the last one wins, as in Hydra)."""
    frames = study.frames[spec.task]
    for o in [*study.common, *study.per_task.get(spec.task, []), *study.arms[spec.arm]]:
        if o.startswith("num_train_frames="):
            frames = int(o.split("=", 1)[1])
    return frames


def run_frames(run_dir: Path) -> int | None:
    """The ``num_train_frames`` of the run in ``run_dir`` (its ``.hydra/config.yaml``), or None
    where there is none."""
    import yaml

    path = run_dir / ".hydra" / "config.yaml"
    if not path.is_file():
        return None
    with path.open() as f:
        frames = (yaml.safe_load(f) or {}).get("num_train_frames")
    return None if frames is None else int(frames)


def set_aside(run_dir: Path, frames: int, dry_run: bool = False) -> Path | None:
    """Move ``run_dir`` to ``<its folder>/_set_aside/<name>_f<its frames>`` when it holds a run
    made for another ``num_train_frames`` than ``frames``: the study's run would otherwise resume
    it (``resume=auto``) and end on its curve. Nothing is deleted. Returns the new place, or None
    where the directory stays."""
    theirs = run_frames(run_dir)
    if theirs is None or theirs == frames:
        return None
    dest = run_dir.parent / "_set_aside" / f"{run_dir.name}_f{theirs}"
    k = 1
    while dest.exists():
        k += 1
        dest = dest.with_name(f"{run_dir.name}_f{theirs}_{k}")
    print(f"note: {run_dir} was made for num_train_frames={theirs}, not {frames}: "
          f"{'it would be moved' if dry_run else 'moved'} to {dest}", flush=True)  # fmt: skip
    if not dry_run:
        dest.parent.mkdir(parents=True, exist_ok=True)
        run_dir.rename(dest)
    return dest


def git_commit(code: Path) -> tuple[str | None, bool]:
    """``(HEAD's full commit or None where code is not a git checkout, whether its tracked files
    have uncommitted changes)``."""

    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", "-C", str(code), *args], capture_output=True, text=True)

    head = git("rev-parse", "HEAD")
    if head.returncode != 0:
        return None, False
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip() != ""
    return head.stdout.strip(), dirty


def check_code(study: Study, code: Path, pinned: bool) -> str | None:
    """The commit of a study with ``code:``, from the ``code`` checkout (``pinned``: given by
    ``--code``); it refuses a checkout at another commit or with uncommitted changes to tracked
    files. None for a study without ``code:``: it runs whatever the checkout holds, and its sweep
    folder records no commit (the checkout may move on between two ``run``)."""
    if study.code is None:
        return None
    commit, dirty = git_commit(code)
    how = f"pass --code <a worktree of it>: git worktree add ../wt_{study.code} {study.code}"
    if commit is None:
        raise ConfigError(f"study {study.name}: its code is {study.code}, and {code} is not a git "
                          f"checkout, so its commit is unknown; {how}")  # fmt: skip
    if not commit.startswith(study.code):
        where = f"--code {code}" if pinned else "this checkout"
        raise ConfigError(f"study {study.name}: its code is {study.code}, {where} is at "
                          f"{commit[:7]}; {how}")  # fmt: skip
    if dirty:
        raise ConfigError(f"study {study.name}: {code} (at {study.code}) has uncommitted changes "
                          f"to tracked files: its runs would not be {study.code}'s")  # fmt: skip
    return commit


def check_sweep_commit(sweep: Path, commit: str, write: bool = False) -> None:
    """Refuse, with one line, a sweep folder whose ``code_commit`` names another commit than
    ``commit`` (full, or a prefix of the recorded one); ``write``: record ``commit`` where the
    folder has none yet."""
    marker = sweep / "code_commit"
    if marker.is_file():
        theirs = marker.read_text().strip()
        if not (theirs.startswith(commit) or commit.startswith(theirs)):
            raise ConfigError(f"{sweep} holds runs of code {theirs[:7]}, not {commit[:7]}: "
                              f"pass another --out, or move it away")  # fmt: skip
    elif write:
        sweep.mkdir(parents=True, exist_ok=True)
        marker.write_text(commit + "\n")


def parse_until(text: str, now: float | None = None) -> float:
    """``--until``: ``HH:MM`` (the next time the clock shows it, today or tomorrow) or an ISO
    date and time, as a ``time.time()``."""
    import datetime as dt

    now_dt = dt.datetime.fromtimestamp(time.time() if now is None else now)
    try:
        if len(text) <= 5 and ":" in text:
            hour, minute = (int(x) for x in text.split(":"))
            when = now_dt.replace(hour=hour, minute=minute, second=0, microsecond=0)
            if when <= now_dt:
                when += dt.timedelta(days=1)
        else:
            when = dt.datetime.fromisoformat(text)
    except ValueError:
        raise ConfigError(f"--until takes HH:MM or an ISO date and time, got {text!r}") from None
    return when.timestamp()


def finished(run_dir: Path, frames: int | None = None) -> bool:
    """Whether ``run_dir`` holds a run that reached its ``num_train_frames`` or stopped early (its
    curve meets its early stop's rule: the trainer stops as soon as it does), and that logged its
    final eval (:func:`ends_on_final_eval`). With ``frames``, the run must also have been given
    that ``num_train_frames`` (a run made for another budget is not this study's). False where the
    directory holds no eval log."""
    from rot.analysis.plotting import load_run
    from rot.training.eval_schedule import first_sustained

    if not (run_dir / "eval.csv").is_file():
        return False
    r = load_run(run_dir)
    cfg = r.config
    if frames is not None and int(cfg["num_train_frames"]) != frames:
        return False
    if not ends_on_final_eval(run_dir / "eval.csv", cfg):
        return False
    if int(r.frames[-1]) >= int(cfg["num_train_frames"]):
        return True
    threshold = cfg.get("early_stop_threshold")
    if threshold is None:
        return False
    hit = first_sustained(
        r.frames, r.values, threshold, int(cfg["early_stop_evals"]), r.dense, cfg["num_seed_frames"]
    )
    return hit is not None


def ends_on_final_eval(eval_csv: Path, cfg: dict) -> bool:
    """Whether the last row of ``eval_csv`` can be the trainer's final eval: a run ends at the end
    of a training episode (every episode has the task's ``T`` steps) on an eval of at least
    ``final_eval_episodes``. A run killed between the eval at its budget (or the one that stopped
    it early), which falls inside an episode, and that final eval fails this. Logs without the
    ``episode_length`` and ``num_episodes`` columns, or a config without the suite's
    ``action_repeat``, are not checked (True)."""
    with eval_csv.open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return False
    last = rows[-1]
    repeat = (cfg.get("suite") or {}).get("action_repeat")
    if not last.get("episode_length") or not last.get("num_episodes") or repeat is None:
        return True
    episode_frames = round(float(last["episode_length"])) * int(repeat)
    episodes = cfg.get("final_eval_episodes") or cfg.get("num_eval_episodes") or 0
    at_episode_end = round(float(last["frame"])) % episode_frames == 0
    return at_episode_end and float(last["num_episodes"]) >= float(episodes)


def tidy(study: Study, out: Path, results: Path = RESULTS) -> int:
    """Write the finished runs (at the study's budget, of its ``code:`` where the sweep folder
    records one) into ``benchmarks/results/<name>/evals.csv``, keeping the runs already there
    whose directories are gone. Returns how many runs the file holds (a group's, task's and
    seed's rows are one run: a ``split`` directory gives two). Two tidies of one study (two
    ``--out`` folders, two runners with ``--tidy``) take turns (:func:`rot.locks.waited_folder`
    on the results folder), so neither loses the other's runs."""
    specs = {r.name: r for r in study.runs()}
    sweep = out / "sweep"
    if study.code is not None:
        check_sweep_commit(sweep, study.code)
    dirs = [d for d in sorted(sweep.iterdir()) if d.name in specs] if sweep.is_dir() else []
    dirs = [d for d in dirs if finished(d, budget(study, specs[d.name]))]
    target = results / study.name / "evals.csv"
    with waited_folder(target.parent):  # read, merge and replace: one tidy at a time
        return _tidy_into(study, dirs, specs, sweep, target)


def _tidy_into(
    study: Study, dirs: list[Path], specs: dict[str, RunSpec], sweep: Path, target: Path
) -> int:
    """:func:`tidy`'s merge of ``dirs`` into ``target``, with the results folder held."""
    from rot.analysis import tidy as tidy_mod

    if study.blocks is not None:  # only whole (task, seed) blocks, with the committed runs
        done = {(specs[d.name].arm, specs[d.name].task, specs[d.name].seed) for d in dirs}
        whole = study.whole_blocks(done | done_runs(target))
        dirs = [d for d in dirs if (specs[d.name].arm, specs[d.name].task, specs[d.name].seed)
                in whole]  # fmt: skip
    keep = target if target.is_file() else None
    if not dirs and keep is None:
        raise ConfigError(f"study {study.name}: no finished runs under {sweep} and no {target}")
    return tidy_mod.write_tidy(
        dirs, target, label=tidy_mod.dirname_group, keep=keep, split=study.split or None
    )


def _study_paths(options: list[str], where: str) -> dict[str, str]:
    """The ``--out`` / ``--profile`` values of plot.py ``options`` (``--opt value`` or
    ``--opt=value``): relative paths in the study folder."""
    found = {}
    for i, o in enumerate(options):
        key, eq, value = o.partition("=")
        if key not in STUDY_PATHS:
            continue
        if not eq:
            value = options[i + 1] if i + 1 < len(options) else ""
        if (
            not value
            or value.startswith("-")
            or Path(value).is_absolute()
            or ".." in Path(value).parts
        ):
            raise ConfigError(
                f"{where}: 'report' option {key} needs a path relative to the study folder, "
                f"got {value!r}"
            )
        found[key] = value
    return found


def plot_command(study: Study, evals: str) -> list[str]:
    """The ``scripts/plot.py`` command of ``report:``, run in the results folder (its table names
    the figures by these relative paths): ``evals``, ``--out <name>/curves.png`` and the options,
    with ``--out`` / ``--profile`` in the study folder."""
    options = list(study.report or [])
    paths = _study_paths(options, study.name)
    args, skip = [], False
    for o in options:
        if skip:  # the value of a file option, placed below
            skip = False
            continue
        key, eq, _ = o.partition("=")
        if key in STUDY_PATHS:
            skip = not eq
            if key == "--profile":
                args += [key, f"{study.name}/{paths[key]}"]
            continue
        args.append(o)
    out = f"{study.name}/{paths.get('--out', 'curves.png')}"
    return [sys.executable, str(PLOT), evals, "--out", out, *args]


def report(study: Study, results: Path = RESULTS, reps: int = 2000, to: Path | None = None) -> Path:
    """``table.md`` of the study from its ``evals.csv``, in ``results`` (or ``to``)``/<name>/``:
    with ``report:``, what ``scripts/plot.py`` prints with those options (and its figures);
    without, the ranking table with the last-3 headline."""
    from rot.analysis import ranking, tidy

    src = results / study.name / "evals.csv"
    if not src.is_file():
        raise MissingFileError(
            f"study {study.name}: no {src} (python -m rot.launch.study tidy ...)"
        )
    dest = to if to is not None else results
    path = dest / study.name / "table.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    if study.report is not None:
        same = dest.resolve() == results.resolve()
        cmd = plot_command(study, f"{study.name}/evals.csv" if same else str(src.resolve()))
        pythonpath = [str(REPO_ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
        env = {**os.environ, "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1"),
               "PYTHONPATH": os.pathsep.join(pythonpath)}  # fmt: skip
        proc = subprocess.run(cmd, cwd=dest, env=env, stdout=subprocess.PIPE)
        if proc.returncode != 0:
            raise UserError(
                f"study {study.name}: plot.py exited {proc.returncode}: {shlex.join(cmd)}"
            )
        path.write_bytes(proc.stdout)
        return path
    runs = tidy.load_runs([src])
    done = {(r.method, r.task, r.seed) for r in runs}
    expected = {(r.arm, r.task, r.seed) for r in study.runs()}
    expected |= {(o, r.task, r.seed) for r in study.runs() for g, (_, o) in study.split.items()
                 if r.arm == g}  # fmt: skip
    partial = len(expected - done)
    head = f"# {study.name}: {len(done)} runs" + (
        f" (**partial**: {partial} of the study's runs missing)" if partial else ""
    )
    table = ranking.summary_markdown(runs, reps=reps)
    path.write_text(f"{head}\n\n{table}\n")
    return path


def report_all(results: Path = RESULTS, to: Path | None = None) -> int:
    """``report`` of every study in ``benchmarks/studies`` with a ``report:`` key and an
    ``evals.csv``, one after another; returns 1 if one failed. A study without ``report:`` (its
    table made otherwise: ``paper_table`` by ``benchmarks/paper_table.py``) is skipped."""
    failed = 0
    for name in sorted(p.stem for p in STUDIES.glob("*.yaml")):
        study = Study.load(name)
        if study.report is None:
            print(f"{name}: no report: key (see its NOTES.md), skipped", flush=True)
            continue
        if not (results / name / "evals.csv").is_file():
            print(f"{name}: no evals.csv yet, skipped", flush=True)
            continue
        try:
            print(f"{name}: -> {report(study, results, to=to)}", flush=True)
        except UserError as e:
            print(f"{name}: error: {e}", file=sys.stderr, flush=True)
            failed += 1
    return 1 if failed else 0


def _seed(text: str) -> int:
    """A ``--seeds`` item as an integer, or one clear line."""
    try:
        return int(text)
    except ValueError:
        raise ConfigError(f"--seeds takes integers, got {text!r}") from None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m rot.launch.study", description=__doc__.split("\n")[0]
    )
    parser.add_argument("command", choices=["run", "missing", "tidy", "report"])
    parser.add_argument("study", nargs="?", help="a name in benchmarks/studies/ or a YAML path")
    parser.add_argument("--all", action="store_true", help="report: every study with report:")
    parser.add_argument(
        "--to", type=Path, default=None, help="report: write under DIR/<name>/, not the results'"
    )
    parser.add_argument("--out", type=Path, default=None, help="default: runs/bench/<name>")
    parser.add_argument("--code", type=Path, default=None, help="a checkout (worktree) to run")
    parser.add_argument("--jobs", type=int, default=2, help="local parallel jobs")
    parser.add_argument("--threads", type=int, default=1, help="run: torch threads per job")
    parser.add_argument(
        "--pool", type=int, default=None,
        help="run: share N slots with the other runners given --pool (runs/.pool/)",
    )  # fmt: skip
    parser.add_argument("--launcher", default="local", choices=["local", "slurm", "basic"])
    parser.add_argument("--results", type=Path, default=RESULTS, help="the studies' results")
    parser.add_argument("--dry-run", action="store_true", help="print the commands only")
    parser.add_argument(
        "--until", default=None, help="run: start no batch after HH:MM (or an ISO date and time)"
    )
    parser.add_argument(
        "--tasks", default=None, help="run, missing: only these tasks (comma-separated)"
    )
    parser.add_argument(
        "--seeds", default=None, help="run, missing: only these seeds (comma-separated)"
    )
    parser.add_argument(
        "--longest-first", action="store_true", help="run: the largest budgets first"
    )
    parser.add_argument(
        "--tidy", action="store_true",
        help="run: tidy into the results' evals.csv as each run ends (commit it as you go)",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.all == (args.study is not None) or (args.all and args.command != "report"):
        parser.error("name one study, or report --all")
    try:
        if args.all:
            return report_all(args.results, args.to)
        study = Study.load(args.study)
        out = (args.out or REPO_ROOT / "runs" / "bench" / study.name).resolve()
        only = select(
            study,
            args.tasks.split(",") if args.tasks is not None else None,
            [_seed(x) for x in args.seeds.split(",")] if args.seeds is not None else None,
        )
        if args.command == "missing":
            todo = missing(study, args.results / study.name / "evals.csv")
            todo = [r for r in todo if only is None or r in only]
            for r in todo:
                print(r.name)
            untidied = sum(finished(out / "sweep" / r.name, budget(study, r)) for r in todo)
            more = f" ({untidied} of them finished, not tidied yet)" if untidied else ""
            runs = len(study.runs()) if only is None else len(only)
            print(f"{len(todo)} of {runs} runs missing{more}", file=sys.stderr)
        elif args.command == "run":
            code = (args.code or REPO_ROOT).resolve()
            commit = check_code(study, code, pinned=args.code is not None)
            launcher = {  # basic: Hydra's own, one job after another
                "local": ["hydra/launcher=local", f"hydra.launcher.n_jobs={args.jobs}"],
                "slurm": ["hydra/launcher=slurm"],
                "basic": [],
            }[args.launcher]
            jobs = args.jobs if args.launcher == "local" else 1  # SLURM: one batch at a time
            until = parse_until(args.until) if args.until else None
            pool = Pool(POOL, args.pool) if args.pool is not None else None
            with contextlib.nullcontext() if args.dry_run else one_runner(study, out):
                failed = run(study, out, code, launcher, args.dry_run, args.results, jobs, until,
                             commit, args.threads, pool, args.tidy, only,
                             args.longest_first)  # fmt: skip
            return 1 if failed else 0
        elif args.command == "tidy":
            n = tidy(study, out, args.results)
            print(f"{n} runs -> {args.results / study.name / 'evals.csv'}")
        else:
            print(f"-> {report(study, args.results, to=args.to)}")
    except UserError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
