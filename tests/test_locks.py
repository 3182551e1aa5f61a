"""rot.locks where the filesystem has no ``flock``: one note, and the work goes on unlocked (the
locks themselves: test_resume.py, test_sweep.py, test_study.py)."""

import errno
import os

from rot import locks


def test_without_flock_a_waited_lock_and_a_pool_slot_are_one_note_each(tmp_path, monkeypatch,
                                                                        capsys):  # fmt: skip
    def no_flock(f, how):
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(locks.fcntl, "flock", no_flock)
    ran = []
    with locks.waited(tmp_path / "bc.pt.lock"):
        ran.append(1)
    fd = locks.taken(tmp_path / "slot0")
    assert ran == [1] and isinstance(fd, int)
    os.close(fd)
    assert capsys.readouterr().err.splitlines() == [
        f"note: cannot lock {tmp_path / 'bc.pt.lock'} (No locks available): unlocked",
        f"note: cannot lock {tmp_path / 'slot0'} (No locks available): unlocked",
    ]


def test_a_slot_is_taken_once_until_its_descriptor_closes(tmp_path):
    first = locks.taken(tmp_path / "slot0")
    assert first is not None
    assert locks.taken(tmp_path / "slot0") is None  # another open file: refused, even here
    os.close(first)
    again = locks.taken(tmp_path / "slot0")
    assert again is not None
    os.close(again)
