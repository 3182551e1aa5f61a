"""Checkpoints: a dict of state_dicts + counters + the resolved config, written atomically and
read with ``torch.load(weights_only=True)``.

Every checkpoint (BC weights, a trained expert, a run's) starts from :func:`agent_checkpoint`:
what it was trained for (``meta``), the run's resolved config and the agent's state; whoever
loads one checks its ``meta`` with :func:`check_meta`.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from rot.errors import CheckpointError, MissingFileError

FORMAT_VERSION = 1


def meta(cfg: DictConfig, agent) -> dict:
    """What a checkpoint was trained for (checked when it is loaded): suite, task, obs type and
    shapes, seed."""
    return {
        "suite": cfg.suite.name,
        "task": cfg.task.name,
        "obs_type": cfg.obs_type,
        "obs_shape": list(agent.obs_shape),
        "action_shape": list(agent.action_shape),
        "seed": int(cfg.seed),
    }


def agent_checkpoint(cfg: DictConfig, agent, kind: str, **extra) -> dict:
    """The dict every checkpoint starts from: ``kind`` (``bc``, ``expert``, ``run``), :func:`meta`,
    the resolved config (the agent is rebuilt from it), the agent's state, and ``extra``."""
    return {
        "kind": kind,
        "meta": meta(cfg, agent),
        "config": OmegaConf.to_yaml(cfg, resolve=True),
        "agent": agent.state_dict(),
        **extra,
    }


def check_meta(state: dict, expect: dict, what: str) -> None:
    """Raise :class:`CheckpointError` unless ``state``'s meta has every ``expect`` value.

    ``what`` names the checkpoint in the message: ``BC checkpoint <path>``."""
    got = state.get("meta", {})
    for key, want in expect.items():
        if got.get(key) != want:
            raise CheckpointError(
                f"{what} was trained for {key}={got.get(key)!r}, this run needs {want!r}"
            )


def save(path: str | Path, state: dict) -> None:
    """Write ``state`` to ``path`` via a temporary file (this process's own) and an atomic
    rename: two processes that save one path at once each leave it whole."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        torch.save({"format_version": FORMAT_VERSION, **state}, tmp)
    except (OSError, RuntimeError) as e:  # a full disk, a quota: the old checkpoint stays
        tmp.unlink(missing_ok=True)
        raise OSError(
            f"could not write checkpoint {path} ({type(e).__name__}: {e}); the previous "
            f"checkpoints are untouched"
        ) from e
    os.replace(tmp, path)


def load(path: str | Path, map_location="cpu") -> dict:
    """Load a checkpoint written by :func:`save` (tensors and plain containers only)."""
    path = Path(path)
    if path.is_dir():
        path = path / "state.pt"
    if not path.is_file():
        raise MissingFileError(f"checkpoint {path} not found")
    try:
        state = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as e:  # noqa: BLE001 - any unpickling failure is a bad file
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(e).__name__}: {e})") from e
    if not isinstance(state, dict) or state.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{path}: not a rot checkpoint of format {FORMAT_VERSION}")
    return state


def save_run_checkpoint(run_dir: Path, frame: int, state: dict) -> Path:
    """``checkpoints/<frame>/state.pt``, then ``checkpoints/last`` points at it (atomic swap)."""
    ckpt_dir = run_dir / "checkpoints"
    target = ckpt_dir / str(frame)
    save(target / "state.pt", state)
    tmp_link = ckpt_dir / "last.tmp"
    if tmp_link.is_symlink() or tmp_link.exists():
        tmp_link.unlink() if tmp_link.is_symlink() else shutil.rmtree(tmp_link)
    os.symlink(str(frame), tmp_link)
    os.replace(tmp_link, ckpt_dir / "last")
    return target
