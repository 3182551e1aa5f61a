"""The README's commands end to end (subprocess, tiny overrides), features and pixels."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "device=cpu",
    "agent.hidden_dim=32",
    "agent.feature_dim=16",
    "num_eval_episodes=1",
    "final_eval_episodes=1",
    "use_tensorboard=true",
]


def run(script, *overrides, ok=True):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / script), *overrides],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    if ok and proc.returncode != 0:
        raise AssertionError(f"{script} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}")
    return proc


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos") / "demos.npz"
    proc = run(
        "collect_demos.py",
        "suite=metaworld",
        "task=drawer_close",
        "num_demos=2",
        f"demo_path={out}",
        f"hydra.run.dir={out.parent / 'run'}",  # its log, outside the checkout
    )
    assert "wrote 2 demos (63 steps each, success rate " in proc.stdout
    return out


def test_collect_demos_on_an_env_without_success_reports_the_return_only(tmp_path):
    out = tmp_path / "reacher.npz"  # gymnasium's Reacher: a scripted expert, no success signal
    proc = run("collect_demos.py", "suite=gymnasium", "task=reacher", "num_demos=2",
               f"demo_path={out}", f"hydra.run.dir={tmp_path / 'run'}")  # fmt: skip
    line = proc.stdout.strip().splitlines()[-1]
    assert line.startswith("wrote 2 demos (50 steps each, mean return -") and line.endswith(
        str(out)
    )


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize(
    "obs_type",
    ["features", pytest.param("pixels", marks=pytest.mark.slow)],  # pixels: 90 s
)
def test_bc_then_rot_then_eval(tmp_path, demo_file, obs_type):
    weights = tmp_path / "weights"
    common = [
        f"obs_type={obs_type}",
        f"demo_path={demo_file}",
        f"weights_dir={weights}",
        "num_demos=1",
        "seed=3",
        *TINY,
    ]
    run(
        "pretrain_bc.py",
        *common,
        "bc_steps=20",
        "eval_every_steps=10",
        "log_every_steps=10",
        "batch_size=16",
        f"hydra.run.dir={tmp_path / 'bc'}",
    )
    bc = weights / f"metaworld_{obs_type}" / "drawer_close" / "seed3" / "bc.pt"
    assert bc.is_file()  # the default location, found below without being told
    run_dir = tmp_path / "rot"
    proc = run(
        "train_rot.py",
        *common,
        "load_bc=true",
        "num_seed_frames=252",
        "num_train_frames=630",
        "eval_every_frames=252",
        "save_every_frames=252",
        "batch_size=16",
        "save_video=true",
        "log_every_frames=126",
        f"hydra.run.dir={run_dir}",
        "hydra.output_subdir=.hydra_by_hydra",  # Hydra's own copy of what the run writes
    )
    assert "final eval (1 episodes, frame 630): success_rate" in proc.stdout
    assert "start (frame 0, before any update): success_rate" in proc.stdout
    evals = _rows(run_dir / "eval.csv")
    assert evals[0]["frame"] == "0"  # the BC starting point is on the curve
    assert {"frame", "step", "episode_reward", "success_rate", "success_rate_strict"} <= set(
        evals[0]
    )
    assert [int(r["frame"]) for r in evals] == sorted(int(r["frame"]) for r in evals)
    train = _rows(run_dir / "train.csv")
    assert {"ot/scale", "ot/demo", "ot/mean_reward", "bc/lambda", "bc/loss", "time/fps"} <= set(
        train[0]
    )
    assert any(r["bc/lambda"] for r in train)  # updates happened after the seed frames
    # the config the run wrote once it held its dir: Hydra's files, byte for byte
    for name in ("config.yaml", "hydra.yaml", "overrides.yaml"):
        ours = (run_dir / ".hydra" / name).read_text()
        assert ours == (run_dir / ".hydra_by_hydra" / name).read_text(), name
    assert f"demo_path: {demo_file}" in (run_dir / ".hydra" / "config.yaml").read_text()
    # a resume that its checks refuse (another seed) rewrites nothing of the run's config
    before = {f.name: f.read_bytes() for f in (run_dir / ".hydra").iterdir()}
    other = [o if o != "seed=3" else "seed=4" for o in common]
    proc = run("train_rot.py", *other, "load_bc=true", f"bc_checkpoint={bc}",
               f"hydra.run.dir={run_dir}", ok=False)  # fmt: skip
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert proc.stderr.startswith("error: resume: ") and "this run needs 4" in proc.stderr
    assert {f.name: f.read_bytes() for f in (run_dir / ".hydra").iterdir()} == before
    assert list((run_dir / "tb").glob("events.*"))
    assert list((run_dir / "videos").glob("*.mp4"))
    last = run_dir / "checkpoints" / "last"
    assert (last / "state.pt").is_file() and last.resolve().name.isdigit()
    out = tmp_path / "eval"
    proc = run(
        "eval.py",
        f"checkpoint={last}",
        "num_eval_episodes=2",
        "device=cpu",
        "save_video=true",
        f"hydra.run.dir={out}",
    )
    assert "eval/success_rate" in proc.stdout
    assert (out / "eval.json").is_file() and list((out / "videos").glob("*.mp4"))


def test_missing_bc_checkpoint_names_the_command(tmp_path, demo_file):
    proc = run(
        "train_rot.py",
        f"demo_path={demo_file}",
        f"weights_dir={tmp_path}",
        "load_bc=true",
        *TINY,
        f"hydra.run.dir={tmp_path / 'r'}",
        ok=False,
    )
    assert proc.returncode == 1 and "Traceback" not in proc.stderr  # one clear error
    assert proc.stderr.startswith("error: load_bc=true needs the BC policy")
    assert "python scripts/pretrain_bc.py suite=metaworld task=drawer_close" in proc.stderr


@pytest.mark.slow  # 25 s; in one process: test_checkpoint_logging.py, by CLI: test_experts.py
def test_bc_checkpoint_of_another_task_is_rejected(tmp_path, demo_file):
    weights = tmp_path / "w"
    run(
        "pretrain_bc.py",
        f"demo_path={demo_file}",
        f"weights_dir={weights}",
        "bc_steps=2",
        "eval_every_steps=2",
        *TINY,
        f"hydra.run.dir={tmp_path / 'bc'}",
    )
    bc = weights / "metaworld_features" / "drawer_close" / "seed1" / "bc.pt"
    # hammer with its shipped demos, but drawer_close's BC weights
    proc = run(
        "train_rot.py",
        "task=hammer",
        f"bc_checkpoint={bc}",
        "load_bc=true",
        *TINY,
        f"hydra.run.dir={tmp_path / 'r'}",
        ok=False,
    )
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "was trained for task='drawer_close', this run needs 'hammer'" in proc.stderr


@pytest.mark.parametrize(
    "script,override,message",
    [
        # one process each (8-20 s): three are slow; their messages are checked in one process in
        # test_bad_input.py (the bounds) and test_demos.py (a missing demo file)
        pytest.param(
            "train_rot.py",
            "num_train_frames=-5",
            "num_train_frames must be an integer >= 1",
            marks=pytest.mark.slow,
        ),
        ("train_rot.py", "num_demos=0", "num_demos must be an integer >= 1, got 0"),
        pytest.param(
            "pretrain_bc.py",
            "batch_size=0",
            "batch_size must be an integer >= 1, got 0",
            marks=pytest.mark.slow,
        ),
        pytest.param(
            "pretrain_bc.py",
            "demo_path=/nonexistent/demos.npz",
            "demo file /nonexistent",
            marks=pytest.mark.slow,
        ),
    ],
)
def test_a_user_error_is_one_line_and_a_non_zero_exit(tmp_path, script, override, message):
    proc = run(script, override, *TINY, f"hydra.run.dir={tmp_path / 'r'}", ok=False)
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-2000:]
    first, hint = proc.stderr.strip().splitlines()[-2:]
    assert first.startswith(f"error: {message}") and "debug=true" in hint
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r" / "eval.csv").exists()
    # the traceback stays one override away
    proc = run(script, override, "debug=true", *TINY, f"hydra.run.dir={tmp_path / 'd'}", ok=False)
    assert proc.returncode != 0 and message.split(",")[0] in proc.stderr
    assert "Traceback" in proc.stderr or "HYDRA_FULL_ERROR" in proc.stderr


@pytest.mark.parametrize(
    "script,overrides,message",
    [
        ("train_rot.py", ["suite=gymnasium", "task=gymnasium"], "task.env_id has no value: "
         "give it on the command line (task.env_id=...)"),
        ("import_minari.py", ["suite=gymnasium", "task=hopper"], "dataset has no value"),
        ("import_minari.py", ["dataset=x", "suite=gymnasium", "task=point_maze"],
         f"{ROOT}/expert_demos/gymnasium/point_maze/demos.npz exists: overwrite=true replaces it"),
    ],
)  # fmt: skip
def test_a_missing_value_or_a_shipped_file_is_one_line(tmp_path, script, overrides, message):
    if script == "train_rot.py":
        overrides = [*overrides, *TINY, f"hydra.run.dir={tmp_path / 'r'}"]
    proc = run(script, *overrides, ok=False)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-2].startswith(f"error: {message}")


@pytest.mark.skipif(__import__("torch").cuda.is_available(), reason="this machine has CUDA")
def test_device_cuda_without_cuda_is_one_line(tmp_path):
    proc = run("train_rot.py", *TINY, "device=cuda", f"hydra.run.dir={tmp_path / 'r'}", ok=False)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    first = proc.stderr.strip().splitlines()[-2]
    assert first.startswith("error: device=cuda but this machine has no CUDA device")
    assert not (tmp_path / "r" / "eval.csv").exists()


def test_unknown_task_is_a_clear_error(tmp_path):
    proc = run("train_rot.py", "task=flip_pancake", f"hydra.run.dir={tmp_path}", ok=False)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr  # Hydra's message, its choices
    assert "In 'train_rot': Could not find 'task/flip_pancake'" in proc.stderr
    assert "Available options in 'task':" in proc.stderr and "\tdrawer_close\n" in proc.stderr


def test_collect_regenerates_the_shipped_demos(demo_file):
    """collect_demos.py with seed 0 reproduces the first shipped drawer_close demos exactly."""
    from rot.data.demos import load_demos
    from rot.paths import demo_path

    fresh = load_demos(demo_file)
    shipped = load_demos(demo_path("expert_demos", "metaworld", "drawer_close"), num_demos=2)
    for field in ("features", "actions", "rewards", "successes", "seeds", "states", "pixels"):
        np.testing.assert_array_equal(getattr(fresh, field), getattr(shipped, field), err_msg=field)
