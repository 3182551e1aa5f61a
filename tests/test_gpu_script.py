"""benchmarks/gpu.sh cannot rot before a GPU is lent: its dry run (every step, tiny sizes,
device=cpu) passes here; what it runs on the GPU exists and needs nothing it does not carry; the
metaworld wheel it carries is slimmed without dropping a file any of its MJCF or Python names."""

import csv
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "gpu.sh"
STEPS = ["device", "tests", "ot_rewarder", "update_step", "end_to_end", "bc_pixels",
         "rot_pixels", "curve"]  # fmt: skip


@pytest.mark.slow  # 115 s on the Zen 2 box: make test-slow (and benchmarks/gpu.sh itself)
def test_dry_run_runs_every_step(tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "GPU_DRY_RUN": "1", "PY": sys.executable, "OUT": str(out),
           "GPU_RUNS": str(tmp_path / "runs"), "OMP_NUM_THREADS": "1"}  # fmt: skip
    proc = subprocess.run(["bash", str(SCRIPT)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=900)  # fmt: skip
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-4000:]
    for step in STEPS:
        assert re.search(rf"^== {step}: exit 0 after \d+ s$", log, re.MULTILINE), (
            step,
            log[-3000:],
        )
    files = sorted(p.name for p in out.iterdir())
    assert files == ["end_to_end.md", "gpu.log", "ot_rewarder.md", "rot_drawer_pixels.png",
                     "rot_drawer_pixels_eval.csv", "update_step.md"]  # fmt: skip
    assert len(files) <= 8  # what the device tool brings back
    assert "| features | 63x1 | shipped |" in (out / "ot_rewarder.md").read_text()
    assert "| features | malloc default |" in (out / "update_step.md").read_text()
    assert "| drawer_features |" in (out / "end_to_end.md").read_text()
    with open(out / "rot_drawer_pixels_eval.csv") as f:
        frames = [int(float(r["frame"])) for r in csv.DictReader(f)]
    assert frames[0] == 0 and frames[-1] >= 252  # the BC start and evals after updates
    assert (out / "rot_drawer_pixels.png").stat().st_size > 1000
    assert "drawer_close frame (3, 84, 84)" in (out / "gpu.log").read_text()


def _real_mode_list(name: str) -> list[str]:
    """A bash array of the GPU (non-dry) branch of gpu.sh."""
    text = SCRIPT.read_text().split("\nelse\n", 1)[1].split("\nfi\n", 1)[0]
    body = re.search(rf"^\s*{name}=\((.*?)\)", text, re.MULTILINE | re.DOTALL).group(1)
    return [w for w in re.sub(r"#.*", "", body).split()]


def test_the_gpu_branch_runs_what_exists_and_needs_no_pot():
    tests = _real_mode_list("TESTS")
    assert len(tests) >= 5
    for name in tests:
        path = ROOT / name
        assert path.is_file(), name
        source = path.read_text()
        assert not re.search(r"^\s*(import ot\b|from ot\b)", source, re.MULTILINE), (
            f"{name} imports POT, which the GPU run does not carry"
        )
    assert subprocess.run(["bash", "-n", str(SCRIPT)]).returncode == 0


def test_slim_wheel_drops_only_files_nothing_names(tmp_path):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from slim_wheel import slim
    finally:
        sys.path.pop(0)
    src = tmp_path / "pkg-1.0-py3-none-any.whl"
    files = {
        "pkg/__init__.py": b"TEX = 'logo.png'\n",
        "pkg/assets/scene.xml": b'<texture file="wood.png"/><mesh file="meshes/base.stl"/>',
        "pkg/assets/wood.png": b"used by the xml",
        "pkg/assets/darkwood.png": b"named by nothing (its name contains wood.png)",
        "pkg/assets/logo.png": b"used by the python",
        "pkg/assets/meshes/base.stl": b"used",
        "pkg/assets/meshes/old.stl": b"unused",
    }
    record = "".join(f"{n},sha256=x,1\n" for n in files) + "pkg-1.0.dist-info/RECORD,,\n"
    with zipfile.ZipFile(src, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
        z.writestr("pkg-1.0.dist-info/RECORD", record)
    n, size = slim(src, tmp_path / "slim.whl")
    with zipfile.ZipFile(tmp_path / "slim.whl") as z:
        kept = set(z.namelist())
        new_record = z.read("pkg-1.0.dist-info/RECORD").decode()
        assert z.read("pkg/assets/wood.png") == files["pkg/assets/wood.png"]
    dropped = {"pkg/assets/darkwood.png", "pkg/assets/meshes/old.stl"}
    assert n == 2 and size == sum(len(files[d]) for d in dropped)
    assert kept == (set(files) - dropped) | {"pkg-1.0.dist-info/RECORD"}
    assert all(d not in new_record for d in dropped) and "pkg/assets/wood.png" in new_record


# what the GPU run imports: the trainer, BC, the sweep callbacks, a Meta-World env rendering,
# a composed config, TensorBoard, the benchmarks and pytest
_IMPORTS = r"""
import importlib.metadata as md, sys
import rot.training.trainer, rot.training.bc, rot.launch.slurm, rot.launch.sweep
from rot.envs.metaworld import MetaWorldEnv
env = MetaWorldEnv("drawer-close-v3", seed=0); env.reset(); env.render(); env.close()
from hydra import compose, initialize_config_dir
from rot.schemas import register_configs
register_configs()
with initialize_config_dir(config_dir=sys.argv[1] + "/cfgs", version_base="1.3"):
    compose("train_rot", ["obs_type=pixels"])
from torch.utils.tensorboard import SummaryWriter
sys.path.insert(0, sys.argv[1] + "/benchmarks/perf")
import update_step, end_to_end, ot_rewarder, pytest
names = md.packages_distributions()
tops = {m.split(".")[0] for m in list(sys.modules)}
print(" ".join(sorted({d for t in tops for d in names.get(t, [])})))
"""


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def test_the_gpu_run_imports_only_what_the_machine_has_or_is_carried():
    """glfw, say: gymnasium imports it, the GPU image lacks it, so it must travel as a wheel."""
    image = {
        _norm(line)
        for line in (ROOT / "benchmarks" / "reference" / "gpu_image_packages.txt")
        .read_text()
        .splitlines()
        if line and not line.startswith("#")
    }
    wheels = (ROOT / "benchmarks" / "gpu_wheels.sh").read_text()
    carried = {_norm(n) for n in re.findall(r"([A-Za-z0-9_.\-]+)==[\w.]+", wheels)}
    env = {**os.environ, "MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl", "OMP_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", _IMPORTS, str(ROOT)],
        capture_output=True, text=True, env=env, check=True, timeout=300,
    )  # fmt: skip
    used = {_norm(d) for d in out.stdout.split()}
    # hydra's plugin discovery imports the launchers installed here; the GPU run uses neither
    optional = {"rot", "hydra-joblib-launcher", "hydra-submitit-launcher"}
    assert "glfw" in used and "mujoco" in used  # the check sees what it should
    missing = used - image - carried - optional
    assert not missing, f"the GPU run imports {sorted(missing)}: add them to gpu_wheels.sh"
