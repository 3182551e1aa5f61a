"""Exclusive file locks (``flock``), in one place: one process at a time writes a run dir or runs
a study (:func:`held`, refused at once), pretrains a BC checkpoint (:func:`waited`), writes a
study's results (:func:`waited_folder`), or holds a slot of a runners' pool (:func:`taken`).
Where the filesystem has no ``flock`` (some cluster mounts), all but the last go on unlocked
after one note; a pool slot is refused."""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

from rot.errors import UserError

PROBE_RETRIES, PROBE_WAIT_S = 2, 0.05
""":func:`held` asks again this many times, this far apart, before it refuses: :func:`holder`
holds a lock for microseconds, a run holds it for its life."""


def _locked(f: IO[str] | int, how: int, lock_file: Path) -> bool:
    """``flock(f, how)``: True once it holds, False (after one ``note:`` line) on a filesystem
    without ``flock`` (some cluster mounts): the caller goes on unlocked. A lock that another
    holds raises ``BlockingIOError`` with ``LOCK_NB``, and is waited for without it."""
    try:
        fcntl.flock(f, how)
    except BlockingIOError:
        raise
    except OSError as e:
        print(f"note: cannot lock {lock_file} ({e.strerror}): unlocked", file=sys.stderr)
        return False
    return True


def _written_holder(f: IO[str]) -> str:
    """The ``host:pid`` that the holder of the lock file ``f`` wrote in it."""
    f.seek(0)
    return f.read().strip() or "unknown"


def holder(lock_file: Path) -> str | None:
    """The ``host:pid`` of the process that holds ``lock_file`` (:func:`held`) now, or None
    where none does (or the file is missing, or the filesystem has no ``flock``)."""
    try:
        f = open(lock_file)
    except FileNotFoundError:
        return None
    with f:
        try:
            fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _written_holder(f)
        except OSError:
            return None
        fcntl.flock(f, fcntl.LOCK_UN)
        return None


@contextlib.contextmanager
def held(
    lock_file: Path, busy: Callable[[str], str], error: type[UserError] = UserError
) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``lock_file`` (made where missing; it keeps this process's
    ``host:pid``) until the block ends. Where another process, or another block of this one,
    holds it: ``error(busy(<the holder's host:pid>))``, within 0.1 s. The OS frees the lock when the
    process ends, killed or not; the file stays, it holds nothing. On a filesystem without
    ``flock`` one ``note:`` line says so and the block runs unlocked."""
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_file, "a+") as f:
        for attempt in range(PROBE_RETRIES + 1):
            try:
                locked = _locked(f, fcntl.LOCK_EX | fcntl.LOCK_NB, lock_file)
                break
            except BlockingIOError:  # a holder, or for a moment a process asking who holds it
                if attempt == PROBE_RETRIES:
                    raise error(busy(_written_holder(f))) from None
                time.sleep(PROBE_WAIT_S)
        if locked:
            f.seek(0)
            f.truncate()
            f.write(f"{socket.gethostname()}:{os.getpid()}\n")
            f.flush()
        try:
            yield
        finally:
            if locked:
                fcntl.flock(f, fcntl.LOCK_UN)


@contextlib.contextmanager
def _waited_on(f: IO[str] | int, lock_file: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on the open ``f`` until the block ends, waiting first while
    another holds it (unlocked after one note where the filesystem has none)."""
    locked = _locked(f, fcntl.LOCK_EX, lock_file)
    try:
        yield
    finally:
        if locked:
            fcntl.flock(f, fcntl.LOCK_UN)


@contextlib.contextmanager
def waited(lock_file: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``lock_file`` (made where missing) until the block ends,
    waiting first while another process (or block) holds it. Freed by the OS as :func:`held` is;
    on a filesystem without ``flock``, one ``note:`` line and the block runs unlocked (two
    sweeps may then pretrain one checkpoint both: each writes its own temporary file)."""
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_file, "a") as f, _waited_on(f, lock_file):
        yield


@contextlib.contextmanager
def waited_folder(folder: Path) -> Iterator[None]:
    """As :func:`waited`, on the folder itself (made where missing): no lock file is left in it
    (a study's results folder holds only what is committed). The writers of one file in
    ``folder`` take turns."""
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder, os.O_RDONLY)
    try:
        with _waited_on(fd, folder):
            yield
    finally:
        os.close(fd)


def taken(lock_file: Path) -> int | None:
    """A descriptor of ``lock_file`` (made where missing) that holds its exclusive ``flock`` from
    now until it is closed (``os.close``; or the process ends), or None where another holds it.
    A slot that cannot be held alone is no slot: on a filesystem without ``flock``, a
    :class:`UserError` in one line."""
    fd = os.open(lock_file, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    except OSError as e:
        os.close(fd)
        raise UserError(
            f"cannot lock {lock_file} ({e.strerror}): the pool's slots need flock; give "
            f"--pool a folder on a local disk, or run without --pool"
        ) from None
    return fd
