"""What a Hydra multirun will run, read before it starts (for the sweep callbacks of
``rot/launch/sweep.py`` and ``rot/launch/slurm.py``)."""

from __future__ import annotations

from omegaconf import DictConfig


def job_overrides(config: DictConfig) -> list[list[str]]:
    """The override list of every job of the multirun ``config`` (the basic sweeper's grid)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(list(config.hydra.overrides.task))
    batches = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    return [job for batch in batches for job in batch]
