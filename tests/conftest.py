import os
import tempfile

import pytest

# Rendering backend for tests that build Meta-World envs (scripts set it in main()).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
# Demo frames rendered by the tests (rot/demo_frames.py) stay out of the user's cache.
os.environ.setdefault("ROT_CACHE_DIR", tempfile.mkdtemp(prefix="rot-test-cache-"))


@pytest.fixture(autouse=True)
def _torch_seed():
    import torch

    torch.manual_seed(0)
