"""Episodes on disk, so that a killed run can rebuild its replay buffer exactly.

Each episode that enters the replay is also written to ``<run_dir>/episodes/<index>.npz``
(uncompressed, ``allow_pickle=False``, atomic rename) with the rewards it was stored with. Files of
episodes the replay ring has completely overwritten are deleted once a checkpoint no longer needs
them (:meth:`EpisodeStore.prune`, after each save): the last checkpoint's replay is rebuilt from
the files it lists, and the ring goes on overwriting episodes between two saves. The folder holds
the replay and at most one save interval's episodes more.
"""

from __future__ import annotations

import collections
import os
from pathlib import Path

import numpy as np

from rot.data.episode import Episode
from rot.errors import MissingFileError

FIELDS = ("features", "actions", "env_rewards", "successes", "rewards")


class EpisodeStore:
    """Writes, reads and prunes the episode files of one run.

    Args:
        root: the folder (``<run_dir>/episodes``).
        capacity: the replay's slot count (an episode of T steps takes T+1 slots).
    """

    def __init__(self, root: str | Path, capacity: int) -> None:
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.capacity = int(capacity)
        self.kept: collections.deque[tuple[int, int, int]] = collections.deque()  # idx, head, slots
        self._slots = 0  # total slots of the kept episodes
        self._overwritten: list[int] = []  # out of the ring, files kept for the last checkpoint

    def path(self, index: int) -> Path:
        return self.root / f"{index:07d}.npz"

    def add(self, index: int, episode: Episode, head: int) -> None:
        """Write episode ``index`` (stored at replay slot ``head``); the episodes it overwrites
        in the ring are deleted by the next :meth:`prune`."""
        arrays = {k: getattr(episode, k) for k in FIELDS}
        if episode.pixels is not None:
            arrays["pixels"] = episode.pixels
        tmp = self.root / f".{index:07d}.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, self.path(index))
        self.kept.append((index, head, len(episode) + 1))
        self._slots += len(episode) + 1
        # the oldest episode is gone from the ring once the newer ones cover every slot
        while len(self.kept) > 1 and self._slots - self.kept[0][2] >= self.capacity:
            old, _, n = self.kept.popleft()
            self._slots -= n
            self._overwritten.append(old)

    def prune(self) -> None:
        """Delete the files of the episodes the ring has overwritten. Call it once a checkpoint
        that lists only the episodes kept now (:meth:`state_dict`) is saved: the one before it
        may still need them to rebuild its replay."""
        for index in self._overwritten:
            self.path(index).unlink(missing_ok=True)
        self._overwritten.clear()

    def load(self, index: int) -> Episode:
        path = self.path(index)
        if not path.is_file():
            raise MissingFileError(
                f"{path}: an episode file the checkpoint lists is missing, so its replay buffer "
                f"cannot be rebuilt; start the run again in a new run dir (runs from before the "
                f"fix of e406cfc deleted the files of overwritten episodes before the next save)"
            )
        with np.load(path, allow_pickle=False) as f:
            missing = [k for k in FIELDS if k not in f.files]
            if missing:
                raise ValueError(f"{path}: not an episode file (missing {missing})")
            return Episode(
                features=f["features"],
                pixels=f["pixels"] if "pixels" in f.files else None,
                actions=f["actions"],
                env_rewards=f["env_rewards"],
                successes=f["successes"],
                rewards=f["rewards"],
            )

    def state_dict(self) -> dict:
        return {"kept": [list(k) for k in self.kept]}

    def load_state_dict(self, state: dict) -> None:
        self.kept = collections.deque((int(i), int(h), int(n)) for i, h, n in state["kept"])
        self._slots = sum(n for _, _, n in self.kept)
        self._overwritten = []

    def keep_only(self, last_index: int) -> None:
        """Delete the files a resume from the checkpoint loaded (:meth:`load_state_dict`) does
        not read: episodes after ``last_index`` (written after the checkpoint, replayed anew),
        episodes before the first kept one (overwritten, not yet pruned when the run was
        killed), and a write cut off by the kill. A kept episode's file that is missing is
        :meth:`load`'s error."""
        first = self.kept[0][0] if self.kept else last_index + 1
        for p in self.root.glob("*.npz"):
            if p.name[0] != "." and not first <= int(p.stem) <= last_index:
                p.unlink()
        for p in self.root.glob(".*.tmp.npz"):
            p.unlink()
