"""Mistakes in a run's input that the user can fix: the scripts print them as one line.

Each also derives from the builtin error it refines, so ``except ValueError`` (or
``FileNotFoundError``) keeps working for code that caught the builtin before.
"""

from __future__ import annotations


class UserError(Exception):
    """Base of the errors a script reports as ``error: <message>`` and exit status 1."""


class ConfigError(UserError, ValueError):
    """A config value out of its range, an unknown choice, or keys that do not fit together."""


class MissingFileError(UserError, FileNotFoundError):
    """A file the run needs (a checkpoint, a run to resume) is not there; says how to make it."""


class CheckpointError(UserError, ValueError):
    """A checkpoint that cannot be read, or was made for another task, obs type or network."""


class RunDirError(UserError, FileExistsError):
    """A run directory already used by another run (a run is never appended to another)."""
