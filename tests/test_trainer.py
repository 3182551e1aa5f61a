"""The training loop in-process: determinism, NaN stop, BC starting point."""

import csv
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from rot.training.trainer import Trainer

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")


def _cfg(tmp_path, *extra):
    overrides = [
        "device=cpu",
        "agent.hidden_dim=32",
        "agent.feature_dim=16",
        "batch_size=16",
        "num_eval_episodes=1",
        "final_eval_episodes=1",
        "num_seed_frames=252",
        "num_train_frames=504",
        "eval_every_frames=252",
        "save_every_frames=252",
        "use_tensorboard=false",
        "load_bc=false",
        "regularizer=linear",
        f"weights_dir={tmp_path}",
        *extra,
    ]
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", overrides)


def _read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_same_seed_same_curves(tmp_path):
    runs = []
    for name in ("a", "b"):
        Trainer(_cfg(tmp_path), tmp_path / name).train()
        runs.append((_read(tmp_path / name / "eval.csv"), _read(tmp_path / name / "train.csv")))
    (eval_a, train_a), (eval_b, train_b) = runs
    assert [r["episode_reward"] for r in eval_a] == [r["episode_reward"] for r in eval_b]
    for key in ("ot/return", "critic_loss", "bc/lambda", "actor_loss"):
        assert [r.get(key) for r in train_a] == [r.get(key) for r in train_b], key


def test_nan_in_update_stops_without_overwriting_the_last_checkpoint(tmp_path, monkeypatch):
    trainer = Trainer(_cfg(tmp_path, "num_train_frames=2000"), tmp_path / "run")
    calls = {"n": 0}
    real_update = trainer.agent.update

    def update(batch, expert, step, **kw):
        calls["n"] += 1
        metrics = real_update(batch, expert, step, **kw)
        if calls["n"] == 80:  # after the first checkpoints were written
            metrics["train/critic_loss"] = float("nan")
        return metrics

    monkeypatch.setattr(trainer.agent, "update", update)
    last = tmp_path / "run" / "checkpoints" / "last"
    with pytest.raises(FloatingPointError, match="non-finite update metrics at step") as e:
        trainer.train()
    assert "last good checkpoint" in str(e.value)
    assert last.exists()
    saved_frame = int(last.resolve().name)
    assert saved_frame < trainer.frame  # nothing was saved from the broken state


def test_first_eval_is_the_starting_policy(tmp_path):
    trainer = Trainer(_cfg(tmp_path, "rewarder.scale_rule=first_episode"), tmp_path / "run")
    trainer.train()
    rows = _read(tmp_path / "run" / "eval.csv")
    assert rows[0]["frame"] == "0" and rows[0]["step"] == "0"
    assert trainer.start_eval["eval/success_rate"] == float(rows[0]["success_rate"])
    train = _read(tmp_path / "run" / "train.csv")
    assert np.isclose(float(train[0]["ot/return"]), -10.0, rtol=1e-4)  # the paper's scale


def test_default_scale_is_the_null_reference(tmp_path):
    trainer = Trainer(_cfg(tmp_path), tmp_path / "run")
    trainer.train()
    train = _read(tmp_path / "run" / "train.csv")
    # no refresh within 504 frames: the same target scores the null reference now
    expect = 10.0 / float(trainer.rewarder.null_returns().abs().mean())
    assert np.isclose(float(train[0]["ot/scale"]), expect, rtol=1e-4)
    assert all(float(r["ot/scale"]) == float(train[0]["ot/scale"]) for r in train)


def test_critic_warmup_then_actor_updates_with_expert_batches(tmp_path):
    cfg = _cfg(
        tmp_path,
        "num_seed_frames=504",
        "critic_warmup_frames=252",
        "num_train_frames=756",
        "expert_batch_size=8",
    )
    trainer = Trainer(cfg, tmp_path / "run")
    calls = []
    real_update = trainer.agent.update

    def update(batch, expert, step, update_actor=True):
        calls.append((step, update_actor, None if expert is None else len(expert.action)))
        return real_update(batch, expert, step, update_actor=update_actor)

    trainer.agent.update = update
    trainer.train()
    steps = [c[0] for c in calls]
    assert steps[0] == 126 and steps[-1] <= 377  # warm-up from frame 504 - 252 = 252 (step 126)
    assert all(s % 2 == 0 for s in steps)  # agent_update_every_steps=2
    for step, update_actor, expert_size in calls:
        assert update_actor == (step >= 252)
        assert expert_size == (8 if update_actor else None)
    train = _read(tmp_path / "run" / "train.csv")
    warm = [r for r in train if 252 < int(r["frame"]) <= 504]
    assert warm and all(r["critic_loss"] and not r["actor_loss"] for r in warm)


def test_bad_run_configs_fail_at_start(tmp_path):
    # the soft Q-filter needs the BC policy even when the actor starts from random weights
    with pytest.raises(FileNotFoundError, match="QFilter regularizer .* no BC checkpoint"):
        Trainer(_cfg(tmp_path, "regularizer=qfilter"), tmp_path / "r1")
    with pytest.raises(ValueError, match="eval_every_frames"):
        Trainer(_cfg(tmp_path, "eval_every_frames=0"), tmp_path / "r2")
    with pytest.raises(ValueError, match="critic_warmup_frames"):
        Trainer(_cfg(tmp_path, "critic_warmup_frames=300"), tmp_path / "r3")
    with pytest.raises(ValueError, match="expert_batch_size must be an integer >= 1, got 0"):
        Trainer(_cfg(tmp_path, "expert_batch_size=0"), tmp_path / "r4")


def test_stage_timers_are_logged_and_fit_in_the_total(tmp_path):
    Trainer(_cfg(tmp_path, "save_every_frames=252"), tmp_path / "run").train()
    last = _read(tmp_path / "run" / "train.csv")[-1]
    stages = [
        "env",
        "render",
        "act",
        "sample",
        "update",
        "rewarder",
        "store",
        "eval",
        "save",
        "log",
    ]
    t = {k: float(last[f"time/{k}"] or 0.0) for k in stages}
    assert all(v >= 0 for v in t.values())
    assert t["update"] > 0 and t["eval"] > 0 and t["rewarder"] > 0 and t["store"] > 0
    assert t["render"] <= t["env"]  # rendering happens inside the env step
    stage_sum = sum(v for k, v in t.items() if k != "render")
    assert stage_sum <= float(last["time/total"]) * 1.01
