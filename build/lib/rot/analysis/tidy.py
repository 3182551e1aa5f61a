"""Committed results as one tidy CSV per study: a row per (group, task, seed, eval frame).

Run directories hold logs, configs and checkpoints of one machine; a study's claim needs only
its eval curves. :func:`write_tidy` keeps those, in long format (DrQ-v2 publishes its curves the
same way), and :func:`load_tidy` reads them back as :class:`~rot.analysis.plotting.Run` objects, so
``scripts/plot.py`` draws the curves and prints the tables from the CSV exactly as from the runs.

Columns: ``group`` (the method, or the ``--group-by`` label), ``method`` (the preset), ``suite``,
``task``, ``seed``, ``first_update_frame`` (the handoff metric's clock), ``frame``, ``dense``
(1 for a dense handoff eval; only in studies that have them), then every metric of
:data:`METRICS` the runs logged. A BC run is group ``bc`` with one row at frame 0.
"""

from __future__ import annotations

import csv
import os
import re
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from rot.analysis.plotting import Run, find_runs, load_run

METRICS = ("success_rate", "success_rate_strict", "episode_reward")
KEYS = ("group", "method", "suite", "task", "seed", "first_update_frame", "frame")


def dirname_group(run_dir: Path, run: Run) -> str:
    """A run's group from its directory name: ``<task>_<group>_s<seed>`` (the sweep scripts'
    ``hydra.sweep.subdir``) gives ``<group>``; a BC run stays ``bc``."""
    if run.method == "bc":
        return "bc"
    name = re.sub(r"_s\d+$", "", run_dir.name)
    name = re.sub(r"^\d+_", "", name)  # a Hydra job number
    if name.startswith(run.task + "_"):
        name = name[len(run.task) + 1 :]
    return name.removesuffix("_" + run.task) or run.method


def write_tidy(
    paths: Sequence[str | Path],
    out: str | Path,
    group_by: list[str] | None = None,
    label: Callable[[Path, Run], str] | None = None,
    rename: dict[str, str] | None = None,
    keep: str | Path | None = None,
    split: dict[str, tuple[str, str]] | None = None,
) -> int:
    """Every run under ``paths`` into ``out``: groups as ``plot.py --group-by`` names them, or
    as ``label(run_dir, run)`` says (e.g. :func:`dirname_group`); ``rename`` maps group and
    method names (``{"rot": "rot_paper"}`` for runs made before the default changed).
    ``keep``: an earlier tidy CSV of the study whose runs (group, suite, task, seed) are kept
    where ``paths`` no longer hold them (run directories lost between sessions); a run in both
    is taken from its directory. ``split``: ``{group: (prefix, other group)}``: that group's runs
    also evaluated a second policy (``eval/<prefix>*``: the live actor beside the EMA one, the
    actor alone beside IBRL's hybrid); the second policy's columns become ``group`` and the
    logged headline becomes ``other group`` (two groups from one run: the same training).

    Returns the number of runs the file holds, one per (group, suite, task, seed)."""
    rename = rename or {}
    dirs = find_runs(paths)
    rows: list[dict] = []
    metrics: list[str] = []
    for d in dirs:
        per_metric = {}
        for m in METRICS:
            try:
                per_metric[m] = load_run(d, m, group_by)
            except ValueError:  # not logged by this run
                continue
        first = next(iter(per_metric.values()))
        # the method preset, not the group label (a second read only when they differ)
        plain = load_run(d, next(iter(per_metric))) if group_by else first
        metrics += [m for m in per_metric if m not in metrics]
        group = label(d, first) if label else first.method
        group = rename.get(group, group)
        versions = [(group, per_metric)]
        if split and group in split:
            prefix, other = split[group]
            second = {m: load_run(d, prefix + m, group_by) for m in per_metric}
            versions = [(group, second), (other, per_metric)]
        for group, per_metric in versions:
            rows += _rows(first, plain, group, per_metric, rename)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with_dense = any(int(r["dense"]) for r in rows)
    if not with_dense:  # the studies made before the dense evals keep their columns
        rows = [{k: v for k, v in r.items() if k != "dense"} for r in rows]
    columns = [*KEYS, *(["dense"] if with_dense else []), *[m for m in METRICS if m in metrics]]
    if keep is not None:
        with Path(keep).open() as f:
            reader = csv.DictReader(f)
            earlier = list(reader)
        if dirs and reader.fieldnames != columns:
            raise ValueError(f"{keep}: columns {reader.fieldnames}, the runs' are {columns}")
        columns = list(reader.fieldnames or columns)
        new = {_run_key(r) for r in rows}
        earlier = [r for r in earlier if _run_key(r) not in new]
        rows = earlier + rows
    part = out.with_name(out.name + ".part")  # a kill while writing leaves the old file whole
    with part.open("w", newline="") as f:
        writer = csv.DictWriter(f, columns, restval="")
        writer.writeheader()
        writer.writerows(rows)
    os.replace(part, out)
    return len({_run_key(r) for r in rows})


