"""Rebuild a run from its checkpoint and evaluate it (``scripts/eval.py``)."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from rot import paths
from rot.config_check import check_config
from rot.training import checkpoint, factory
from rot.training.eval_episodes import evaluate
from rot.training.video import VideoRecorder
from rot.utils import resolve_device, set_seed


def evaluate_checkpoint(cfg: DictConfig, out_dir: str | Path) -> dict[str, float]:
    """Load ``cfg.checkpoint`` with its own saved config, run ``cfg.num_eval_episodes`` episodes,
    write ``eval.json`` (and a video) to ``out_dir``."""
    check_config(cfg, "eval")
    state = checkpoint.load(paths.resolve(cfg.checkpoint))
    run_cfg = OmegaConf.create(state["config"])
    seed = cfg.seed if cfg.seed is not None else run_cfg.seed + run_cfg.eval_seed_offset
    set_seed(seed)
    device = resolve_device(cfg.device)
    env = factory.make_eval_env(run_cfg, seed=seed, record_pixels=cfg.save_video)
    try:
        agent = factory.make_agent(run_cfg, env, device)
        agent.load_state_dict(state["agent"])
        out_dir = Path(out_dir)
        video = VideoRecorder(out_dir / "videos") if cfg.save_video else None
        step = int(state.get("counters", {}).get("step", 0))
        metrics = evaluate(
            agent,
            env,
            cfg.num_eval_episodes,
            step,
            run_cfg.suite.strict_success_steps,
            video,
            success_at_end=bool(run_cfg.suite.get("success_at_end", False)),
        )
    finally:
        env.close()
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "eval.json").write_text(
        json.dumps({"checkpoint": str(cfg.checkpoint), "seed": seed, **metrics}, indent=2)
    )
    return metrics
