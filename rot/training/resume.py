"""Where a run continues: its own run dir, an earlier run of the same method and seed, or none;
and the run dir held by the one process that writes it, its config included (:func:`claimed`)."""

from __future__ import annotations

import contextlib
import copy
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, cast

from omegaconf import DictConfig, OmegaConf, read_write

from rot.errors import ConfigError, MissingFileError, RunDirError
from rot.locks import held, holder

if TYPE_CHECKING:
    from rot.training.trainer import Trainer

RESUME_CHOICES = ("auto", True, False)
LOG_FILES = ("train.csv", "eval.csv")
LOCK_FILE = ".run.lock"
"""In a run dir: the ``flock`` of the process writing it (:func:`hold`), and its ``host:pid``."""


def _has_checkpoint(run_dir: Path) -> bool:
    return (run_dir / "checkpoints" / "last" / "state.pt").is_file()


def in_use(run_dir: Path) -> str | None:
    """The ``host:pid`` of the run writing ``run_dir`` now (:func:`hold`), or None."""
    return holder(run_dir / LOCK_FILE)


def _made_by_this_start(path: Path) -> bool:
    """What a fresh run dir holds before the run writes anything: Hydra's job log
    (``<script>.log``), the lock (:data:`LOCK_FILE`), and ``.hydra/`` where Hydra wrote it (a
    ``hydra.output_subdir`` given)."""
    return path.name in (".hydra", LOCK_FILE) or (path.suffix == ".log" and path.is_file())


def _has_logs(run_dir: Path) -> bool:
    return any((run_dir / f).exists() for f in LOG_FILES)


def resolve(
    cfg: DictConfig, run_dir: str | Path, method: str | None = None
) -> tuple[Path, Path | None]:
    """``(run dir to write, checkpoint to resume from or None)`` for ``cfg.resume``.

    - a run dir with a checkpoint: resumed (``auto``/``true``), refused with ``false``;
    - ``true`` and a fresh run dir: the newest sibling ``*_<method>_s<seed>`` dir with a checkpoint
      (the default run dirs are ``<time>_<method>_s<seed>``); the fresh dir, holding only what
      its start made (Hydra's job log, the lock), is removed;
    - logs but no checkpoint (killed before the first save): nothing to continue, the stale logs
      and episode files are cleared and the run starts over.
    """
    resume = cfg.resume
    if resume not in RESUME_CHOICES:
        raise ConfigError(f"resume must be auto, true or false, got {resume!r}")
    run_dir = Path(run_dir)
    if _has_checkpoint(run_dir):
        if resume is False:
            raise RunDirError(
                f"{run_dir} already holds a run; pass resume=true (or auto) to continue it, "
                f"or choose another hydra.run.dir"
            )
        return run_dir, run_dir / "checkpoints" / "last"
    if resume is True:
        suffix = f"_{method}_s{cfg.seed}" if method else f"_s{cfg.seed}"
        earlier = sorted(
            d
            for d in run_dir.parent.glob(f"*{suffix}")
            if d != run_dir and d.is_dir() and _has_checkpoint(d)
        )
        if not earlier:
            raise MissingFileError(
                f"resume=true: no checkpoint in {run_dir} nor in an earlier '*{suffix}' run under "
                f"{run_dir.parent}; pass hydra.run.dir=<the run to continue>"
            )
        if run_dir.is_dir() and all(_made_by_this_start(p) for p in run_dir.iterdir()):
            shutil.rmtree(run_dir)
        return earlier[-1], earlier[-1] / "checkpoints" / "last"
    if _has_logs(run_dir):
        if resume is False:
            raise RunDirError(f"{run_dir} already holds a run's logs; choose another dir")
        for f in LOG_FILES:
            (run_dir / f).unlink(missing_ok=True)
        for d in ("episodes", "tb", "checkpoints"):
            shutil.rmtree(run_dir / d, ignore_errors=True)
    return run_dir, None


@contextlib.contextmanager
def hold(run_dir: Path) -> Iterator[None]:
    """Hold ``run_dir`` for this process until the block ends (:func:`rot.locks.held` on
    ``<run_dir>/.run.lock``): a second process (or block) that asks for the same dir is refused
    in one line, so two runs never write, resume or clear one dir at once."""

    def busy(who: str) -> str:
        return (
            f"{run_dir} is in use by another run ({who}); wait for it to end or stop it: two "
            f"runs in one dir would corrupt both"
        )

    with held(run_dir / LOCK_FILE, busy, RunDirError):
        yield


