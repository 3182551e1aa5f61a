"""The particle figure: a policy's rollout from a given start, drawn over the map."""

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from rot.data import particle_trajectories
from rot.training.bc import pretrain_bc

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")


@pytest.fixture(scope="module")
def bc_ckpt(tmp_path_factory):
    root = tmp_path_factory.mktemp("particle")
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        cfg = compose(
            "pretrain_bc",
            [
                "suite=particle",
                "task=particle_around",
                "device=cpu",
                "agent.hidden_dim=32",
                "bc_steps=20",
                "eval_every_steps=20",
                "num_eval_episodes=1",
                "use_tensorboard=false",
                f"weights_dir={root}",
            ],
        )
    path, _ = pretrain_bc(cfg, root / "run")
    return path, cfg


def test_rollout_starts_where_asked_and_plot_writes_png(bc_ckpt, tmp_path):
    path, cfg = bc_ckpt
    starts = [(0.1, 0.9), (0.05, 0.6)]
    paths = [particle_trajectories.rollout(path, s) for s in starts]
    for p, s in zip(paths, starts, strict=True):
        assert p.shape == (61, 2) and np.allclose(p[0], s)  # no start noise in the figure
        assert (np.linalg.norm(p - 0.5, axis=1) >= 0.3 - 1e-6).all()  # never inside the obstacle
    out = tmp_path / "fig.png"
    particle_trajectories.plot({"demo": [paths[0]], "bc": paths}, cfg.task, starts, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
