"""Learning curves and the paper's "frames to 90% of expert" table, from run directories.

Reads only each run's ``eval.csv`` and its saved config (``.hydra/config.yaml`` or ``config.yaml``,
plus ``.hydra/hydra.yaml`` for the ``method`` choice), so it works on runs from any machine.
"""

from __future__ import annotations

import csv
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

# The paper's legend colours (RGB / 255) for expert, BC, OT, DAC and ROT; fixed distinct ones for
# the ablations and baselines; any other method gets matplotlib's cycle.
COLOURS = {
    "expert": (128, 128, 128),
    "bc": (52, 138, 189),
    "ot": (122, 104, 166),
    "dac": (166, 6, 40),
    "rot": (70, 120, 33),
    "rdac": (255, 127, 14),
    "bc_ot": (23, 190, 207),
    "ot_bc_reg": (227, 119, 194),
    "fixed_weight": (140, 86, 75),
    "fixed_schedule": (188, 189, 34),
    "drqv2": (0, 0, 0),
    "demo_drqv2": (127, 127, 127),
}
# Legend names as in the paper's figures.
LABELS = {
    "bc": "BC",
    "ot": "OT",
    "dac": "DAC",
    "rot": "ROT",
    "rdac": "RDAC",
    "bc_ot": "BC+OT",
    "ot_bc_reg": "OT+BC Reg.",
    "fixed_weight": "Fixed weight",
    "fixed_schedule": "Fixed schedule",
    "drqv2": "DrQ-v2",
    "demo_drqv2": "Demo-DrQ-v2",
}


@dataclass
class Run:
    """One run: its method, task, seed and eval curve (``frames`` ``(K,)``, ``values`` ``(K,)``;
    ``dense`` ``(K,)`` bool: which evals are dense handoff evals,
    ``rot/training/eval_schedule.py``)."""

    path: Path
    method: str
    task: str
    seed: int
    frames: np.ndarray
    values: np.ndarray
    config: dict
    dense: np.ndarray = field(default=None)  # type: ignore[arg-type]  # None: all regular

    def __post_init__(self) -> None:
        if self.dense is None:  # runs made before the dense evals: every eval is regular
            self.dense = np.zeros(len(self.frames), dtype=bool)

    def regular(self) -> tuple[np.ndarray, np.ndarray]:
        """``(frames, values)`` of the regular evals (the dense ones left out)."""
        keep = ~self.dense
        return self.frames[keep], self.values[keep]

    @property
    def first_update_frame(self) -> int:
        """The frame of the first actor update (evals after it count for the handoff)."""
        return int(self.config.get("num_seed_frames", 0))


def find_runs(paths: Sequence[str | Path]) -> list[Path]:
    """Run directories (those holding an ``eval.csv``) under each path, sorted."""
    found = set()
    for p in map(Path, paths):
        if (p / "eval.csv").is_file():
            found.add(p)
        elif p.is_dir():
            found.update(f.parent for f in p.rglob("eval.csv"))
        else:
            raise FileNotFoundError(f"{p}: neither a run directory nor a folder of runs")
    if not found:
        raise FileNotFoundError(f"no eval.csv under {[str(p) for p in paths]}")
    return sorted(found)


def _config(run_dir: Path) -> tuple[dict, str | None]:
    for name in (".hydra/config.yaml", "config.yaml"):
        if (run_dir / name).is_file():
            with open(run_dir / name) as f:
                cfg = yaml.safe_load(f)
            break
    else:
        raise FileNotFoundError(f"{run_dir}: no .hydra/config.yaml or config.yaml")
    method = None
    hydra_file = run_dir / ".hydra" / "hydra.yaml"
    if hydra_file.is_file():
        with open(hydra_file) as f:
            choices = yaml.safe_load(f)["hydra"]["runtime"]["choices"]
        method = choices.get("method")
    return cfg, method


def config_value(cfg: dict, key: str):
    """``cfg`` at a dotted ``key`` (``rewarder.scale_rule``); KeyError naming the key if absent."""
    node = cfg
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(f"config has no key {key!r}")
        node = node[part]
    return node


def run_label(cfg: dict, method: str, group_by: list[str] | None) -> str:
    """The group a run is averaged in: its method, or the values of the ``group_by`` keys
    joined by ``,`` (the pseudo-key ``method`` is the method preset; a key a run's config does
    not have, e.g. one added after it ran, reads ``-``)."""
    if not group_by:
        return method

    def value(key: str) -> str:
        if key == "method":
            return method
        try:
            return str(config_value(cfg, key))
        except KeyError:
            return "-"

    return ",".join(value(k) for k in group_by)