def _rows(first: Run, plain: Run, group: str, per_metric: dict, rename: dict) -> list[dict]:
    """One run's tidy rows under ``group``, a row per eval frame."""
    rows = []
    for k, frame in enumerate(first.frames):
        row = {
            "group": group,
            "method": rename.get(plain.method, plain.method),
            "suite": first.config["suite"]["name"],
            "task": first.task,
            "seed": first.seed,
            "first_update_frame": first.first_update_frame,
            "frame": int(frame),
            "dense": int(first.dense[k]),
        }
        row.update({m: repr(float(r.values[k])) for m, r in per_metric.items()})
        rows.append(row)
    return rows


def _run_key(row: dict) -> tuple[str, ...]:
    """A tidy row's run: (group, suite, task, seed)."""
    return (str(row["group"]), str(row["suite"]), str(row["task"]), str(row["seed"]))


def load_tidy(path: str | Path, metric: str | None = "success_rate") -> list[Run]:
    """The runs of a tidy CSV, one :class:`~rot.analysis.plotting.Run` per (group, suite, task,
    seed).

    ``metric=None``: the first of :data:`METRICS` the file holds (for the runs, not a curve).
    """
    path = Path(path)
    with path.open() as f:
        rows = list(csv.DictReader(f))
    if metric is None:
        metric = next((m for m in METRICS if rows and m in rows[0]), METRICS[0])
    if not rows or metric not in rows[0]:
        raise ValueError(f"{path}: no {metric!r} column")
    by_run: dict[tuple[str, ...], list[dict]] = defaultdict(list)
    for row in rows:
        by_run[_run_key(row)].append(row)
    runs = []
    for (group, suite, task, seed_str), rs in by_run.items():
        seed = int(seed_str)
        rs.sort(key=lambda r: int(r["frame"]))
        config = {
            "suite": {"name": suite, "success_at_end": _success_at_end(suite)},
            "task": {"name": task},
            "seed": seed,
            "demo_dir": "expert_demos",
            "num_seed_frames": int(rs[0]["first_update_frame"]),
            "method": rs[0]["method"],
        }
        frames = np.array([int(r["frame"]) for r in rs])
        values = np.array([float(r[metric]) for r in rs])
        dense = np.array([r.get("dense") == "1" for r in rs], dtype=bool)
        runs.append(Run(path, group, task, seed, frames, values, config, dense))
    return runs


def _success_at_end(suite: str) -> bool:
    """The suite's success criterion (``cfgs/suite/<suite>.yaml``), for the expert's level."""
    import yaml

    from rot.paths import REPO_ROOT

    with open(REPO_ROOT / "cfgs" / "suite" / f"{suite}.yaml") as f:
        return bool(yaml.safe_load(f).get("success_at_end", False))


def load_runs(
    paths: list[str | Path], metric: str = "success_rate", group_by: list[str] | None = None
) -> list[Run]:
    """Runs from run directories (or folders of them) and tidy CSVs alike."""
    csvs = [Path(p) for p in paths if str(p).endswith(".csv")]
    dirs = [p for p in paths if not str(p).endswith(".csv")]
    if csvs and group_by:
        raise ValueError("--group-by applies to run directories; a tidy CSV has its groups")
    runs = [r for c in csvs for r in load_tidy(c, metric)]
    if dirs:
        runs += [load_run(d, metric, group_by) for d in find_runs(dirs)]
    return runs
