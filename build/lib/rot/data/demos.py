"""Expert demonstrations: a versioned, pickle-free file format, its validator and loader.

Format (schema version 2): one ``.npz`` per task (a zip of ``.npy`` arrays, read with
``allow_pickle=False``) holding N episodes of T agent steps:

| array | shape | dtype |
|---|---|---|
| ``schema_version`` | () | int64 |
| ``suite``, ``task`` | () | unicode |
| ``features`` | (N, T+1, d) | float32 |
| ``states`` (optional) | (N, T+1, S) | float64, the simulator state of each step |
| ``pixels`` (optional) | (N, T+1, 3, H, W) | uint8, unstacked frames |
| ``actions`` | (N, T, A) | float32 in [-1, 1] |
| ``rewards`` | (N, T) | float32, environment reward |
| ``successes`` | (N, T) | bool |
| ``seeds`` | (N,) | int64, the collection seed of each episode |

``states`` (``SuiteEnv.get_state``: MuJoCo's qpos, qvel, act and mocap; dm_control's
``physics.get_state()``) replace pixels in the shipped files: a run that trains on pixels renders
them from the states with its own renderer on first use and caches them outside the repository
(``rot/data/demo_frames.py``). ``pixels`` remain for demos that have no simulator (imported 2022
files).
Version 1 files (no ``states``) still load. Files are written with fixed zip timestamps, so the
same demos give the same bytes.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from rot.data.replay import ExpertBatch
from rot.errors import UserError
from rot.obs_spec import ObsSpec

SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)  # version 1: the same fields without ``states``
_REQUIRED = (
    "schema_version",
    "suite",
    "task",
    "features",
    "actions",
    "rewards",
    "successes",
    "seeds",
)


class DemoError(UserError, ValueError):
    """A demo file is missing, malformed, or does not fit the requested task."""


@dataclass
class Demos:
    """N expert episodes (shapes in the module docstring)."""

    suite: str
    task: str
    features: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    successes: np.ndarray
    seeds: np.ndarray
    pixels: np.ndarray | None = None
    states: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.actions)

    def observations(self, obs_spec: ObsSpec) -> np.ndarray:
        """What the agent sees, ``(N, T+1, *obs_spec.shape)``: features, or stacked pixels."""
        if obs_spec.is_pixels:
            if self.pixels is None:
                raise DemoError(
                    f"demos of {self.suite}/{self.task} have no pixels: render them from their "
                    f"states first (rot.data.demo_frames.with_frames)"
                )
            return np.stack([obs_spec.stack(p) for p in self.pixels])
        return self.features

    def select(self, num: int) -> Demos:
        """The first ``num`` demos."""
        if num > len(self):
            raise DemoError(
                f"asked for {num} demos of {self.suite}/{self.task}, file has {len(self)}"
            )
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in ("features", "actions", "rewards", "successes", "seeds", "pixels", "states"):
            if kw[k] is not None:
                kw[k] = kw[k][:num]
        return Demos(**kw)

    def success_rate(self, at_end: bool = False) -> float:
        """Fraction of demos that succeed at any step (or at their last, ``at_end``)."""
        ok = self.successes[:, -1] if at_end else self.successes.any(axis=1)
        return float(ok.mean())


def validate(arrays: dict[str, np.ndarray], where: str) -> None:
    """Raise :class:`DemoError` naming ``where`` and the field on any schema violation."""

    def fail(field: str, msg: str):
        raise DemoError(f"{where}: field '{field}': {msg}")

    for k in _REQUIRED:
        if k not in arrays:
            fail(k, "missing")
    for k in ("suite", "task"):
        if arrays[k].shape != () or arrays[k].dtype.kind != "U":
            fail(k, f"expected a 0-d unicode string, got {arrays[k].shape} {arrays[k].dtype}")
    if arrays["schema_version"].shape != () or arrays["schema_version"].dtype.kind not in "iu":
        fail("schema_version", f"expected a 0-d integer, got {arrays['schema_version'].dtype}")
    version = int(arrays["schema_version"])
    if version not in READABLE_VERSIONS:
        fail("schema_version", f"is {version}, this code reads versions {READABLE_VERSIONS}")
    feats, acts = arrays["features"], arrays["actions"]
    if feats.ndim != 3 or feats.dtype != np.float32:
        fail("features", f"expected (N, T+1, d) float32, got {feats.shape} {feats.dtype}")
    if acts.ndim != 3 or acts.dtype != np.float32:
        fail("actions", f"expected (N, T, A) float32, got {acts.shape} {acts.dtype}")
    n, t = acts.shape[:2]
    if n < 1 or t < 1:
        fail("actions", f"no steps: shape {acts.shape}")
    if feats.shape[:2] != (n, t + 1):
        fail("features", f"expected leading shape {(n, t + 1)}, got {feats.shape[:2]}")
    for k, dtype in (("rewards", np.float32), ("successes", np.bool_)):
        if arrays[k].shape != (n, t) or arrays[k].dtype != dtype:
            fail(k, f"expected {(n, t)} {np.dtype(dtype)}, got {arrays[k].shape} {arrays[k].dtype}")
    if arrays["seeds"].shape != (n,):
        fail("seeds", f"expected ({n},), got {arrays['seeds'].shape}")
    for k in ("features", "actions", "rewards"):
        if not np.all(np.isfinite(arrays[k])):
            fail(k, "contains NaN or inf")
    if np.abs(acts).max() > 1.0 + 1e-6:
        fail("actions", f"outside [-1, 1] (max |a| = {np.abs(acts).max():.3g})")
    if "states" in arrays:
        st = arrays["states"]
        if version < 2:
            fail("states", "is not a field of schema version 1")
        if st.ndim != 3 or st.dtype != np.float64 or st.shape[:2] != (n, t + 1):
            fail("states", f"expected ({n}, {t + 1}, S) float64, got {st.shape} {st.dtype}")
        if not np.all(np.isfinite(st)):
            fail("states", "contains NaN or inf")
    if "pixels" in arrays:
        px = arrays["pixels"]
        if px.ndim != 5 or px.dtype != np.uint8 or px.shape[:3] != (n, t + 1, 3):
            fail("pixels", f"expected ({n}, {t + 1}, 3, H, W) uint8, got {px.shape} {px.dtype}")


def save_demos(path: str | Path, demos: Demos) -> None:
    """Write ``demos`` to ``path`` (validated; byte-reproducible; atomic rename)."""
    arrays = {
        "schema_version": np.asarray(SCHEMA_VERSION, dtype=np.int64),
        "suite": np.asarray(demos.suite),
        "task": np.asarray(demos.task),
        "features": demos.features.astype(np.float32),
        "actions": demos.actions.astype(np.float32),
        "rewards": demos.rewards.astype(np.float32),
        "successes": demos.successes.astype(bool),
        "seeds": demos.seeds.astype(np.int64),
    }
    if demos.states is not None:
        arrays["states"] = demos.states.astype(np.float64)
    if demos.pixels is not None:
        arrays["pixels"] = demos.pixels.astype(np.uint8)
    validate(arrays, str(path))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, arr in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.array(arr, order="C"), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, buf.getvalue())
    tmp.replace(path)


def collect_command(suite: str | None, task: str | None) -> str:
    """The command that makes a task's demo file (DMC: train an expert first)."""
    suite, task = suite or "<suite>", task or "<task>"
    if suite == "dmc":
        return (
            f"python scripts/train_expert.py suite=dmc task={task} && python "
            f"scripts/collect_demos.py suite=dmc task={task} expert=trained min_return=<return>"
        )
    return f"python scripts/collect_demos.py suite={suite} task={task}"