def load_run(
    run_dir: str | Path, metric: str = "success_rate", group_by: list[str] | None = None
) -> Run:
    """Read one run. A ``pretrain_bc.py`` run is method ``bc``: its last eval, at frame 0 (no
    online frames). A run without a recorded ``method`` choice (older runs) counts as ``rot``.
    With ``group_by`` (dotted config keys) the run's ``method`` is the label of
    :func:`run_label`; BC runs stay ``bc``."""
    run_dir = Path(run_dir)
    cfg, method = _config(run_dir)
    method = method or "rot"
    # a pretrain_bc run has bc_steps and no num_train_frames (a train run of a sweep given
    # +bc_steps=N for its BC checkpoints has both)
    is_bc = "bc_steps" in cfg and "num_train_frames" not in cfg
    if group_by and not is_bc:
        method = run_label(cfg, method, group_by)
    with open(run_dir / "eval.csv") as f:
        rows = list(csv.DictReader(f))
    if not rows or metric not in rows[0]:
        raise ValueError(f"{run_dir / 'eval.csv'}: no {metric!r} column")
    if is_bc:  # pretrain_bc: evals after more and more BC steps, all at frame 0
        method, rows = "bc", rows[-1:]
    frames = np.array([int(r["frame"]) for r in rows])
    values = np.array([float(r[metric]) for r in rows])
    dense = np.array([float(r.get("dense") or 0.0) == 1.0 for r in rows], dtype=bool)
    return Run(run_dir, method, cfg["task"]["name"], int(cfg["seed"]), frames, values, cfg, dense)


def is_offline(frames: np.ndarray) -> bool:
    """A curve with no online frames (BC): drawn as a level, left out of the speedup ranking."""
    return len(frames) == 1 and int(frames[0]) == 0


def _group(runs: list[Run]) -> dict[tuple[str, str], list[Run]]:
    groups: dict[tuple[str, str], list[Run]] = defaultdict(list)
    for r in runs:
        groups[(r.task, r.method)].append(r)
    return groups


def _stacked(group: list[Run]) -> tuple[np.ndarray, np.ndarray]:
    """``(frames (F,), values (seeds, F))`` on the eval frames all runs of ``group`` share."""
    common = sorted(set.intersection(*(set(r.frames.tolist()) for r in group)))
    stacked = np.stack([[r.values[list(r.frames).index(f)] for f in common] for r in group])
    return np.array(common), stacked


