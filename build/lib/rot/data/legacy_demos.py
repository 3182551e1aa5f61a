"""Import demos in the 2022 ROT code's format through a restricted unpickler.

The 2022 ``expert_demos.pkl`` is a pickle of ``[observations, states, actions, rewards]``, each
indexed by demo: ``observations (T, 3k, H, W)`` frame-stacked uint8 pixels of ``o_0 .. o_{T-1}``
(the final observation is not recorded), ``states (T, d)`` the features of the same steps,
``actions (T, A)`` (``actions[t]`` taken at ``o_t``) and ``rewards (T,)`` (``rewards[t]`` received
on arriving at ``o_t``; ``rewards[0]`` belongs to the reset).

Our format stores ``T+1`` observations per ``T`` transitions, so the last action (whose next
observation was never recorded) is dropped: ``T-1`` transitions, nothing invented. Pixels are
unstacked (the newest frame of each stack, after checking the stacks overlap as frame stacks do).
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path

import numpy as np

from rot.data.demos import DemoError, Demos
from rot.errors import MissingFileError

# What a pickle of numpy arrays, lists, tuples and numbers needs, and nothing else.
ALLOWED = {
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy", "ndarray"),
    ("numpy", "dtype"),
}


class RefusedGlobal(pickle.UnpicklingError):
    """The pickle asked for a global outside :data:`ALLOWED`."""


class RestrictedUnpickler(pickle.Unpickler):
    """Resolves only numpy's array/dtype/scalar constructors; any other global is refused."""

    def find_class(self, module: str, name: str):
        if (module, name) in ALLOWED:
            return super().find_class(module, name)
        raise RefusedGlobal(
            f"refusing to load {module}.{name}: a demo pickle may hold only numpy arrays, lists, "
            f"tuples and numbers"
        )


def load_pickle(path: str | Path):
    """Unpickle ``path`` with :class:`RestrictedUnpickler` (nothing in it is executed)."""
    path = Path(path)
    if not path.is_file():
        raise MissingFileError(f"demo pickle {path} not found")
    try:
        return RestrictedUnpickler(io.BytesIO(path.read_bytes())).load()
    except RefusedGlobal as e:
        raise DemoError(f"{path}: {e}") from e
    except Exception as e:  # noqa: BLE001 - truncated or not a pickle
        raise DemoError(f"{path}: not a readable demo pickle ({type(e).__name__}: {e})") from e


def _per_demo(x, name: str) -> list[np.ndarray]:
    """A list/tuple/array over demos -> one array per demo (``None`` rewards, e.g. at reset,
    become 0)."""
    out = [np.asarray([0.0 if v is None else v for v in d] if name == "rewards" else d) for d in x]
    if not out:
        raise DemoError(f"'{name}' holds no demos")
    return out


def convert(
    payload, suite: str, task: str, frame_stack: int = 3, successful: bool = False
) -> Demos:
    """2022 payload ``[observations, states, actions, rewards]`` -> :class:`Demos`.

    ``successful``: mark each demo as succeeding at its last step (the 2022 files do not record
    success; the 2022 scripts kept only episodes above a return threshold).
    """
    if not isinstance(payload, (list, tuple)) or len(payload) != 4:
        raise DemoError("expected a list [observations, states, actions, rewards]")
    obs, states, actions, rewards = (
        _per_demo(x, n)
        for x, n in zip(payload, ("observations", "states", "actions", "rewards"), strict=True)
    )
    if not len(obs) == len(states) == len(actions) == len(rewards):
        raise DemoError(
            f"demo counts differ: {len(obs)} observations, {len(states)} states, "
            f"{len(actions)} actions, {len(rewards)} rewards"
        )
    lengths = {len(a) for a in actions}
    if len(lengths) != 1:
        raise DemoError(f"demos of different lengths {sorted(lengths)}: not supported")
    t = lengths.pop()
    frames = []
    for i, (o, s, r) in enumerate(zip(obs, states, rewards, strict=True)):
        if not (len(o) == len(s) == len(r) == t):
            raise DemoError(f"demo {i}: {len(o)} observations, {len(s)} states, {t} actions")
        if o.ndim != 4 or o.shape[1] % frame_stack:
            raise DemoError(f"demo {i}: observations {o.shape} are not (T, {frame_stack}*C, H, W)")
        c = o.shape[1] // frame_stack
        if frame_stack > 1 and not np.array_equal(o[1:, :-c], o[:-1, c:]):
            raise DemoError(f"demo {i}: observations are not stacks of {frame_stack} frames")
        frames.append(o[:, -c:])  # the newest frame of each stack
    return Demos(
        suite=suite,
        task=task,
        features=np.stack(states).astype(np.float32),  # (N, T, d): o_0 .. o_{T-1}
        actions=np.stack(actions)[:, :-1].astype(np.float32),  # last action: no next obs
        rewards=np.stack(rewards)[:, 1:].astype(np.float32),  # reward of o_t -> o_{t+1}
        successes=_last(successful, len(actions), t - 1),
        seeds=np.full(len(actions), -1, np.int64),
        pixels=np.stack(frames).astype(np.uint8),
    )


def _last(flag: bool, n: int, t: int) -> np.ndarray:
    out = np.zeros((n, t), bool)
    out[:, -1] = flag
    return out
