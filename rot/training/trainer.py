"""Phase 2: the online loop of Algorithm 1 (env -> episode -> rewarder -> replay -> update)."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot.config_check import check_config
from rot.data.demos import ExpertSampler
from rot.data.episode import EpisodeBuilder
from rot.data.episode_store import EpisodeStore
from rot.data.replay import ReplayBuffer
from rot.errors import CheckpointError
from rot.rewarders.base import LearnedRewarder
from rot.run_settings import TrainSettings
from rot.training import checkpoint, factory
from rot.training.eval_episodes import evaluate
from rot.training.eval_schedule import EarlyStop, EvalSchedule
from rot.training.logger import (
    EpisodeStats,
    Logger,
    UpdateTrace,
    eval_keys,
    progress,
    summary_line,
)
from rot.training.video import VideoRecorder
from rot.utils import resolve_device, rng_state, set_rng_state, set_seed


@dataclasses.dataclass
class Counters:
    """Where a run is: saved and restored as one (a checkpoint's ``counters``)."""

    step: int = 0  # agent steps
    episode: int = 0  # finished training episodes
    next_eval: int = 0  # the next scheduled eval's frame
    next_save: int = 0  # the frame from which the next checkpoint is due
    next_log: int = 0  # the frame from which the next console line is due
    last_eval_frame: int = -1  # the frame of the last eval (-1: none yet)

    @classmethod
    def from_dict(cls, state: dict) -> Counters:
        """The fields of a checkpoint's ``counters`` (its other entries, e.g. ``frame``, are
        derived)."""
        return cls(**{f.name: int(state[f.name]) for f in dataclasses.fields(cls)})


class Trainer:
    """Builds every piece from ``cfg`` and runs its ``num_train_frames`` frames.

    Args:
        cfg: the resolved ``train_rot`` config.
        run_dir: where logs, checkpoints and videos go.
    """

    def __init__(
        self, cfg: DictConfig, run_dir: str | Path, resume_from: str | Path | None = None
    ) -> None:
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        s = check_config(cfg, "train_rot")
        assert isinstance(s, TrainSettings)
        self.settings = s  # the run's own keys, typed and checked (rot/run_settings.py)
        resume = checkpoint.load(resume_from) if resume_from is not None else None
        set_seed(s.seed)
        self.device = resolve_device(s.device)
        self.train_env, self.eval_env = factory.make_train_eval_envs(cfg, s.save_video)
        self._eval_rng = self.eval_env.suite_env.get_rng_state()
        self._has_success = bool(cfg.suite.get("has_success", True))  # else no rates printed
        # DrQ-v2 with the env reward (e.g. training a DMC expert) needs no demos at all.
        needs_demos = factory.needs_demos(cfg)
        self.demos = factory.load_task_demos(cfg, self.train_env) if needs_demos else None
        self.agent = factory.make_agent(cfg, self.train_env, self.device)
        needs_bc = factory.needs_bc_checkpoint(cfg)
        self.bc_path = factory.load_bc_into(self.agent, cfg) if needs_bc else None
        self.expert = None
        if self.demos is not None:
            self.expert = ExpertSampler(
                self.demos, self.train_env.obs_spec, self.device, seed=s.seed
            )
        self.rewarder = factory.make_rewarder(
            cfg, self.demos, self.agent, self.train_env.obs_spec, self.device
        )
        self.discount = factory.make_discount_schedule(cfg, self.rewarder)
        self.replay = ReplayBuffer(
            capacity=s.replay_buffer_size,
            obs_spec=self.train_env.obs_spec,
            action_dim=self.train_env.action_shape[0],
            nstep=s.nstep,
            discount=self.discount.value,
            device=self.device,
            seed=s.seed,
        )
        self.store = (
            EpisodeStore(self.run_dir / "episodes", s.replay_buffer_size)
            if s.keep_episodes
            else None
        )
        self.action_repeat = cfg.suite.action_repeat
        self.counters = Counters()
        self.schedule = EvalSchedule(
            every_frames=s.eval_every_frames,
            dense_start=s.num_seed_frames,
            dense_every=s.dense_eval_every_frames,
            dense_frames=s.dense_eval_frames,
        )
        self.early_stop = EarlyStop(
            s.early_stop_metric,
            s.early_stop_threshold,
            s.early_stop_evals,
        )
        self._last_eval: dict[str, float] = {}
        self._start_eval: dict[str, float] = {}  # the frame-0 eval: the BC start
        if resume is not None and resume_from is not None:
            self._restore(resume, Path(resume_from))
        purge = self.frame + 1 if resume is not None else None  # TensorBoard drops later events
        self.logger = Logger(self.run_dir, use_tensorboard=s.use_tensorboard, purge_step=purge)
        if resume is not None:
            self.logger.truncate(resume["counters"]["log_rows"])
        self.video = VideoRecorder(self.run_dir / "videos") if s.save_video else None
        self._trace = None
        if s.trace_updates > 0 and resume is None:  # the first updates of a fresh run only
            self._trace = UpdateTrace(self.run_dir / "trace.csv", s.trace_updates)
            self.agent.track_step_size = True

    @property
    def start_eval(self) -> dict[str, float]:
        """The frame-0 eval's metrics (the BC start, before any update); {} before it ran."""
        return dict(self._start_eval)

    @property
    def frame(self) -> int:
        return self.counters.step * self.action_repeat

    @property
    def step(self) -> int:
        """Agent steps so far (:attr:`counters`)."""
        return self.counters.step

    @property
    def episode(self) -> int:
        """Finished training episodes so far (:attr:`counters`)."""
        return self.counters.episode

    def eval(self, num_episodes: int | None = None, dense: bool = False) -> dict[str, float]:
        """Evaluate on the run's fixed eval episodes (``num_eval_episodes`` unless given); the
        first eval (frame 0, before any update) is kept as the run's start. ``dense``: a dense
        handoff eval (``rot/training/eval_schedule.py``), flagged ``eval/dense``."""
        metrics: dict[str, float] = {}
        for policy in self.agent.eval_policies:  # IBRL: the hybrid, then the actor alone
            played = evaluate(
                self.agent,
                self.eval_env,
                num_episodes or self.settings.num_eval_episodes,
                self.step,
                self.cfg.suite.strict_success_steps,
                self.video if policy == "agent" else None,
                f"eval_{self.frame}",
                env_rng_state=self._eval_rng,  # same eval episodes every time
                success_at_end=self.cfg.suite.success_at_end,
                policy=policy,
            )
            if policy != "agent":
                played = {k.replace("eval/", f"eval/{policy}_"): v for k, v in played.items()}
            metrics.update(played)
        metrics["eval/episode"] = float(self.episode)
        metrics["eval/num_episodes"] = float(num_episodes or self.settings.num_eval_episodes)
        metrics["eval/dense"] = float(dense)
        self.counters.last_eval_frame = self.frame
        self._last_eval = metrics
        if self.frame == 0 and not self._start_eval:
            self._start_eval = dict(metrics)
        self.logger.log("eval", self.frame, self.step, metrics)
        print(
            summary_line("eval", self.frame, metrics, eval_keys(self._has_success)),
            flush=True,
        )
        return metrics

    def save(self) -> Path:
        """Everything a killed run needs to continue exactly (taken between episodes): agent,
        optimizers and targets, rewarder (scale, target, refresh counter), counters, RNGs (global,
        replay, expert sampler, train env), the discount schedule, the replay's episode files
        and the log position."""
        state = checkpoint.agent_checkpoint(
            self.cfg,
            self.agent,
            "run",
            rewarder=self.rewarder.state_dict(),
            discount_schedule=self.discount.state_dict(),
            counters={
                **dataclasses.asdict(self.counters),
                "frame": self.frame,  # for readers of the checkpoint
                "log_rows": self.logger.rows(),
            },
            early_stop=self.early_stop.state_dict(),
            last_eval=dict(self._last_eval),
            start_eval=dict(self._start_eval),
            rng=rng_state(),
            replay=self.replay.state_dict(),
            store=self.store.state_dict() if self.store is not None else None,
            expert_rng=self.expert.generator.get_state() if self.expert is not None else None,
            train_env_rng=self.train_env.suite_env.get_rng_state(),
        )
        saved = checkpoint.save_run_checkpoint(self.run_dir, self.frame, state)
        if self.store is not None:  # the new checkpoint lists only the episodes kept now
            self.store.prune()
        return saved

    def _restore(self, state: dict, where: Path) -> None:
        """Load a :meth:`save` checkpoint and rebuild the replay from the episode files."""
        checkpoint.check_meta(state, checkpoint.meta(self.cfg, self.agent), f"resume: {where}")
        if state.get("store") is None or self.store is None:
            raise CheckpointError(
                f"cannot resume from {where}: the run kept no episode files (keep_episodes=false),"
                f" so its replay buffer is lost"
            )
        self.agent.load_state_dict(state["agent"])
        self.rewarder.load_state_dict(state["rewarder"])
        if "discount_schedule" in state:  # checkpoints before the schedules had none: constant
            self.discount.load_state_dict(state["discount_schedule"])
        self.counters = Counters.from_dict(state["counters"])
        self._last_eval = dict(state["last_eval"])
        self._start_eval = dict(state.get("start_eval", {}))
        if "early_stop" in state:  # checkpoints before the early stop had none: no streak
            self.early_stop.load_state_dict(state["early_stop"])
        self.store.load_state_dict(state["store"])
        self.store.keep_only(self.episode - 1)  # the checkpoint's episodes, no others
        self.replay.rebuild_from(self.store)
        self.replay.load_state_dict(state["replay"])
        self.replay.set_discount(self.discount.value)
        if self.expert is not None and state["expert_rng"] is not None:
            self.expert.generator.set_state(state["expert_rng"])
        self.train_env.suite_env.set_rng_state(state["train_env_rng"])
        set_rng_state(state["rng"])
        print(
            f"resumed from {where} at frame {self.frame} (episode {self.episode})",
            flush=True,
        )

    def train(self) -> dict[str, float]:
        """Run to ``num_train_frames``; returns the last eval metrics."""
        s = self.settings
        seed_steps = s.num_seed_frames // self.action_repeat
        critic_steps = seed_steps - s.critic_warmup_frames // self.action_repeat
        self._stats = EpisodeStats()
        self._start_frame = self.frame  # the progress line's rate counts this process's frames
        if self.step > 0 and self._finished():  # resumed a finished run
            try:
                if not self._final_eval_done():  # killed before it, or a smaller budget now
                    self.eval(self._final_eval_episodes())  # sets _last_eval
                    self.save()
            finally:
                self.close()
            return self._last_eval
        builder = EpisodeBuilder()
        ts = self.train_env.reset()
        builder.start(ts)
        eval_metrics: dict[str, float] = dict(self._last_eval)
        try:
            while True:
                if self.frame >= self.counters.next_eval:
                    dense = self.schedule.is_dense(self.counters.next_eval)
                    with self._stats.timed("eval"):
                        eval_metrics = self.eval(dense=dense)
                    before = self.frame <= s.num_seed_frames  # the BC policy, unchanged
                    was_stopped = self.early_stop.stopped
                    if self.early_stop.observe(self.frame, eval_metrics, dense, before):
                        if not was_stopped:
                            self._report_early_stop()
                    self.counters.next_eval = self.schedule.next_after(self.counters.next_eval)
                if ts.last:
                    self._end_episode(builder.build())
                    if self.frame >= self.counters.next_save and s.save_every_frames > 0:
                        self.counters.next_save = self.frame + s.save_every_frames
                        with self._stats.timed("save"):
                            self.save()
                    if self._finished():
                        break
                    ts = self.train_env.reset()
                    builder.start(ts)
                with self._stats.timed("act"):
                    action = self.agent.act(ts.observation, self.step, eval_mode=False)
                update_due = self.step % s.agent_update_every_steps == 0
                if self.step >= critic_steps and update_due and len(self.replay):
                    for _ in range(s.update_repeat):  # the update-to-data ratio
                        self._update(update_actor=self.step >= seed_steps)
                with self._stats.timed("env"):
                    ts = self.train_env.step(action)
                builder.add(action, ts)
                self.counters.step += 1
            if not self._final_eval_done():  # always end on an eval of final_eval_episodes
                eval_metrics = self.eval(self._final_eval_episodes())
            self.save()
        finally:
            self.close()
        return eval_metrics

    def _finished(self) -> bool:
        return self.frame >= self.settings.num_train_frames or self.early_stop.stopped

    def _report_early_stop(self) -> None:
        stop = self.early_stop
        print(
            f"early stop: {stop.metric} >= {stop.threshold:g} on {stop.count} consecutive "
            f"evals from frame {stop.target_frame}; the run ends with this episode",
            flush=True,
        )

    @property
    def frames_to_target(self) -> int | None:
        """The first frame of the early stop's streak, once it stopped the run; else None."""
        return self.early_stop.target_frame

    def _final_eval_episodes(self) -> int:
        return int(self.settings.final_eval_episodes or self.settings.num_eval_episodes)

    def _final_eval_done(self) -> bool:
        """Whether the last eval can stand as the final one: at this frame, of at least
        final_eval_episodes episodes."""
        episodes = self._last_eval.get("eval/num_episodes", 0)
        return (
            self.counters.last_eval_frame == self.frame and episodes >= self._final_eval_episodes()
        )

    def _update(self, update_actor: bool = True) -> None:
        """One agent update on a replay batch (and an expert batch when the actor regularizes)."""
        rewarder = self.rewarder
        learned_reward = rewarder.recomputes_rewards
        bc_term = self.agent.needs_expert_batch and update_actor
        with self._stats.timed("sample"):
            reward_fn = (
                rewarder.transition_rewards if isinstance(rewarder, LearnedRewarder) else None
            )
            batch = self.replay.sample(
                self.settings.batch_size,
                reward_fn,
                rewarder.replay_scale,
                self.agent.needs_mc_return,
            )
            expert = None
            if bc_term or learned_reward:
                if self.expert is None:
                    raise ValueError("the BC term and a learned reward need the demos")
                expert = self.expert.sample(self.settings.expert_batch_size)
        metrics: dict[str, float] = {}
        if learned_reward:  # e.g. DAC's discriminator: one step per agent update
            assert isinstance(rewarder, LearnedRewarder) and expert is not None
            with self._stats.timed("reward_update"):
                metrics = rewarder.update(batch.obs, batch.action, expert.obs, expert.action)
        with self._stats.timed("update"):
            metrics.update(
                self.agent.update(
                    batch,
                    expert if bc_term else None,
                    self.step,
                    update_actor=update_actor,
                )
            )
        bad = {k: v for k, v in metrics.items() if not np.isfinite(v)}
        if bad:  # stop before anything is saved from the broken networks
            raise FloatingPointError(
                f"non-finite update metrics at step {self.step} (frame {self.frame}): {bad}; "
                f"the last good checkpoint is {self.run_dir / 'checkpoints' / 'last'}"
            )
        self._stats.add_update(metrics)
        if self._trace is not None:
            self._trace.add(self.step, self.frame, metrics)

    def _end_episode(self, episode) -> None:
        """Relabel the finished episode, store it, log one train row."""
        with self._stats.timed("rewarder"):
            try:
                ot_metrics = self.rewarder.relabel(
                    episode,
                    self.agent.feature_processor(),
                    frames=len(episode) * self.action_repeat,
                )
            except FloatingPointError as e:  # stop before the bad rewards reach the replay
                raise FloatingPointError(
                    f"{e} (episode {self.episode + 1}, step {self.step}, frame {self.frame}); "
                    f"the last good checkpoint is {self.run_dir / 'checkpoints' / 'last'}"
                ) from e
            discount_metrics = self.discount.observe(episode, self.rewarder)
            self.replay.set_discount(self.discount.value)  # the next batches' n-step returns
        with self._stats.timed("store"):  # the replay and the episode file on disk
            head = self.replay.head
            self.replay.add_episode(episode)
            if self.store is not None:
                self.store.add(self.episode, episode, head)
        self.counters.episode += 1
        row = {
            "train/episode": float(self.episode),
            "train/episode_reward": float(episode.env_rewards.sum()),
            "train/episode_length": float(len(episode)),
            "train/success": float(episode.succeeded(self.cfg.suite.success_at_end)),
            "train/buffer_size": float(len(self.replay)),
            **ot_metrics,
            **discount_metrics,
            **self.agent.pop_act_metrics(),
            **self._stats.flush(self.frame),
            "time/render": self.train_env.render_seconds,
        }
        with self._stats.timed("log"):
            self.logger.log("train", self.frame, self.step, row)
        if self.frame >= self.counters.next_log:
            rewards = ["ot/return", "dac/return", "pwil/return"]
            keys = [
                "train/episode",
                *rewards,
                *(["train/success"] if self._has_success else []),
                "bc/lambda",
                "ads/discount",
                "time/fps",
            ]
            elapsed = time.perf_counter() - self._stats.start
            total = int(self.settings.num_train_frames)
            done = progress(self.frame, total, self._start_frame, elapsed)
            print(f"{summary_line('train', self.frame, row, keys)} | frame {done}", flush=True)
            self.counters.next_log += self.settings.log_every_frames

    def close(self) -> None:
        if self._trace is not None:
            self._trace.write()
        self.logger.close()
        self.train_env.close()
        self.eval_env.close()
