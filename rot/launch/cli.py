"""What the scripts share around their Hydra entry points: a user's mistake as one line."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

from omegaconf import DictConfig

from rot.errors import UserError

HINT = "(debug=true or HYDRA_FULL_ERROR=1 shows the traceback)"


@contextlib.contextmanager
def user_errors(cfg: DictConfig | dict, hint: str = HINT) -> Iterator[None]:
    """Inside, a :class:`~rot.errors.UserError` (a bad config value, a missing or malformed demo
    file or checkpoint, a used run dir) prints ``error: <message>`` on stderr and exits with
    status 1. ``debug=true`` or ``HYDRA_FULL_ERROR=1`` re-raise it with its traceback; so does a
    multirun job, whose error Hydra reports per job. Any other exception is a bug: it propagates.
    """
    try:
        yield
    except UserError as e:
        if cfg.get("debug", False) or os.environ.get("HYDRA_FULL_ERROR") == "1" or _in_multirun():
            raise
        print(f"error: {e}\n{hint}", file=sys.stderr, flush=True)
        raise SystemExit(1) from None


def _in_multirun() -> bool:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN
