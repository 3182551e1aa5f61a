"""Default locations under the repository: shipped demos and BC weights."""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def resolve(path: str | Path) -> Path:
    """Relative paths are taken from the repository root (scripts may run from anywhere)."""
    p = Path(path).expanduser()
    return p if p.is_absolute() else REPO_ROOT / p


def demo_path(demo_dir: str | Path, suite: str, task: str) -> Path:
    """``<demo_dir>/<suite>/<task>/demos.npz``."""
    return resolve(demo_dir) / suite / task / "demos.npz"


def demo_file(cfg) -> Path:
    """A run's demo file: ``cfg.demo_path``, else ``<cfg.demo_dir>/<suite>/<task>/demos.npz``
    (training reads it, ``scripts/collect_demos.py`` writes it)."""
    if cfg.get("demo_path"):
        return resolve(cfg.demo_path)
    return demo_path(cfg.demo_dir, cfg.suite.name, cfg.task.name)


def bc_checkpoint_path(
    weights_dir: str | Path, suite: str, task: str, obs_type: str, seed: int
) -> Path:
    """``<weights_dir>/<suite>_<obs_type>/<task>/seed<seed>/bc.pt``."""
    return resolve(weights_dir) / f"{suite}_{obs_type}" / task / f"seed{seed}" / "bc.pt"
