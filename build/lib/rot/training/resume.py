"""Where a run continues: its own run dir, an earlier run of the same method and seed, or none."""

from __future__ import annotations

import shutil
from pathlib import Path

from omegaconf import DictConfig

from rot.errors import ConfigError, MissingFileError, RunDirError

RESUME_CHOICES = ("auto", True, False)
LOG_FILES = ("train.csv", "eval.csv")


def _has_checkpoint(run_dir: Path) -> bool:
    return (run_dir / "checkpoints" / "last" / "state.pt").is_file()


def _has_logs(run_dir: Path) -> bool:
    return any((run_dir / f).exists() for f in LOG_FILES)


def resolve(
    cfg: DictConfig, run_dir: str | Path, method: str | None = None
) -> tuple[Path, Path | None]:
    """``(run dir to write, checkpoint to resume from or None)`` for ``cfg.resume``.

    - a run dir with a checkpoint: resumed (``auto``/``true``), refused with ``false``;
    - ``true`` and a fresh run dir: the newest sibling ``*_<method>_s<seed>`` dir with a checkpoint
      (the default run dirs are ``<time>_<method>_s<seed>``); the fresh dir, holding only Hydra's
      ``.hydra``, is removed;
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
        if run_dir.is_dir() and {p.name for p in run_dir.iterdir()} <= {".hydra"}:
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
