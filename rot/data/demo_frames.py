"""Demo pixels: a rendering of the demos' simulator states, made on first use and cached.

Shipped demo files hold simulator states, not pixels (``rot/data/demos.py``). A run that trains on
pixels renders each demo step's state with the renderer the agent trains with
(``SuiteEnv.render_state``, after a reset of the demo's seed so the task variation's model is in
place), which gives the frames bit for bit as they were recorded during collection on the same
machine (``tests/test_demo_frames.py``). The frames are cached as
``<cache>/demo_frames/<suite>/<task>/<key>.npy``, where ``key`` hashes the states, the seeds, the
task and suite settings and the simulator packages' versions, so any change re-renders.

Cache directory: the run's ``cache_dir=``, else ``$ROT_CACHE_DIR``, else ``$XDG_CACHE_HOME/rot``,
else ``~/.cache/rot``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from rot.data.demos import DemoError, Demos
from rot.utils import plain_dict

RENDER_VERSION = 2  # bump when the renderer changes what a state looks like (2: Fetch's goal)
# Task keys that do not change a frame (a new value must not re-render).
_NOT_VISUAL = ("num_train_frames", "stddev_schedule_drq")
_PACKAGES = ("mujoco", "dm-control", "metaworld", "gymnasium", "gymnasium-robotics")


def cache_dir() -> Path:
    """``$ROT_CACHE_DIR``, else ``$XDG_CACHE_HOME/rot``, else ``~/.cache/rot``."""
    if os.environ.get("ROT_CACHE_DIR"):
        return Path(os.environ["ROT_CACHE_DIR"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser() / "rot"


def _versions() -> dict[str, str]:
    out = {}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "-"
    return out


def frames_key(demos: Demos, suite_cfg: DictConfig, task_cfg: DictConfig) -> str:
    """A hex digest of everything the frames depend on: states, seeds, task and suite settings,
    the simulator packages' versions and :data:`RENDER_VERSION`."""
    task = plain_dict(task_cfg)
    for k in _NOT_VISUAL:
        task.pop(k, None)
    settings = {
        "render_version": RENDER_VERSION,
        "suite": suite_cfg.name,
        "img_size": int(suite_cfg.img_size),
        "task": task,
        "versions": _versions(),
    }
    h = hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode())
    h.update(np.ascontiguousarray(demos.seeds, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(demos.states, dtype=np.float64).tobytes())
    return h.hexdigest()[:32]


def _no_states(demos: Demos) -> DemoError:
    return DemoError(
        f"demos of {demos.suite}/{demos.task} have neither pixels nor simulator states to "
        f"render them from: use obs_type=features, or recollect them: python "
        f"scripts/collect_demos.py suite={demos.suite} task={demos.task}"
    )


def render_frames(demos: Demos, suite_cfg: DictConfig, task_cfg: DictConfig) -> np.ndarray:
    """Render every demo step from its state: ``(N, T+1, 3, H, W)`` uint8.

    Demo ``n`` is drawn in an environment reset with its collection seed ``demos.seeds[n]``
    (the variation it was collected in)."""
    from rot.envs import make_env

    if demos.states is None:
        raise _no_states(demos)
    episodes = []
    for seed, states in zip(demos.seeds, demos.states, strict=True):
        env = make_env(suite_cfg, task_cfg, "features", seed=int(seed))
        try:
            env.suite_env.reset()
            width = env.suite_env.get_state().shape[-1]
            if states.shape[-1] != width:
                raise DemoError(
                    f"demos of {demos.suite}/{demos.task} hold simulator states of width "
                    f"{states.shape[-1]}, this task's are {width}: the file was recorded for "
                    f"another task or simulator version (recollect with scripts/collect_demos.py)"
                )
            episodes.append(np.stack([env.suite_env.render_state(s) for s in states]))
        finally:
            env.close()
    return np.stack(episodes)


def task_config(suite: str, task: str, overrides: tuple[str, ...] = ()) -> DictConfig:
    """The repository's collection config for ``suite``/``task`` (what its demo files were made
    with): ``cfg.suite`` and ``cfg.task`` are what :func:`render_frames` needs."""
    from hydra import compose, initialize_config_dir

    from rot.paths import REPO_ROOT

    with initialize_config_dir(str(REPO_ROOT / "cfgs"), version_base="1.3"):
        return compose("collect_demos", [f"suite={suite}", f"task={task}", *overrides])


def with_frames(
    demos: Demos,
    suite_cfg: DictConfig,
    task_cfg: DictConfig,
    cache: str | Path | None = None,
    log=print,
) -> Demos:
    """``demos`` with ``pixels``: the file's own, else the cached rendering of its states, else
    a new rendering (then cached). ``cache``: default :func:`cache_dir`."""
    if demos.pixels is not None:
        return demos
    if demos.states is None:
        raise _no_states(demos)
    key = frames_key(demos, suite_cfg, task_cfg)
    n, t1 = demos.states.shape[:2]
    size = int(suite_cfg.img_size)
    shape = (n, t1, 3, size, size)
    path = Path(cache or cache_dir()) / "demo_frames" / demos.suite / demos.task / f"{key}.npy"
    pixels = None
    if path.is_file():
        try:
            pixels = np.load(path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as e:
            log(f"demo frames cache {path} unreadable ({type(e).__name__}); rendering again")
        if pixels is not None and (pixels.shape != shape or pixels.dtype != np.uint8):
            log(f"demo frames cache {path} has {pixels.shape} {pixels.dtype}; rendering again")
            pixels = None
    if pixels is None:
        log(
            f"rendering {n} demo episode(s) of {demos.suite}/{demos.task} from their states "
            f"(once; cached in {path.parent})"
        )
        pixels = render_frames(demos, suite_cfg, task_cfg)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".tmp", delete=False) as f:
                np.save(f, pixels, allow_pickle=False)
            os.replace(f.name, path)
        except OSError as e:  # a read-only cache costs a rendering per run, not the run
            log(f"could not cache the demo frames in {path.parent} ({e}); set cache_dir=")
    return dataclasses.replace(demos, pixels=pixels)
