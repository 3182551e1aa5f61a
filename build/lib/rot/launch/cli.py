"""What the scripts share around their Hydra entry points: a user's mistake as one line."""

from __future__ import annotations

import contextlib
import os
import re
import sys
from collections.abc import Iterator

from omegaconf import DictConfig

from rot.errors import UserError

HINT = "(debug=true or HYDRA_FULL_ERROR=1 shows the traceback)"


@contextlib.contextmanager
def user_errors(cfg: DictConfig | dict, hint: str = HINT) -> Iterator[None]:
    """Inside, a :class:`~rot.errors.UserError` (a bad config value, a missing or malformed demo
    file or checkpoint, a used run dir), or a config value left at ``???``, prints
    ``error: <message>`` on stderr and exits with status 1. ``debug=true`` or
    ``HYDRA_FULL_ERROR=1`` re-raise it with its traceback; so does a multirun job, whose error
    Hydra reports per job. Any other exception is a bug: it propagates.
    """
    from omegaconf.errors import InterpolationToMissingValueError, MissingMandatoryValue

    try:
        yield
    except (UserError, MissingMandatoryValue, InterpolationToMissingValueError) as e:
        if cfg.get("debug", False) or os.environ.get("HYDRA_FULL_ERROR") == "1" or _in_multirun():
            raise
        print(f"error: {_message(e)}\n{hint}", file=sys.stderr, flush=True)
        raise SystemExit(1) from None


def _message(e: Exception) -> str:
    """The line a user error prints: a missing config value (``???``) names its key and how to
    give it."""
    if isinstance(e, UserError):
        return str(e)
    match = re.search(r"Missing mandatory value: ([\w.]+)", str(e))
    key = match.group(1) if match else getattr(e, "full_key", "?")
    return f"{key} has no value: give it on the command line ({key}=...)"


def _in_multirun() -> bool:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN
