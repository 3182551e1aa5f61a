"""Method presets (paper Appendix F): each sets only its keys, and each runs end to end."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tiny import SMALL_PIXELS, TINY

from rot.training import checkpoint, factory
from rot.training.bc import pretrain_bc
from rot.training.trainer import Trainer

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")
METHODS = sorted(p.stem for p in Path(CFGS, "method").glob("*.yaml"))
# The keys a preset may set (rewarder.* and regularizer.* through its choices of those groups).
ALLOWED = {
    "load_bc",
    "agent.num_expl_steps",
    "agent.stddev_schedule",
    "agent.normalize_q",
    "agent.conservative_weight",
    "expert_batch_size",  # rot_paper: the 2022 code's batch_size // 2
}
# method: (BC init, rewarder, BC regularizer: None | weight type, from-scratch exploration)
TABLE = {
    "rot": (True, "OTRewarder", "qfilter", False),
    "rot_paper": (True, "OTRewarder", "qfilter", False),
    "ot": (False, "OTRewarder", None, True),
    "bc_ot": (True, "OTRewarder", None, False),
    "ot_bc_reg": (False, "OTRewarder", "qfilter", True),
    "fixed_weight": (True, "OTRewarder", "fixed", False),
    "fixed_schedule": (True, "OTRewarder", "linear", False),
    "dac": (False, "DACRewarder", None, True),
    "rdac": (True, "DACRewarder", "qfilter", False),
    "drqv2": (False, "EnvRewarder", None, True),
    "demo_drqv2": (True, "EnvRewarder", "qfilter", False),
}


def _compose(name, overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose(name, list(overrides))


def _flat(cfg, prefix=""):
    out = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        out.update(_flat(v, key + ".") if isinstance(v, dict) else {key: v})
    return out


def test_every_method_in_the_table_has_a_preset():
    assert set(METHODS) == set(TABLE)


@pytest.mark.parametrize("method", METHODS)
def test_preset_sets_only_its_keys(method):
    base = _flat(OmegaConf.to_container(_compose("train_rot", ["~method"]), resolve=True))
    cfg = _compose("train_rot", [f"method={method}"])
    flat = _flat(OmegaConf.to_container(cfg, resolve=True))
    changed = {k for k in base.keys() | flat.keys() if base.get(k) != flat.get(k)}
    groups = ("rewarder.", "regularizer.")
    assert {k for k in changed if not k.startswith(groups)} <= ALLOWED, changed
    init, rewarder, reg, scratch = TABLE[method]
    assert cfg.load_bc is init and cfg.rewarder._target_.endswith(rewarder)
    weighting = {None: "NoRegularizer", "qfilter": "QFilter", "linear": "LinearSchedule"}
    assert cfg.regularizer._target_.endswith({**weighting, "fixed": "FixedWeight"}[reg])
    # Table 1: ROT explores with std 0.1 from the start; OT/DAC/DrQ-v2 from scratch 2000 uniform
    # steps and a decaying std.
    expl = (2000, "linear(1.0,0.1,500000)") if scratch else (0, 0.1)
    assert (cfg.agent.num_expl_steps, cfg.agent.stddev_schedule) == expl


def test_rot_paper_keeps_every_choice_of_the_paper():
    cfg = _compose("train_rot", ["method=rot_paper"])
    assert cfg.rewarder.scale_rule == "first_episode" and cfg.rewarder.scale_factor == 10
    dmc = _compose("train_rot", ["method=rot_paper", "suite=dmc", "task=cartpole_swingup"])
    assert dmc.rewarder.scale_factor == 10  # the paper's c on every suite (the default: 25)
    assert cfg.rewarder.scale_cap is None and cfg.rewarder.target_update_frames == 20000
    assert cfg.rewarder.cost == "cosine" and cfg.rewarder.epsilon == 0.01
    assert cfg.regularizer.policy_reg == 0.0 and cfg.agent.normalize_q is False
    assert (cfg.regularizer.margin, cfg.regularizer.spread) == (0.0, 0.0)
    assert (cfg.regularizer.alpha, cfg.regularizer.loss, cfg.regularizer.sigma) == (
        0.03,
        "gaussian_nll",
        0.1,
    )
    assert cfg.num_seed_frames == 12000 and cfg.critic_warmup_frames == 0
    assert cfg.expert_batch_size == cfg.batch_size // 2 == 128
    assert cfg.rewarder.scale_counts_first_obs is True  # train.py sums all T+1 rewards


def test_command_line_beats_the_preset():
    cfg = _compose("train_rot", ["method=ot", "rewarder=euclidean", "agent.num_expl_steps=7"])
    assert cfg.rewarder.cost == "euclidean" and cfg.agent.num_expl_steps == 7
    assert cfg.load_bc is False


@pytest.fixture(scope="module")
def bc_weights(tmp_path_factory):
    root = tmp_path_factory.mktemp("bc")
    cfg = _compose(
        "pretrain_bc", [*TINY, "bc_steps=5", "eval_every_steps=5", f"weights_dir={root}"]
    )
    path, _ = pretrain_bc(cfg, root / "run")
    return root, path


@pytest.mark.parametrize("method", METHODS)
def test_method_runs_end_to_end(method, bc_weights, tmp_path):
    weights_dir, bc_path = bc_weights
    cfg = _compose(
        "train_rot",
        [
            *TINY,
            f"method={method}",
            "num_seed_frames=252",
            "num_train_frames=504",
            "eval_every_frames=504",
            "save_every_frames=504",
            f"weights_dir={weights_dir}",
        ],
    )
    trainer = Trainer(cfg, tmp_path / "run")
    init, rewarder, reg, _ = TABLE[method]
    bc_actor = checkpoint.load(bc_path)["agent"]["actor"]
    starts_from_bc = all(
        torch.equal(bc_actor[k], v) for k, v in trainer.agent.actor.state_dict().items()
    )
    assert starts_from_bc is init
    assert (trainer.agent.bc_actor is not None) is (init or reg == "qfilter")
    assert type(trainer.rewarder).__name__ == rewarder
    metrics = trainer.train()
    evals = (tmp_path / "run" / "eval.csv").read_text().splitlines()
    last = dict(zip(evals[0].split(","), evals[-1].split(","), strict=True))
    assert float(last["success_rate"]) == pytest.approx(metrics["eval/success_rate"])
    assert metrics["eval/success_rate"] in (0.0, 1.0)  # one final-eval episode (TINY)
    train = (tmp_path / "run" / "train.csv").read_text().splitlines()
    header = train[0].split(",")
    assert ("bc/lambda" in header) is (reg is not None)
    assert ("ot/return" in header) is (rewarder == "OTRewarder")
    assert ("dac/loss" in header) is (rewarder == "DACRewarder")
    assert (tmp_path / "run" / "checkpoints" / "last").exists()
    assert factory.needs_bc_checkpoint(cfg) is (init or reg == "qfilter")


@pytest.mark.parametrize("script", ["train_rot", "pretrain_bc"])
def test_slurm_launcher_resources_follow_the_obs_type(script):
    """No GPU asked for by a features job; a GPU and more cores for pixels (cfgs/common.yaml)."""

    def launcher(*overrides):
        with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
            cfg = compose(script, ["hydra/launcher=slurm", *overrides], return_hydra_config=True)
        return cfg.hydra.launcher

    features = launcher()
    assert features._target_.endswith("submitit_launcher.SlurmLauncher")
    assert features.partition is None  # the cluster's default
    assert (features.cpus_per_task, features.gpus_per_node, features.mem_gb) == (1, 0, 4)
    assert features.setup == ["export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1"]
    pixels = launcher("obs_type=pixels", "hydra.launcher.partition=gpu")
    assert (pixels.cpus_per_task, pixels.gpus_per_node, pixels.partition) == (4, 1, "gpu")
    assert launcher("slurm.array_parallelism=8").array_parallelism == 8


@pytest.mark.slow  # 47 s; the local launcher: tests/test_sweep.py, the plot: test_plotting.py
def test_local_sweep_over_methods_then_plot(tmp_path):
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    sweep = tmp_path / "sweep"
    cmd = [
        sys.executable,
        str(root / "scripts" / "train_rot.py"),
        "-m",
        "hydra/launcher=local",
        "method=ot,drqv2",
        *TINY,
        "num_seed_frames=252",
        "num_train_frames=504",
        "eval_every_frames=504",
        "save_every_frames=504",
        f"hydra.sweep.dir={sweep}",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == [
        "0_ot_drawer_close_s1",
        "1_drqv2_drawer_close_s1",
    ]
    proc = subprocess.run(
        [sys.executable, str(root / "scripts" / "plot.py"), str(sweep), "--ours", "ot"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "2 runs" in proc.stdout and "| drawer_close | ot |" in proc.stdout
    assert (tmp_path / "curves.png").is_file()


@pytest.mark.slow  # 28 s; DAC on features: test_method_runs_end_to_end[dac]
def test_dac_runs_on_pixels(tmp_path):
    """DAC on pixels: discriminator on the target conv features, batches rescored (ROT on pixels:
    tests/test_scripts.py)."""
    cfg = _compose(
        "train_rot",
        [
            *TINY,
            "method=dac",
            *SMALL_PIXELS,
            "num_seed_frames=252",
            "num_train_frames=504",
            "eval_every_frames=504",
            "save_every_frames=504",
        ],
    )
    trainer = Trainer(cfg, tmp_path / "run")
    assert trainer.rewarder.disc.net[0].in_features == cfg.agent.feature_dim
    trainer.train()
    rows = (tmp_path / "run" / "train.csv").read_text().splitlines()
    header = rows[0].split(",")
    loss = [r.split(",")[header.index("dac/loss")] for r in rows[1:]]
    assert any(v for v in loss)  # discriminator steps happened
    state = checkpoint.load(tmp_path / "run" / "checkpoints" / "last" / "state.pt")
    assert "disc" in state["rewarder"] and "opt" in state["rewarder"]


@pytest.mark.parametrize(
    "overrides",
    [
        ["method=rdac", "regularizer=linear"],  # the 2022 DAC agent raised AttributeError here
        ["method=dac", "rewarder.use_actions=true"],
    ],
)
def test_dac_variants_run(overrides, bc_weights, tmp_path):
    weights_dir, _ = bc_weights
    cfg = _compose(
        "train_rot",
        [
            *TINY,
            *overrides,
            "num_seed_frames=252",
            "num_train_frames=504",
            "eval_every_frames=504",
            "save_every_frames=504",
            f"weights_dir={weights_dir}",
        ],
    )
    trainer = Trainer(cfg, tmp_path / "run")
    use_actions = cfg.rewarder.use_actions
    assert trainer.rewarder.disc.net[0].in_features == 16 + (4 if use_actions else 0)
    trainer.train()
    header = (tmp_path / "run" / "train.csv").read_text().splitlines()[0].split(",")
    assert "dac/loss" in header and ("bc/lambda" in header) is trainer.agent.needs_expert_batch