def aggregate(runs: list[Run]) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``{(task, method): (frames, mean, std)}`` over seeds, on the eval frames all seeds share."""
    out = {}
    for key, group in _group(runs).items():
        frames, stacked = _stacked(group)  # (seeds, frames)
        out[key] = (frames, stacked.mean(0), stacked.std(0))
    return out


def aggregate_ci(
    runs: list[Run], reps: int = 2000
) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """``{(task, method): (frames, mean, CI low, CI high)}``: the seed mean and its 95%
    bootstrap CI at every shared eval frame."""
    from rot.analysis.stats import mean_ci

    out = {}
    for key, group in _group(runs).items():
        frames, stacked = _stacked(group)
        mean, low, high = mean_ci(stacked, reps)
        out[key] = (frames, mean, low, high)
    return out


def frames_to_fraction(frames: np.ndarray, mean: np.ndarray, target: float) -> int | None:
    """The first eval frame whose seed-mean reaches ``target``; None if none does."""
    hit = np.nonzero(mean >= target)[0]
    return int(frames[hit[0]]) if len(hit) else None


def fraction_target(expert: float, fraction: float) -> float | None:
    """``fraction`` x the expert's score, the milestone of the frames-to-fraction columns; None
    where that score is <= 0 (a return that is a cost, Reacher's: a fraction of it would be a
    score above the expert's), and those columns say ``n/a``."""
    return fraction * expert if expert > 0 else None


def speedup_table(
    curves: dict, expert: dict[str, float], fraction: float = 0.9, ours: str = "rot"
) -> list[dict]:
    """The paper's Table 3: per task, frames for ``ours`` to reach ``fraction`` x expert, the best
    other method, and the speedup (other's frames / ours; ``>`` when one never got there)."""
    rows = []
    for task in sorted({t for t, _ in curves}):
        target = fraction_target(expert[task], fraction)
        if target is None:
            continue
        reach, last = {}, {}
        for (t, m), (frames, mean, _) in curves.items():
            if t == task:
                reach[m] = frames_to_fraction(frames, mean, target)
                last[m] = int(frames[-1])
        if ours not in reach:
            continue
        offline = {
            m for (t, m), (frames, _, _) in curves.items() if t == task and is_offline(frames)
        }
        others = {m: f for m, f in reach.items() if m != ours and m not in offline}
        reached = {m: f for m, f in others.items() if f is not None}
        second = min(reached, key=lambda m: reached[m]) if reached else None
        if second is None and others:
            second = max(others, key=lambda m: last[m])
        rows.append(
            {
                "task": task,
                "method": ours,
                "frames": _fmt(reach[ours], last[ours]),
                "second": second,
                "second_frames": _fmt(reach.get(second), last.get(second)) if second else "-",
                "speedup": _speedup(reach[ours], reach.get(second), last.get(second), last[ours]),
            }
        )
    return rows


def _fmt(frames: int | None, last: int | None) -> str:
    return str(frames) if frames is not None else f">{last}"


def _speedup(ours: int | None, other: int | None, other_last, ours_last) -> str:
    if ours is None or other_last is None:
        return "-"
    if other is None:
        return f">{other_last / max(ours, 1):.2f}"
    return f"{other / max(ours, 1):.2f}"


def table_markdown(rows: list[dict], fraction: float = 0.9) -> str:
    pct = int(round(100 * fraction))
    lines = [
        f"| task | method | frames to {pct}% of expert | 2nd best | its frames | speedup |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['task']} | {r['method']} | {r['frames']} | {r['second'] or '-'} | "
            f"{r['second_frames']} | {r['speedup']} |"
        )
    return "\n".join(lines)


def method_summary(
    curves: dict, expert: dict[str, float], fraction: float = 0.9, seeds: dict | None = None
) -> str:
    """Markdown table of every (task, method): frames for the seed-mean to reach ``fraction`` x
    expert, the first and last eval (mean +- std over seeds) and the best seed-mean eval."""
    pct = int(round(100 * fraction))
    lines = [
        f"| task | method | seeds | frames to {pct}% | first eval | last eval (frame) | best |",
        "|---|---|---|---|---|---|---|",
    ]
    for (task, method), (frames, mean, std) in sorted(curves.items()):
        target = fraction_target(expert[task], fraction)
        if target is None:
            when = "n/a"
        elif is_offline(frames):
            when = "offline"
        else:
            when = _fmt(frames_to_fraction(frames, mean, target), int(frames[-1]))
        n = (seeds or {}).get((task, method), "")
        lines.append(
            f"| {task} | {LABELS.get(method, method)} | {n} | {when} | "
            f"{mean[0]:.2f} ± {std[0]:.2f} | {mean[-1]:.2f} ± {std[-1]:.2f} ({frames[-1]}) | "
            f"{mean.max():.2f} |"
        )
    return "\n".join(lines)


def plot_curves(
    curves: dict,
    expert: dict[str, float],
    out_png: str | Path,
    metric: str,
    iqm_curves: dict | None = None,
) -> None:
    """One panel per task: the seed mean per method with its band (``curves`` values
    ``(frames, mean, low, high)``: a 95% bootstrap CI from :func:`aggregate_ci`), expert as a
    dashed line; ``iqm_curves`` ``{method: (frames, iqm, low, high)}`` adds a last panel, the
    IQM over every task and seed with its 95% stratified-bootstrap CI."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = sorted({t for t, _ in curves})
    panels = tasks + (["IQM over tasks"] if iqm_curves else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.2), squeeze=False)
    n_methods = len({m for _, m in curves})
    alpha = 0.2 if n_methods <= 4 else 0.08  # many overlapping bands: keep the means readable
    for ax, task in zip(axes[0], panels, strict=True):
        items = (
            sorted(((task, m), v) for m, v in (iqm_curves or {}).items())
            if task not in tasks
            else sorted(kv for kv in curves.items() if kv[0][0] == task)
        )
        for (_, method), (frames, mean, low, high) in items:
            colour = np.array(COLOURS[method]) / 255 if method in COLOURS else None
            label = LABELS.get(method, method)
            if is_offline(frames):  # BC: its level, with its band, across the panel
                line = ax.axhline(mean[0], label=label, color=colour)
                ax.axhspan(low[0], high[0], alpha=alpha, color=line.get_color())
                continue
            (line,) = ax.plot(frames, mean, label=label, color=colour)
            ax.fill_between(frames, low, high, alpha=alpha, color=line.get_color())
        if task in tasks:
            grey = np.array(COLOURS["expert"]) / 255
            ax.axhline(expert[task], ls="--", color=grey, label="Expert")
        ax.set_title(task)
        ax.set_xlabel("frames")
        ax.set_ylabel(metric)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def expert_performance(run: Run, metric: str) -> float:
    """The demos' own score on ``metric``: success at any step, or the mean env return."""
    from omegaconf import OmegaConf

    from rot.data.demos import load_demos
    from rot.paths import demo_file

    demos = load_demos(demo_file(OmegaConf.create(run.config)))
    if metric.startswith("success_rate"):
        return demos.success_rate(bool(run.config.get("suite", {}).get("success_at_end", False)))
    if metric == "episode_reward":
        return float(demos.rewards.sum(axis=1).mean())
    raise ValueError(f"no expert value for metric {metric!r}: use success_rate or episode_reward")
