import os
import tempfile

import pytest

# Rendering backend for tests that build Meta-World envs (scripts set it in main()).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# Under pytest-xdist (make test: one process per core) each worker and the runs it starts use
# one thread, so that the workers do not oversubscribe the cores.
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")
# Demo frames rendered by the tests (rot/data/demo_frames.py) stay out of the user's cache.
os.environ.setdefault("ROT_CACHE_DIR", tempfile.mkdtemp(prefix="rot-test-cache-"))


@pytest.fixture(autouse=True, scope="session")
def _settings_schemas():
    """The settings classes as Hydra schemas, for the tests that compose configs (as the scripts
    register them)."""
    from rot.schemas import register_configs

    register_configs()


@pytest.fixture(autouse=True)
def _torch_seed():
    import torch

    torch.manual_seed(0)
