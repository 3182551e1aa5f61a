"""Bad input gets a clear error and nothing is lost (the README's table; demo-file cases are in
test_demos.py, BC-checkpoint cases in test_scripts.py, NaN in an update in test_trainer.py)."""

import re
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException, MissingConfigException
from tiny import TINY as TINY_BASE

from rot.config_check import check_config
from rot.data.demos import DemoError, Demos, save_demos
from rot.errors import ConfigError
from rot.training import checkpoint
from rot.training.trainer import Trainer

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")
TINY = [
    *TINY_BASE,
    "method=ot",
]


def _compose(overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose("train_rot", list(overrides))


@pytest.mark.parametrize(
    "override,error,match",
    [
        ("suite=atari", MissingConfigException, "suite"),
        ("agent=sac", MissingConfigException, "agent"),
        ("method=gail", MissingConfigException, "method"),
        ("rewarder=gail", MissingConfigException, "rewarder"),
        ("num_train_framez=10", ConfigCompositionException, "num_train_framez"),
        ("agent.hiden_dim=10", ConfigCompositionException, "hiden_dim"),
    ],
)
def test_unknown_choices_and_keys(override, error, match):
    with pytest.raises(error, match=match):
        _compose([override])


def _drawer_demos(features_dim=39, states=None):
    """One random 63-step drawer_close demo with ``features_dim``-d features."""
    rng = np.random.default_rng(0)
    return Demos(
        suite="metaworld",
        task="drawer_close",
        features=rng.normal(size=(1, 64, features_dim)).astype(np.float32),
        actions=np.zeros((1, 63, 4), np.float32),
        rewards=np.zeros((1, 63), np.float32),
        successes=np.ones((1, 63), bool),
        seeds=np.zeros(1, np.int64),
        pixels=None,
        states=states,
    )


def test_demo_file_of_the_wrong_shape_for_the_task(tmp_path):
    bad = _drawer_demos(10)  # 10-dim features: not Meta-World's 39
    save_demos(tmp_path / "d.npz", bad)
    cfg = _compose([*TINY, f"demo_path={tmp_path / 'd.npz'}"])
    with pytest.raises(ValueError, match="features dim 10 != env's 39"):
        Trainer(cfg, tmp_path / "run")


def test_pixel_demos_with_states_of_the_wrong_width(tmp_path):
    states = np.random.default_rng(1).normal(size=(1, 64, 5))  # Meta-World's states are wider
    good = _drawer_demos(states=states)
    save_demos(tmp_path / "d.npz", good)
    cfg = _compose([*TINY, "obs_type=pixels", f"demo_path={tmp_path / 'd.npz'}",
                    f"cache_dir={tmp_path / 'cache'}"])  # fmt: skip
    with pytest.raises(DemoError, match="simulator states of width 5, this task's are"):
        Trainer(cfg, tmp_path / "run")


def test_non_finite_reward_stops_the_run(tmp_path, monkeypatch):
    cfg = _compose([*TINY, "num_seed_frames=252", "num_train_frames=504"])
    trainer = Trainer(cfg, tmp_path / "run")

    def nan_rewards(x):  # (T+1, f) features -> (N=1, T+1) rewards, all NaN
        return torch.full((1, len(x)), np.nan)

    monkeypatch.setattr(trainer.rewarder, "feature_rewards", nan_rewards)
    with pytest.raises(FloatingPointError, match="OT rewards are not finite.*step 63.*last good"):
        trainer.train()


def test_full_disk_keeps_the_last_good_checkpoint(tmp_path, monkeypatch):
    run = tmp_path / "run"
    checkpoint.save_run_checkpoint(run, 100, {"x": torch.ones(2)})

    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(torch, "save", no_space)
    with pytest.raises(OSError, match="could not write checkpoint .* previous checkpoints"):
        checkpoint.save_run_checkpoint(run, 200, {"x": torch.zeros(2)})
    monkeypatch.undo()
    assert torch.equal(checkpoint.load(run / "checkpoints" / "last")["x"], torch.ones(2))
    assert not list(run.rglob("*.tmp"))


@pytest.mark.parametrize(
    "override,match",
    [
        ("num_demos=0", "num_demos must be an integer >= 1, got 0"),
        ("num_train_frames=-5", "num_train_frames must be an integer >= 1, got -5"),
        ("batch_size=0", "batch_size must be an integer >= 1, got 0"),
        ("discount=1.5", "discount must be a number > 0 and <= 1, got 1.5"),
        ("device=gpu", "device must be auto, cpu, cuda, cuda:<index> or mps, got 'gpu'"),
        ("nstep=0", "nstep must be an integer >= 1, got 0"),
        ("critic_warmup_frames=300", "critic_warmup_frames must be <= num_seed_frames=252"),
        ("agent.lr=nan", "agent.lr must be a number > 0, got nan"),
        ("agent.stddev_schedule='linear(1,0.1,0)'", "agent.stddev_schedule must be a number or"),
        ("rewarder.scale_rule=median", "rewarder.scale_rule must be one of .*, got 'median'"),
        ("rewarder.scale_cap=-5", "rewarder.scale_cap must be a number > 0 or null, got -5"),
        (
            "rewarder.target_update_frames=0",
            "rewarder.target_update_frames must be an integer >= 1 or null",
        ),
        (
            "regularizer.policy_reg=-1",
            "regularizer.policy_reg must be a number or .* never below 0",
        ),
        (
            "regularizer.schedule_clock=frames",
            "regularizer.schedule_clock must be one of .*, got 'frames'",
        ),
        ("regularizer.margin=-0.1", "regularizer.margin must be a number >= 0"),
        ("regularizer.spread=-1", "regularizer.spread must be a number >= 0"),
        ("agent.conservative_weight=-1", "agent.conservative_weight must be a number >= 0"),
        (
            "regularizer.policy_reg_target=demo",
            "regularizer.policy_reg_target must be one of .*'demo'",
        ),
        # issue 27's keys: evals, early stop, the levers
        ("dense_eval_every_frames=-1", "dense_eval_every_frames must be an integer >= 0"),
        ("early_stop_evals=0", "early_stop_evals must be an integer >= 1, got 0"),
        ("early_stop_metric=success", "early_stop_metric must be an eval metric, eval/<name>"),
        ("update_repeat=0", "update_repeat must be an integer >= 1, got 0"),
        ("agent.ibrl_act=greedy", "agent.ibrl_act must be one of .*, got 'greedy'"),
        ("agent.ibrl_bootstrap=max", "agent.ibrl_bootstrap must be one of .*, got 'max'"),
        ("agent.ibrl_beta=0", "agent.ibrl_beta must be a number > 0, got 0"),
        ("agent.residual_scale=3", "agent.residual_scale must be a number >= 0 and <= 2"),
        ("agent.num_critics=1", "agent.num_critics must be an integer >= 2, got 1"),
        ("agent.target_min_of=3", "agent.target_min_of must be <= agent.num_critics=2, got 3"),
        ("agent.actor_q=max", "agent.actor_q must be one of .*, got 'max'"),
        ("agent.conservative_floor=v", "agent.conservative_floor must be one of .*, got 'v'"),
        ("agent.eval_actor=polyak", "agent.eval_actor must be one of .*, got 'polyak'"),
        ("agent.eval_actor_tau=0", "agent.eval_actor_tau must be a number > 0 and <= 1, got 0"),
    ],
)
def test_bad_values_fail_at_start_naming_the_key(tmp_path, override, match):
    cfg = _compose([*TINY, "num_seed_frames=252", "regularizer=qfilter", override])
    with pytest.raises(ConfigError, match=match):
        Trainer(cfg, tmp_path / "run")
    assert not (tmp_path / "run").exists()  # nothing built, nothing written


@pytest.mark.parametrize(
    "script,overrides,match",
    [
        ("pretrain_bc", ["bc_steps=0"], "bc_steps must be an integer >= 1, got 0"),
        ("pretrain_bc", ["batch_size=0"], "batch_size must be an integer >= 1, got 0"),
        ("collect_demos", ["max_attempts=0"], "max_attempts must be an integer >= 1"),
        ("eval", ["checkpoint=x", "num_eval_episodes=0"], "num_eval_episodes must be an integer"),
    ],
)
def test_every_script_config_is_checked(script, overrides, match):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        cfg = compose(script, overrides)
    with pytest.raises(ConfigError, match=match):
        check_config(cfg, script)


@pytest.mark.parametrize(
    "script,override,key",
    [
        ("train_rot", "nstep=1.5", "nstep"),
        ("train_rot", "early_stop_threshold=high", "early_stop_threshold"),
        ("train_rot", "load_bc=maybe", "load_bc"),
        ("pretrain_bc", "bc_steps=many", "bc_steps"),
        ("train_rot", "agent.hidden_dim=abc", "agent.hidden_dim"),
    ],
)
def test_a_value_of_the_wrong_type_is_refused_when_composed(script, override, key):
    # the scripts' schemas (rot/run_settings.py) and the agent's type every key: Hydra refuses
    # the override itself, naming it and the key, before any of our code runs
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        with pytest.raises(ConfigCompositionException, match=re.escape(override)) as info:
            compose(script, [override])
    assert f"full_key: {key}" in str(info.value.__cause__)


def test_a_key_no_schema_has_is_refused_when_composed():
    # a misspelt top-level key, from the command line or a method preset, fails at composition
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        with pytest.raises(ConfigCompositionException, match="num_train_frame"):
            compose("train_rot", ["num_train_frame=5"])
        with pytest.raises(ConfigCompositionException, match="bc_step"):
            compose("pretrain_bc", ["bc_step=5"])


def test_every_default_config_passes_the_check():
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        for script, name, overrides in [
            ("train_rot", "train_rot", []),
            ("pretrain_bc", "pretrain_bc", []),
            ("collect_demos", "collect_demos", []),
            ("train_rot", "train_expert", ["suite=dmc", "task=cartpole_swingup"]),
            ("eval", "eval", ["checkpoint=x"]),  # its seed may be null: the checkpoint's
            ("minari", "minari", ["dataset=x"]),
        ]:
            check_config(compose(name, overrides), script)
        for method in sorted(p.stem for p in (Path(CFGS) / "method").glob("*.yaml")):
            check_config(compose("train_rot", [f"method={method}"]), "train_rot")
        with pytest.raises(ConfigError, match=r"^checkpoint must be set \(checkpoint=...\)$"):
            check_config(compose("eval"), "eval")
        with pytest.raises(ConfigError, match="unknown script 'train'"):
            check_config(compose("train_rot"), "train")
