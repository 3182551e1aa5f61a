"""Phase 1: behaviour cloning of encoder + actor on the demos, saved where ROT finds it."""

from __future__ import annotations

import time
from pathlib import Path

from omegaconf import DictConfig

from rot.config_check import check_config
from rot.data.demos import ExpertSampler
from rot.training import checkpoint, factory
from rot.training.eval_episodes import evaluate
from rot.training.logger import Logger, eval_result, progress
from rot.utils import resolve_device, rng_state, set_seed


def pretrain_bc(cfg: DictConfig, run_dir: str | Path) -> tuple[Path, dict[str, float]]:
    """Train for ``cfg.bc_steps`` steps; evaluate every ``cfg.eval_every_steps`` and at the end.

    Writes the checkpoint to ``cfg.bc_checkpoint`` or the default location
    ``weights/<suite>_<obs_type>/<task>/seed<k>/bc.pt``. Returns ``(path, last eval metrics)``.
    """
    check_config(cfg, "pretrain_bc")
    set_seed(cfg.seed)
    device = resolve_device(cfg.device)
    train_env, eval_env = factory.make_train_eval_envs(cfg, cfg.save_video)
    logger = Logger(run_dir, use_tensorboard=cfg.use_tensorboard)
    try:
        demos = factory.load_task_demos(cfg, train_env)
        agent = factory.make_agent(cfg, train_env, device)
        sampler = ExpertSampler(demos, train_env.obs_spec, device, seed=cfg.seed)
        print(
            f"BC on {len(demos)} demo(s), {len(sampler)} (obs, action) pairs, {cfg.bc_steps} steps",
            flush=True,
        )
        eval_rng = eval_env.suite_env.get_rng_state()
        metrics: dict[str, float] = {}
        start = time.perf_counter()
        has_success = cfg.suite.get("has_success", True)
        for step in range(1, cfg.bc_steps + 1):
            train = agent.bc_update(sampler.sample(cfg.batch_size))
            if step % cfg.log_every_steps == 0:
                train["time/steps_per_s"] = step / (time.perf_counter() - start)
                logger.log("train", 0, step, train)
            if step % cfg.eval_every_steps == 0 or step == cfg.bc_steps:
                metrics = evaluate(
                    agent,
                    eval_env,
                    cfg.num_eval_episodes,
                    step,
                    cfg.suite.strict_success_steps,
                    env_rng_state=eval_rng,
                    success_at_end=cfg.suite.success_at_end,
                )
                metrics.update({f"bc/{k.split('/')[-1]}": v for k, v in train.items()})
                logger.log("eval", 0, step, metrics)
                print(
                    f"bc step {step:>6d} | loss {train['bc/pretrain_loss']:.3g} | "
                    f"{eval_result(metrics, has_success)} | "
                    f"{step / (time.perf_counter() - start):.1f} steps/s | step "
                    f"{progress(step, cfg.bc_steps, 0, time.perf_counter() - start)}",
                    flush=True,
                )
        path = factory.bc_checkpoint_file(cfg)
        checkpoint.save(
            path, checkpoint.agent_checkpoint(cfg, agent, "bc", eval=metrics, rng=rng_state())
        )
        print(f"BC checkpoint written to {path}", flush=True)
        return path, metrics
    finally:
        logger.close()
        train_env.close()
        eval_env.close()
