"""Hydra multirun support: make sure a sweep's BC checkpoints exist before any job starts.

A ROT / RDAC / BC+OT sweep needs one BC checkpoint per (suite, task, obs_type, seed, ...). Without
this check, parallel or SLURM jobs would each fail (or worse, race to pretrain the same weights).
``train_rot.yaml`` registers :class:`BCCheckpoints` as a Hydra callback;
``pretrain_missing_bc=true`` pretrains the missing checkpoints first into ``<sweep dir>/bc/``:
one after another on this machine, or, when the sweep goes to SLURM (``hydra/launcher=slurm``),
as one SLURM job array with the sweep's resources, waited for before the sweep's jobs are sent.
On this machine, two sweeps started at once that need the same checkpoint do not both pretrain
it: each holds a lock file beside it while it checks and pretrains, and the second finds it made.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from rot.launch.multirun import job_overrides
from rot.locks import waited

_ABSENT = object()


def pretrain_overrides(job: list[str], pretrain_cfg: DictConfig) -> list[str]:
    """The job's overrides that ``pretrain_bc`` also has (task, seed, agent, demos, device, ...);
    train-only keys (method, rewarder, frames) and hydra keys are dropped. ``+key=v`` (a BC-only
    key such as ``+bc_steps=500`` added to the sweep) becomes ``key=v``."""
    keep = []
    for item in job:
        if item.startswith("~") or "=" not in item:
            continue
        key, value = item.split("=", 1)
        key = key.lstrip("+")
        if (
            key.startswith("hydra")
            or OmegaConf.select(pretrain_cfg, key, default=_ABSENT) is _ABSENT
        ):
            continue  # a key pretrain_bc has with a null default (demo_path=...) is kept
        keep.append(f"{key}={value}")
    return keep


class BCCheckpoints(Callback):
    """Hydra callback: before a multirun starts, find the BC checkpoints its jobs need.

    Args:
        pretrain_missing: pretrain the missing ones (sequentially, before any job); otherwise
            stop with the list and the commands that make them.
    """

    def __init__(self, pretrain_missing: bool = False) -> None:
        self.pretrain_missing = bool(pretrain_missing)

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from hydra import compose

        from rot.training import factory

        name = config.hydra.job.config_name
        missing: dict[Path, list[str]] = {}
        for job in job_overrides(config):
            cfg = compose(name, overrides=job)
            if factory.needs_bc_checkpoint(cfg):
                path = factory.bc_checkpoint_file(cfg)
                if not path.is_file():
                    missing.setdefault(path, job)
        if not missing:
            return
        base = compose("pretrain_bc")
        commands = {p: pretrain_overrides(job, base) for p, job in missing.items()}
        if not self.pretrain_missing:
            lines = "\n".join(
                f"  {p}\n    python scripts/pretrain_bc.py {' '.join(c)}"
                for p, c in commands.items()
            )
            # Hydra turns a callback's exceptions into warnings; SystemExit stops the sweep.
            raise SystemExit(
                f"error: {len(missing)} BC checkpoint(s) this sweep needs do not exist:\n{lines}\n"
                f"Run those commands, or add pretrain_missing_bc=true to pretrain them first."
            )
        root = Path(config.hydra.sweep.dir) / "bc"
        runs = [
            (overrides, str(root / f"{i}_bc_{_run_name(overrides)}"), str(path))
            for i, (path, overrides) in enumerate(commands.items())
        ]
        for _, run_dir, bc_path in runs:
            print(
                f"[sweep] pretraining the missing BC checkpoint {bc_path} ({run_dir})", flush=True
            )
        from rot.launch.slurm import is_slurm, run_jobs

        if is_slurm(config.hydra.launcher):  # as SLURM jobs, with the sweep's resources
            columns = [list(col) for col in zip(*runs, strict=True)]
            run_jobs(config.hydra.launcher, root / ".submitit" / "%j", pretrain_job, *columns)
        else:
            pretrain_here(runs)


def pretrain_here(runs: list[tuple[list[str], str, str]]) -> None:
    """Pretrain ``(overrides, run_dir, checkpoint)`` one after another on this machine, each
    under its checkpoint's lock; one another sweep made meanwhile is skipped."""
    for overrides, run_dir, bc_path in runs:
        with waited(Path(bc_path + ".lock")):  # sweeps at once pretrain it once
            if Path(bc_path).is_file():
                print(f"[sweep] {bc_path} was pretrained meanwhile by another sweep", flush=True)
                continue
            pretrain_job(overrides, run_dir, bc_path)


def _run_name(overrides: list[str]) -> str:
    """``<task>_<obs_type>_s<seed>`` of the ``pretrain_bc`` run with ``overrides``."""
    from hydra import compose

    cfg = compose("pretrain_bc", overrides=overrides)
    return f"{cfg.task.name}_{cfg.obs_type}_s{cfg.seed}"


def pretrain_job(overrides: list[str], run_dir: str, expected: str) -> str:
    """Pretrain one BC checkpoint (``pretrain_bc`` with ``overrides``) in ``run_dir``, here or
    as a SLURM job (a fresh process: it composes the config itself); checks it was written to
    ``expected`` and returns that path."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from rot.paths import REPO_ROOT
    from rot.schemas import register_configs
    from rot.training.bc import pretrain_bc
    from rot.utils import setup_rendering

    setup_rendering()
    register_configs()
    if GlobalHydra.instance().is_initialized():  # inside the sweep's own process
        cfg = compose("pretrain_bc", overrides=overrides)
    else:
        with initialize_config_dir(config_dir=str(REPO_ROOT / "cfgs"), version_base="1.3"):
            cfg = compose("pretrain_bc", overrides=overrides)
    path = Path(run_dir)
    path.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, path / "config.yaml", resolve=True)  # plot.py reads it
    written, _ = pretrain_bc(cfg, path)
    if Path(written).resolve() != Path(expected).resolve():
        raise RuntimeError(f"BC pretraining wrote {written}, the sweep expects {expected}")
    return str(written)
