"""Phase 2: the online loop of Algorithm 1 (env -> episode -> rewarder -> replay -> update)."""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot import checkpoint, factory
from rot.demos import ExpertSampler
from rot.episode import EpisodeBuilder
from rot.evaluate import evaluate
from rot.logger import Logger, summary_line
from rot.replay import ReplayBuffer
from rot.utils import resolve_device, rng_state, set_seed
from rot.video import VideoRecorder


class Trainer:
    """Builds every piece from ``cfg`` and runs ``cfg.num_train_frames`` frames.

    Args:
        cfg: the resolved ``train_rot`` config.
        run_dir: where logs, checkpoints and videos go.
    """

    def __init__(self, cfg: DictConfig, run_dir: str | Path) -> None:
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        set_seed(cfg.seed)
        self.device = resolve_device(cfg.device)
        self.train_env, self.eval_env = factory.make_train_eval_envs(cfg, cfg.save_video)
        self._eval_rng = self.eval_env.suite_env.get_rng_state()
        self.demos = factory.load_task_demos(cfg, self.train_env)
        self.agent = factory.make_agent(cfg, self.train_env, self.device)
        self.bc_path = factory.load_bc_into(self.agent, cfg) if cfg.load_bc else None
        self.expert = ExpertSampler(
            self.demos, cfg.obs_type, cfg.suite.frame_stack, self.device, seed=cfg.seed
        )
        self.rewarder = factory.make_rewarder(cfg, self.demos, self.agent, self.device)
        unstacked = (3, cfg.suite.img_size, cfg.suite.img_size)
        pixels = cfg.obs_type == "pixels"
        self.replay = ReplayBuffer(
            capacity=cfg.replay_buffer_size,
            obs_shape=unstacked if pixels else self.train_env.observation_shape,
            obs_dtype=np.uint8 if pixels else np.float32,
            action_dim=self.train_env.action_shape[0],
            nstep=cfg.nstep,
            discount=cfg.discount,
            frame_stack=cfg.suite.frame_stack if pixels else 1,
            device=self.device,
            seed=cfg.seed,
        )
        self.logger = Logger(self.run_dir, use_tensorboard=cfg.use_tensorboard)
        self.video = VideoRecorder(self.run_dir / "videos") if cfg.save_video else None
        self.action_repeat = cfg.suite.action_repeat
        self.step = 0
        self.episode = 0
        self._last_eval_frame = -1

    @property
    def frame(self) -> int:
        return self.step * self.action_repeat

    def eval(self) -> dict[str, float]:
        self.eval_env.suite_env.set_rng_state(self._eval_rng)  # same eval episodes every time
        metrics = evaluate(
            self.agent,
            self.eval_env,
            self.cfg.num_eval_episodes,
            self.step,
            self.cfg.suite.strict_success_steps,
            self.video,
            f"eval_{self.frame}",
        )
        metrics["eval/episode"] = float(self.episode)
        self._last_eval_frame = self.frame
        self.logger.log("eval", self.frame, self.step, metrics)
        print(
            summary_line(
                "eval",
                self.frame,
                metrics,
                ["eval/success_rate", "eval/success_rate_strict", "eval/episode_reward"],
            ),
            flush=True,
        )
        return metrics

    def save(self) -> Path:
        state = {
            "meta": factory.meta(self.cfg, self.agent),
            "config": factory.config_yaml(self.cfg),
            "agent": self.agent.state_dict(),
            "rewarder": self.rewarder.state_dict(),
            "counters": {"step": self.step, "episode": self.episode, "frame": self.frame},
            "rng": rng_state(),
        }
        return checkpoint.save_run_checkpoint(self.run_dir, self.frame, state)

    def train(self) -> dict[str, float]:
        """Run to ``num_train_frames``; returns the last eval metrics."""
        cfg = self.cfg
        seed_steps = cfg.num_seed_frames // self.action_repeat
        update_every = cfg.agent_update_every_steps
        next_eval = next_save = next_log = 0
        builder = EpisodeBuilder()
        ts = self.train_env.reset()
        builder.start(ts)
        update_sums: dict[str, float] = defaultdict(float)
        update_count = 0
        timers = defaultdict(float)
        start = last_time = time.perf_counter()
        last_frame = 0
        eval_metrics: dict[str, float] = {}
        try:
            while True:
                if self.frame >= next_eval:
                    eval_metrics = self.eval()
                    next_eval += cfg.eval_every_frames
                if ts.last:
                    t0 = time.perf_counter()
                    episode = builder.build()
                    ot_metrics = self.rewarder.relabel(
                        episode,
                        self.agent.feature_processor(),
                        frames=len(episode) * self.action_repeat,
                    )
                    timers["rewarder"] += time.perf_counter() - t0
                    self.replay.add_episode(episode, cfg.obs_type)
                    self.episode += 1
                    row = {
                        "train/episode": float(self.episode),
                        "train/episode_reward": float(episode.env_rewards.sum()),
                        "train/episode_length": float(len(episode)),
                        "train/success": float(episode.successes.any()),
                        "train/buffer_size": float(len(self.replay)),
                        **ot_metrics,
                    }
                    if update_count:
                        row.update({k: v / update_count for k, v in update_sums.items()})
                    now = time.perf_counter()
                    row["time/fps"] = (self.frame - last_frame) / max(now - last_time, 1e-9)
                    row["time/total"] = now - start
                    row.update({f"time/{k}": v for k, v in timers.items()})
                    self.logger.log("train", self.frame, self.step, row)
                    if self.frame >= next_log:
                        print(
                            summary_line(
                                "train",
                                self.frame,
                                row,
                                [
                                    "train/episode",
                                    "ot/return",
                                    "train/success",
                                    "bc/lambda",
                                    "time/fps",
                                ],
                            ),
                            flush=True,
                        )
                        next_log += cfg.log_every_frames
                    last_time, last_frame = now, self.frame
                    update_sums.clear()
                    update_count = 0
                    if self.frame >= next_save and cfg.save_every_frames > 0:
                        self.save()
                        next_save = self.frame + cfg.save_every_frames
                    if self.frame >= cfg.num_train_frames:
                        break
                    ts = self.train_env.reset()
                    builder.start(ts)
                t0 = time.perf_counter()
                action = self.agent.act(ts.observation, self.step, eval_mode=False)
                timers["act"] += time.perf_counter() - t0
                if self.step >= seed_steps and self.step % update_every == 0 and len(self.replay):
                    t0 = time.perf_counter()
                    batch = self.replay.sample(cfg.batch_size)
                    expert = self.expert.sample(cfg.batch_size) if cfg.bc_regularize else None
                    timers["sample"] += time.perf_counter() - t0
                    t0 = time.perf_counter()
                    metrics = self.agent.update(batch, expert, self.step)
                    timers["update"] += time.perf_counter() - t0
                    if not all(np.isfinite(v) for v in metrics.values()):
                        bad = {k: v for k, v in metrics.items() if not np.isfinite(v)}
                        self.save()
                        raise FloatingPointError(
                            f"non-finite update metrics at step {self.step} (frame {self.frame}):"
                            f" {bad}; last checkpoint saved in {self.run_dir / 'checkpoints'}"
                        )
                    for k, v in metrics.items():
                        update_sums[k] += v
                    update_count += 1
                t0 = time.perf_counter()
                ts = self.train_env.step(action)
                timers["env"] += time.perf_counter() - t0
                builder.add(action, ts)
                self.step += 1
            if self._last_eval_frame != self.frame:  # always end on an eval
                eval_metrics = self.eval()
            self.save()
        finally:
            self.close()
        return eval_metrics

    def close(self) -> None:
        self.logger.close()
        self.train_env.close()
        self.eval_env.close()
