"""Method rankings from run directories: the tables of ``scripts/plot.py``.

A run's headline score is its **last-3 score**: the mean of its last 3 regular evals, each at
least 2500 frames before the next one taken (:func:`rot.training.eval_schedule.last_k_score`); one
eval
moves by up to 0.5 within a few updates, so a ranking on the final eval alone is partly noise.
The final eval stays as the second column.

Per method (or ``--group-by`` label): the IQM of the last-3 score and of the final eval over every
task and seed with 95% stratified-bootstrap CIs, the strict success criterion, the BC start, the
handoff drop (median and worst run, dense evals included) and the probability of improvement
(on the last-3 score) over a reference method. Per task: the same as means. The paper's Table 3:
:func:`frames_to_target_markdown`. Statistics: :mod:`rot.analysis.stats`.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from rot.analysis import stats
from rot.analysis.plotting import Run, is_offline
from rot.training.eval_schedule import first_sustained, last_k_score

SCORES = ("last3", "final")
LAST_K, LAST_K_GAP = 3, 2500


def online_runs(runs: list[Run]) -> list[Run]:
    """Runs with online frames (BC's offline runs are levels, not ranked)."""
    return [r for r in runs if not is_offline(r.frames)]


def final_value(run: Run, at_frame: int | None = None) -> float:
    """The run's last eval, or its last eval at or before ``at_frame``."""
    if at_frame is None:
        return float(run.values[-1])
    keep = run.frames <= at_frame
    if not keep.any():
        raise ValueError(f"{run.path}: no eval at or before frame {at_frame}")
    return float(run.values[keep][-1])


def last3_value(run: Run, at_frame: int | None = None) -> float:
    """The run's last-3 score (module docstring) over its regular evals up to ``at_frame``."""
    frames, values = run.regular()
    if at_frame is not None:
        keep = frames <= at_frame
        if not keep.any():
            raise ValueError(f"{run.path}: no eval at or before frame {at_frame}")
        frames, values = frames[keep], values[keep]
    return last_k_score(frames, values, LAST_K, LAST_K_GAP)


def run_score(run: Run, score: str = "last3", at_frame: int | None = None) -> float:
    """``last3`` (the headline) or ``final`` (the last eval)."""
    if score == "last3":
        return last3_value(run, at_frame)
    if score == "final":
        return final_value(run, at_frame)
    raise ValueError(f"unknown score {score!r}; known: {list(SCORES)}")


def score_matrices(
    runs: list[Run], at_frame: int | None = None, score: str = "last3"
) -> tuple[list[str], dict[str, np.ndarray]]:
    """``(tasks, {method: (num_seeds, num_tasks)})`` of scores (:func:`run_score`) on the tasks
    every method has. Where a task has fewer seeds than another, each task keeps its first
    ``min`` seeds (the stratified bootstrap needs a full matrix)."""
    by_method: dict[str, dict[str, list[tuple[int, float]]]] = defaultdict(
        lambda: defaultdict(list)
    )
    for r in online_runs(runs):
        by_method[r.method][r.task].append((r.seed, run_score(r, score, at_frame)))
    if not by_method:
        raise ValueError("no online runs to rank")
    tasks = sorted(set.intersection(*(set(t) for t in by_method.values())))
    if not tasks:
        raise ValueError("the methods share no task: nothing to compare")
    out = {}
    for method, per_task in by_method.items():
        n = min(len(per_task[t]) for t in tasks)
        cols = [[v for _, v in sorted(per_task[t])[:n]] for t in tasks]
        out[method] = np.array(cols, dtype=np.float64).T  # (seeds, tasks)
    return tasks, out


def handoff_drops(runs: list[Run]) -> dict[str, dict[str, list[float]]]:
    """``{method: {task: [drop per run]}}`` (:func:`rot.analysis.stats.handoff_drop`)."""
    out: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in online_runs(runs):
        out[r.method][r.task].append(stats.handoff_drop(r.frames, r.values, r.first_update_frame))
    return out


def bc_starts(runs: list[Run]) -> dict[str, dict[str, list[float]]]:
    """``{method: {task: [frame-0 eval per run]}}``."""
    out: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in online_runs(runs):
        if r.frames[0] == 0:
            out[r.method][r.task].append(float(r.values[0]))
    return out


def _fmt_ci(point: float, low: float, high: float) -> str:
    return f"{point:.2f} [{low:.2f}, {high:.2f}]"


def _flat(per_task: dict[str, list[float]]) -> np.ndarray:
    values = [v for vs in per_task.values() for v in vs]
    return np.array([v for v in values if np.isfinite(v)])


def above_start(runs: list[Run], at_frame: int | None = None) -> dict[str, dict[str, list[bool]]]:
    """``{method: {task: [last-3 score > BC start, per run]}}`` (runs with a frame-0 eval)."""
    out: dict[str, dict[str, list[bool]]] = defaultdict(lambda: defaultdict(list))
    for r in online_runs(runs):
        if r.frames[0] == 0:
            out[r.method][r.task].append(bool(last3_value(r, at_frame) > r.values[0]))
    return out


def _method_rows(
    runs: list[Run],
    strict_runs: list[Run] | None,
    references: list[str],
    at_frame: int | None,
    reps: int,
    with_above: bool,
    prefix: str = "",
) -> tuple[list[str], list[str], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """``(tasks, rows, last-3 scores, final scores)`` of the ranking table on ``runs``: one row
    per method (each starting with ``prefix``), its columns as :func:`summary_header`'s."""
    tasks, scores = score_matrices(runs, at_frame)
    _, finals = score_matrices(runs, at_frame, "final")
    iqms, final_iqms = stats.iqm_with_ci(scores, reps), stats.iqm_with_ci(finals, reps)
    strict = None
    if strict_runs:
        _, strict_scores = score_matrices(strict_runs, at_frame)
        strict = stats.iqm_with_ci(strict_scores, reps)
    drops, starts = handoff_drops(runs), bc_starts(runs)
    above = above_start(runs, at_frame) if with_above else {}
    for reference in references:
        if reference not in scores:
            raise ValueError(f"reference {reference!r} is not among the methods {sorted(scores)}")
    rows = []
    for method in sorted(scores):
        s = scores[method]
        start = _flat(starts[method])
        d = _flat(drops[method])
        row = (
            f"| {prefix}{method} | {s.shape[0]} x {s.shape[1]} | "
            f"{stats.iqm(start[:, None]) if len(start) else float('nan'):.2f} | "
            f"{_fmt_ci(*iqms[method])} | {_fmt_ci(*final_iqms[method])} |"
        )
        if strict is not None:
            row += f" {_fmt_ci(*strict[method])} |" if method in strict else " - |"
        row += f" {np.median(d):.2f} / {d.max():.2f} |" if len(d) else " - |"
        if with_above:
            ups = [u for t in tasks for u in above[method][t]]
            row += f" {sum(ups)}/{len(ups)} |" if ups else " - |"
        for reference in references:
            if method == reference:
                row += " - |"
            else:
                p = stats.probability_of_improvement(s, scores[reference], reps)
                row += f" {_fmt_ci(*p)} |"
        rows.append(row)
    return tasks, rows, scores, finals


def summary_header(
    references: list[str], when: str, with_strict: bool, with_above: bool, first: str = ""
) -> list[str]:
    """The ranking table's header and separator lines (``first``: leading columns)."""
    head = (
        f"| {first}method | runs (seeds x tasks) | BC start (IQM) | last-3 IQM [95% CI]{when} | "
        "final IQM [95% CI] |"
    )
    cols = 5 + first.count("|")
    if with_strict:
        head += " strict IQM [95% CI] |"
        cols += 1
    head += " handoff drop: median / worst |"
    cols += 1
    if with_above:
        head += " last-3 above BC start |"
        cols += 1
    for reference in references:
        head += f" P(method > {reference}) [95% CI] |"
        cols += 1
    return [head, "|" + "---|" * cols]


def summary_markdown(
    runs: list[Run],
    strict_runs: list[Run] | None = None,
    reference: str | list[str] | None = None,
    at_frame: int | None = None,
    reps: int = 2000,
    every_task: bool = False,
    task_sets: dict[str, list[str]] | None = None,
    with_above: bool = False,
    per_task_ci: bool = False,
) -> str:
    """The ranking table (one row per method) and the per-task table, as markdown, on the tasks
    every method has.

    Args:
        reference: the method(s) of the probability-of-improvement columns.
        every_task: a method without runs on every task (an arm of a study still running) is
            left out of the tables and named below them, so it does not narrow the others' tasks
            to its own.
        task_sets: ``{name: tasks}``: one more ranking table per set, on its tasks that have runs.
        with_above: a column with the share of runs whose last-3 score ends above its BC start.
        per_task_ci: the per-task table as the ranking table's columns per task (IQMs with CIs
            over seeds, P(improvement)), instead of means and standard deviations.
    """
    references = [reference] if isinstance(reference, str) else list(reference or [])
    partial: dict[str, tuple[int, list[str]]] = {}
    if every_task:
        runs, partial = on_every_task(runs)
    if strict_runs:
        strict_runs = [r for r in strict_runs if r.method not in partial]
    when = "" if at_frame is None else f", evals <= frame {at_frame}"

    def table(sub: list[Run], first: str = "", prefix: str = "") -> tuple:
        sub_strict = None
        if strict_runs:
            names = {r.task for r in sub}
            sub_strict = [r for r in strict_runs if r.task in names]
        tasks, rows, scores, finals = _method_rows(
            sub, sub_strict, references, at_frame, reps, with_above, prefix
        )
        header = summary_header(references, when, bool(sub_strict), with_above, first)
        return tasks, [*header, *rows], scores, finals

    tasks, lines_, scores, finals = table(runs)
    lines = [
        f"Tasks: {', '.join(tasks)}. IQM over every (seed, task) run of its last-3 score (the "
        f"mean of its last {LAST_K} evals >= {LAST_K_GAP} frames apart; P and strict on it) "
        f"and of its final eval; CIs: stratified bootstrap ({reps} resamples); handoff drop: "
        "max over evals after the first update of (BC start - eval).",
        "",
        *lines_,
    ]
    for name, members in (task_sets or {}).items():
        sub = [r for r in runs if r.task in members and r.task in tasks]
        have = sorted({r.task for r in sub})
        lines += ["", f"Task set {name}: {len(have)} of its {len(members)} tasks have runs "
                  f"({', '.join(have) or 'none yet'})."]  # fmt: skip
        if sub:
            lines += ["", *table(sub)[1]]
    lines.append("")
    if per_task_ci:
        for j, task in enumerate(tasks):
            rows = table([r for r in runs if r.task == task], "task | ", f"{task} | ")[1]
            lines += rows if j == 0 else rows[2:]
    else:
        head = "| task | method | seeds | BC start (mean) | last-3 (mean ± std) | "
        head += "final (mean ± std) | handoff drop: median / worst |"
        lines += [head + (" last-3 above BC start |" if with_above else ""),
                  "|---|---|---|---|---|---|---|" + ("---|" if with_above else "")]  # fmt: skip
        drops, starts = handoff_drops(runs), bc_starts(runs)
        above = above_start(runs, at_frame) if with_above else {}
        for j, task in enumerate(tasks):
            for method in sorted(scores):
                col, fin = scores[method][:, j], finals[method][:, j]
                st = np.array(starts[method][task])
                d = np.array([v for v in drops[method][task] if np.isfinite(v)])
                drop = f"{np.median(d):.2f} / {d.max():.2f}" if len(d) else "-"
                bc = f"{st.mean():.2f}" if len(st) else "-"
                line = (
                    f"| {task} | {method} | {len(col)} | {bc} | {col.mean():.2f} ± "
                    f"{col.std():.2f} | {fin.mean():.2f} ± {fin.std():.2f} | {drop} |"
                )
                if with_above:
                    ups = above[method][task]
                    line += f" {sum(ups)}/{len(ups)} |" if ups else " - |"
                lines.append(line)
    if partial:
        lines += ["", "Partial, not in the tables (not on every task yet): " + "; ".join(
            f"{m} ({n} runs: {', '.join(ts)})" for m, (n, ts) in sorted(partial.items())
        )]  # fmt: skip
    return "\n".join(lines)


def on_every_task(runs: list[Run]) -> tuple[list[Run], dict[str, tuple[int, list[str]]]]:
    """The online runs of the methods that have runs on every task any method has, and the
    others as ``{method: (runs, [its tasks])}`` (all of them kept when no method has every
    task)."""
    tasks_of: dict[str, set[str]] = defaultdict(set)
    count: dict[str, int] = defaultdict(int)
    for r in online_runs(runs):
        tasks_of[r.method].add(r.task)
        count[r.method] += 1
    every = set().union(*tasks_of.values()) if tasks_of else set()
    partial = {m: (count[m], sorted(t)) for m, t in tasks_of.items() if t != every}
    if len(partial) == len(tasks_of):
        return runs, {}
    return [r for r in runs if r.method not in partial], partial


def iqm_curves(runs: list[Run], reps: int = 1000) -> dict[str, tuple[np.ndarray, ...]]:
    """``{method: (frames, iqm, low, high)}`` over every task and seed, on the eval frames all of
    a method's runs share (methods whose runs share fewer than 2 frames are left out)."""
    by_method: dict[str, dict[str, list[Run]]] = defaultdict(lambda: defaultdict(list))
    for r in online_runs(runs):
        by_method[r.method][r.task].append(r)
    out: dict[str, tuple[np.ndarray, ...]] = {}
    for method, per_task in by_method.items():
        group = [r for rs in per_task.values() for r in rs]
        frames = sorted(set.intersection(*(set(r.frames.tolist()) for r in group)))
        if len(frames) < 2:
            continue
        n = min(len(rs) for rs in per_task.values())
        stacked = np.stack(
            [
                [[r.values[list(r.frames).index(f)] for f in frames] for r in rs[:n]]
                for rs in per_task.values()
            ],
            axis=1,
        )  # (seeds, tasks, frames)
        out[method] = (np.array(frames), *stats.iqm_curve(stacked, reps))
    return out


def plot_profiles(runs: list[Run], out_png: str, metric: str, reps: int = 2000) -> None:
    """Performance profiles (fraction of runs with final score > tau) with 95% CI bands."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, scores = score_matrices(runs)
    taus = np.linspace(0.0, 1.0, 41) if metric.startswith("success") else None
    if taus is None:
        high = max(float(s.max()) for s in scores.values())
        taus = np.linspace(0.0, high, 41)
    profiles, cis = stats.performance_profile(scores, taus, reps)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for method in sorted(profiles):
        (line,) = ax.plot(taus, profiles[method], label=method)
        ax.fill_between(taus, cis[method][0], cis[method][1], alpha=0.2, color=line.get_color())
    ax.set_xlabel(f"final {metric} tau")
    ax.set_ylabel("fraction of runs with score > tau")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def frames_to_target(run: Run, threshold: float = 0.9, count: int = 3) -> float | None:
    """The run's frames to ``threshold`` by the early stop's rule (``count`` counted evals at or
    above it; :func:`rot.training.eval_schedule.first_sustained`), or None if it never got there."""
    return first_sustained(
        run.frames, run.values, threshold, count, run.dense, run.first_update_frame
    )


def median_frames(hits: list[float | None]) -> float:
    """The median of runs' frames to target (:func:`frames_to_target`), a run that never got
    there counting as infinitely many: inf when half the runs or more did not get there (with an
    even count, the mean of the middle two)."""
    if not hits:
        raise ValueError("no runs: no median frames to target")
    keyed = sorted(h if h is not None else np.inf for h in hits)
    mid = len(keyed) // 2
    return float(keyed[mid] if len(keyed) % 2 else (keyed[mid - 1] + keyed[mid]) / 2)


def best_last3(run: Run) -> float:
    """The best last-3 score over the run's regular evals, each eval after the first update as
    the last of three (the BC policy's evals alone are not a score of the training)."""
    frames, values = run.regular()
    ends = [i for i in range(len(values)) if frames[i] > run.first_update_frame]
    if not ends:
        return float("nan")
    return max(last_k_score(frames[: i + 1], values[: i + 1], LAST_K, LAST_K_GAP) for i in ends)


def frames_to_target_markdown(
    runs: list[Run],
    paper: dict[str, int] | None = None,
    threshold: float = 0.9,
    count: int = 3,
) -> str:
    """The paper's Table 3 from per-run curves: per (task, method), frames to ``threshold``
    (median and range over seeds; a run that never got there counts as ``> its last frame``),
    how many runs got there, the best last-3 score of those that did not, the handoff drop, and
    the paper's figure where ``paper`` gives it."""
    paper = paper or {}
    pct = int(round(100 * threshold))
    lines = [
        f"Frames to {pct}% per run: the first of {count} counted evals >= {threshold:g} "
        "(rot/training/eval_schedule.py; the evals before the first update count once, "
        "a dense eval below it breaks the streak). A run that never got there: '> budget' "
        "(its last eval frame).",
        "",
        f"| task | method | runs | reached | frames to {pct}%: median [min, max] | paper (Table 3) "
        "| best last-3 of the rest | handoff drop: median / worst |",
        "|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str], list[Run]] = defaultdict(list)
    for r in online_runs(runs):
        groups[(r.task, r.method)].append(r)
    for (task, method), group in sorted(groups.items()):
        hits = [frames_to_target(r, threshold, count) for r in group]
        budget = max(int(r.frames[-1]) for r in group)
        median = median_frames(hits)
        med = f"> {budget}" if not np.isfinite(median) else f"{int(median)}"
        got = [h for h in hits if h is not None]
        span = ""
        if got:
            high = f"> {budget}" if len(got) < len(hits) else str(int(max(got)))
            span = f" [{int(min(got))}, {high}]"
        rest = [best_last3(r) for r, h in zip(group, hits, strict=True) if h is None]
        rest_txt = f"{np.mean(rest):.2f} (max {max(rest):.2f})" if rest else "-"
        drops = [stats.handoff_drop(r.frames, r.values, r.first_update_frame) for r in group]
        d = np.array([v for v in drops if np.isfinite(v)])
        drop = f"{np.median(d):.2f} / {d.max():.2f}" if len(d) else "-"
        lines.append(
            f"| {task} | {method} | {len(group)} | {len(got)} / {len(hits)} | "
            f"{med}{span} | {paper.get(task, '-')} | {rest_txt} | {drop} |"
        )
    return "\n".join(lines)