@contextlib.contextmanager
def claimed(
    cfg: DictConfig, run_dir: str | Path, method: str | None = None
) -> Iterator[tuple[Path, Path | None]]:
    """:func:`resolve`, with ``run_dir`` held (:func:`hold`) before anything in it is read or
    cleared, and the dir it returns held until the block ends (with ``resume=true``, an earlier
    run's: held too, before it is resumed). The block writes the run's config in it
    (:func:`save_config`) once the run is built, a resume's checks passed. Before it is resumed,
    what a killed save left in its checkpoints is removed (:func:`_clear_cut_saves`)."""
    run_dir = Path(run_dir)
    with contextlib.ExitStack() as stack:
        stack.enter_context(hold(run_dir))
        target, checkpoint = resolve(cfg, run_dir, method)
        if target != run_dir:
            stack.enter_context(hold(target))
        if checkpoint is not None:
            _clear_cut_saves(target)
        yield target, checkpoint


def _clear_cut_saves(run_dir: Path) -> None:
    """Remove what a save cut off by a kill left in ``run_dir``'s checkpoints: its temporary
    file (``checkpoint.save``'s ``state.pt.<pid>.tmp``), and the frame's dir where it held only
    that. The dir is held (:func:`hold`), so no save in it is under way."""
    for frame_dir in (run_dir / "checkpoints").iterdir():
        if frame_dir.is_symlink() or not frame_dir.is_dir():  # ``last``: one of the frame dirs
            continue
        for tmp in frame_dir.glob("*.tmp"):
            if tmp.is_file() or tmp.is_symlink():
                tmp.unlink()
        if not any(frame_dir.iterdir()):
            frame_dir.rmdir()


def trained(
    cfg: DictConfig, run_dir: str | Path, method: str | None = None
) -> tuple[Trainer, dict[str, float]]:
    """A training script's run, start to end: the run dir :func:`claimed`, the
    :class:`~rot.training.trainer.Trainer` built in it (from its checkpoint where it resumes),
    the config written once it is built (:func:`save_config`: a resume refused by its checks
    leaves the config as it was), then trained. ``(trainer, its last eval's metrics)``."""
    from rot.training.trainer import Trainer

    with claimed(cfg, run_dir, method) as (target, checkpoint):
        print(f"run dir: {target}", flush=True)
        trainer = Trainer(cfg, target, resume_from=checkpoint)
        save_config(target, cfg)
        return trainer, trainer.train()


def save_config(run_dir: Path, cfg: DictConfig) -> None:
    """Write the run's config to ``<run_dir>/.hydra/``, the files Hydra writes at a job's start,
    byte for byte: ``config.yaml`` (``cfg``) and, in a Hydra job, ``hydra.yaml`` and
    ``overrides.yaml``. The scripts that hold their run dir (``train_rot``, ``train_expert``) set
    ``hydra.output_subdir: null`` and call this inside :func:`claimed` once their run is built
    (:func:`trained`): a process refused the dir changes nothing in it, and a resume refused by
    its checks nothing but a killed save's leftovers (:func:`claimed`). With ``resume=true`` the
    earlier run's dir gets the config that continues it (its ``hydra.yaml`` names that dir as the
    output dir; the command's own dir is gone). Each file is replaced whole: a reader
    (``plot.py``, a study's runner) never sees half of one."""
    from hydra.core.hydra_config import HydraConfig

    files: dict[str, object] = {"config.yaml": cfg}
    if HydraConfig.initialized():
        hydra_cfg = cast(DictConfig, HydraConfig.instance().cfg)  # {"hydra": the job's node}
        if Path(hydra_cfg.hydra.runtime.output_dir) != Path(run_dir):  # resume=true
            hydra_cfg = copy.deepcopy(hydra_cfg)
            with read_write(hydra_cfg.hydra):  # set_config made it read-only
                hydra_cfg.hydra.runtime.output_dir = str(run_dir)
        files["hydra.yaml"] = hydra_cfg
        files["overrides.yaml"] = HydraConfig.get().overrides.task
    out = run_dir / ".hydra"
    out.mkdir(parents=True, exist_ok=True)
    for name, conf in files.items():
        part = out / f".{name}.part"
        part.write_text(OmegaConf.to_yaml(conf), encoding="utf-8")
        os.replace(part, out / name)
