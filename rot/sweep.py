"""Hydra multirun support: make sure a sweep's BC checkpoints exist before any job starts.

A ROT / RDAC / BC+OT sweep needs one BC checkpoint per (suite, task, obs_type, seed, ...). Without
this check, parallel or SLURM jobs would each fail (or worse, race to pretrain the same weights).
``train_rot.yaml`` registers :class:`BCCheckpoints` as a Hydra callback;
``pretrain_missing_bc=true`` pretrains the missing checkpoints first, one after another, into
``<sweep dir>/bc/``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf


def job_overrides(config: DictConfig) -> list[list[str]]:
    """The override list of every job of the multirun ``config`` (the basic sweeper's grid)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(list(config.hydra.overrides.task))
    batches = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    return [job for batch in batches for job in batch]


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
        if key.startswith("hydra") or OmegaConf.select(pretrain_cfg, key) is None:
            continue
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

        from rot import factory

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
        self._pretrain(commands, Path(config.hydra.sweep.dir) / "bc")

    @staticmethod
    def _pretrain(commands: dict[Path, list[str]], root: Path) -> None:
        from hydra import compose

        from rot.bc import pretrain_bc
        from rot.utils import setup_rendering

        setup_rendering()
        for i, (path, overrides) in enumerate(commands.items()):
            cfg = compose("pretrain_bc", overrides=overrides)
            run_dir = root / f"{i}_bc_{cfg.task.name}_{cfg.obs_type}_s{cfg.seed}"
            print(f"[sweep] pretraining the missing BC checkpoint {path} ({run_dir})", flush=True)
            run_dir.mkdir(parents=True, exist_ok=True)
            OmegaConf.save(cfg, run_dir / "config.yaml", resolve=True)  # plot.py reads it
            written, _ = pretrain_bc(cfg, run_dir)
            if Path(written).resolve() != path.resolve():
                raise RuntimeError(f"BC pretraining wrote {written}, the sweep expects {path}")
