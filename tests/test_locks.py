"""rot.locks: a filesystem without ``flock`` (one note and the work goes on unlocked, or a pool
slot refused), a pool slot, and a lock asked for while another process probes it (the locks in
use: test_resume.py, test_sweep.py, test_study.py)."""

import errno
import os

from rot import locks


def test_without_flock_a_held_or_waited_lock_is_a_note_and_a_pool_slot_refused(
    tmp_path, monkeypatch, capsys
):
    import pytest

    from rot.errors import UserError
    from rot.training import resume

    def no_flock(f, how):
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(locks.fcntl, "flock", no_flock)
    ran = []
    with resume.hold(tmp_path / "run"):  # a run dir's lock (held)
        ran.append(1)
    with locks.waited(tmp_path / "bc.pt.lock"):
        ran.append(2)
    with locks.waited_folder(tmp_path / "results"):  # a study's results folder
        ran.append(3)
    assert ran == [1, 2, 3]
    assert capsys.readouterr().err.splitlines() == [
        f"note: cannot lock {tmp_path / 'run' / resume.LOCK_FILE} (No locks available): unlocked",
        f"note: cannot lock {tmp_path / 'bc.pt.lock'} (No locks available): unlocked",
        f"note: cannot lock {tmp_path / 'results'} (No locks available): unlocked",
    ]
    slot = tmp_path / "slot0"
    with pytest.raises(UserError, match=rf"^cannot lock {slot} \(No locks available\): the "
                                        r"pool's slots need flock; give --pool a folder on a local "
                                        r"disk, or run without --pool$"):  # fmt: skip
        locks.taken(slot)


def test_a_slot_is_taken_once_until_its_descriptor_closes(tmp_path):
    first = locks.taken(tmp_path / "slot0")
    assert first is not None
    assert locks.taken(tmp_path / "slot0") is None  # another open file: refused, even here
    os.close(first)
    again = locks.taken(tmp_path / "slot0")
    assert again is not None
    os.close(again)


def test_a_lock_asked_for_while_holder_probes_it_is_still_taken(tmp_path, monkeypatch):
    import fcntl
    import socket

    real, calls = fcntl.flock, []

    def probed_once(f, how):  # the first try meets holder()'s shared lock of a moment
        calls.append(how)
        if len(calls) == 1:
            raise BlockingIOError(errno.EWOULDBLOCK, "Resource temporarily unavailable")
        return real(f, how)

    monkeypatch.setattr(locks.fcntl, "flock", probed_once)
    with locks.held(tmp_path / ".run.lock", lambda who: f"busy: {who}"):
        mine = (tmp_path / ".run.lock").read_text()
    assert mine == f"{socket.gethostname()}:{os.getpid()}\n"
    assert calls[:2] == [fcntl.LOCK_EX | fcntl.LOCK_NB] * 2
