import os

import pytest

# Rendering backend for tests that build Meta-World envs (scripts set it in main()).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


@pytest.fixture(autouse=True)
def _torch_seed():
    import torch

    torch.manual_seed(0)
