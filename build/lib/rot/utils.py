"""Seeding, device choice and small helpers shared by the scripts."""

from __future__ import annotations

import ctypes
import logging
import os
import random
from typing import Any

import numpy as np
import torch


def set_seed(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def resolve_device(device: str) -> torch.device:
    """``auto`` -> cuda if available else cpu; ``cuda`` without a GPU is an error."""
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device.startswith("cuda") and not torch.cuda.is_available():
        from rot.errors import ConfigError

        raise ConfigError(
            f"device={device} but this machine has no CUDA device (torch {torch.__version__}, "
            f"built for CUDA: {torch.version.cuda or 'no'}); use device=cpu or device=auto"
        )
    return torch.device(device)


def setup_rendering() -> None:
    """Headless MuJoCo rendering (EGL) unless the user chose a backend. Call from ``main``."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.environ["MUJOCO_GL"] == "egl":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    logging.getLogger("OpenGL").setLevel(logging.WARNING)  # "No OpenGL_accelerate" notice


# glibc mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_MAX = -1, -4


def tune_malloc(enabled: bool = True, trim_threshold: int = 1 << 30) -> bool:
    """Keep freed memory in the process for reuse (glibc only; a no-op elsewhere).

    By default glibc serves every allocation above ~128 kB-32 MB (batches, activations, gradients)
    with a fresh ``mmap`` and returns it on free, so each update page-faults its tensors in
    again. Serving them from the heap and not trimming it makes the buffers reusable
    (benchmarks/perf/update_step.py on the 2-vCPU box: a features update 84 -> 69 ms, a pixel update
    2.4 -> 1.2 s, with narrower ranges). Call from ``main`` (it changes the process's allocator).
    Returns whether the settings were applied.
    """
    if not enabled:
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    mallopt = getattr(libc, "mallopt", None)
    if mallopt is None:
        return False
    return bool(mallopt(_M_MMAP_MAX, 0)) and bool(mallopt(_M_TRIM_THRESHOLD, trim_threshold))


def rng_state() -> dict:
    """Global RNG states as tensors and plain types (loadable with ``weights_only=True``)."""
    legacy: Any = np.random.get_state()  # the legacy 5-tuple
    name, keys, pos, has_gauss, cached = legacy
    state = {
        "python": random.getstate(),
        "numpy": {
            "name": name,
            "keys": torch.from_numpy(keys.astype(np.int64)),
            "pos": int(pos),
            "has_gauss": int(has_gauss),
            "cached_gaussian": float(cached),
        },
        "torch": torch.get_rng_state(),
    }
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict) -> None:
    """Inverse of :func:`rng_state`."""
    random.setstate(state["python"])
    n = state["numpy"]
    np.random.set_state(
        (
            n["name"],
            n["keys"].numpy().astype(np.uint32),
            n["pos"],
            n["has_gauss"],
            n["cached_gaussian"],
        )
    )
    torch.set_rng_state(state["torch"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def plain_dict(cfg) -> dict[str, Any]:
    """A config node as a plain ``dict`` (interpolations resolved)."""
    from omegaconf import OmegaConf

    out = OmegaConf.to_container(cfg, resolve=True)
    if not isinstance(out, dict):
        raise TypeError(f"expected a mapping config node, got {type(out).__name__}")
    return {str(k): v for k, v in out.items()}