def load_demos(
    path: str | Path,
    num_demos: int | None = None,
    suite: str | None = None,
    task: str | None = None,
    require_pixels: bool = False,
) -> Demos:
    """Load and validate a demo file (never unpickles).

    Args:
        path: the ``.npz`` file.
        num_demos: keep the first ``num_demos`` (error if the file has fewer).
        suite, task: if given, must match the file's.
        require_pixels: error if the file can give no pixels (``obs_type=pixels``): neither
            ``pixels`` nor ``states`` to render them from (``rot/data/demo_frames.py``).
    """
    path = Path(path)
    if not path.is_file():
        command = collect_command(suite, task)
        raise DemoError(f"demo file {path} not found; create it with: {command}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as e:
        raise DemoError(f"{path}: not a readable demo file ({type(e).__name__}: {e})") from e
    validate(arrays, str(path))
    demos = Demos(
        suite=str(arrays["suite"]),
        task=str(arrays["task"]),
        features=arrays["features"],
        actions=arrays["actions"],
        rewards=arrays["rewards"],
        successes=arrays["successes"],
        seeds=arrays["seeds"],
        pixels=arrays.get("pixels"),
        states=arrays.get("states"),
    )
    if suite is not None and demos.suite != suite:
        raise DemoError(f"{path}: demos are for suite {demos.suite!r}, not {suite!r}")
    if task is not None and demos.task != task:
        raise DemoError(f"{path}: demos are for task {demos.task!r}, not {task!r}")
    if require_pixels and demos.pixels is None and demos.states is None:
        raise DemoError(
            f"{path}: obs_type=pixels but the file has neither 'pixels' nor simulator 'states' "
            f"to render them from (features only)"
        )
    if num_demos is not None:
        demos = demos.select(num_demos)
    return demos


class ExpertSampler:
    """Uniform (observation, action) pairs from demos, kept on the device.

    Args:
        demos: the expert episodes.
        obs_spec: the run's observations (how demos become them).
        device: torch device for batches.
        seed: sampling seed.
    """

    def __init__(self, demos: Demos, obs_spec: ObsSpec, device, seed: int = 0):
        import torch

        obs = demos.observations(obs_spec)[:, :-1]  # (N, T, ...)
        self.obs = torch.as_tensor(obs.reshape(-1, *obs.shape[2:]), device=device)
        self.action = torch.as_tensor(
            demos.actions.reshape(-1, demos.actions.shape[-1]), device=device
        )
        self.generator = torch.Generator(device="cpu").manual_seed(seed)

    def __len__(self) -> int:
        return len(self.action)

    def sample(self, batch_size: int):
        import torch

        idx = torch.randint(len(self.action), (batch_size,), generator=self.generator)
        idx = idx.to(self.action.device)
        return ExpertBatch(obs=self.obs[idx], action=self.action[idx])
