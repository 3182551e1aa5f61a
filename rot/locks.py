"""Exclusive, non-blocking file locks: one process at a time writes a run dir, or runs a study."""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

from rot.errors import UserError


@contextlib.contextmanager
def held(lock_file: Path, busy: str, error: type[UserError] = UserError) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``lock_file`` (made where missing; it keeps this process's
    pid) until the block ends. Where another process, or another block of this one, holds it:
    ``error(busy)`` at once, with ``{pid}`` in ``busy`` replaced by the holder's pid. The OS
    frees the lock when the process ends, killed or not; the file stays, it holds nothing."""
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_file, "a+") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            raise error(busy.replace("{pid}", f.read().strip() or "unknown")) from None
        f.seek(0)
        f.truncate()
        f.write(f"{os.getpid()}\n")
        f.flush()
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
