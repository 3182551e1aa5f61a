"""Issue 27's targets for the chosen default, each measured from the committed results and marked
met, missed, or waiting (its runs not all in).

    python benchmarks/targets.py --arm rot benchmarks/results/matrix/evals.csv \\
        [--table <the default's paper-budget study>/evals.csv] [--make-train <run dir> ...]

The targets (issue 27, "Targets"), as read here:
1. **handoff**: every (task, seed) of the 12-task matrix has a handoff drop (dense evals
   included, :func:`rot.analysis.stats.handoff_drop`) of at most 0.1;
2. **shipped IQM**: the last-3 IQM over the 7 shipped tasks is >= 0.75, and ``rot_paper``'s IQM
   on them lies below its 95% CI (one stratified bootstrap for both);
3. **above start**: on every matrix task, the mean over seeds of the last-3 score is above (a
   tie is not) the mean of the BC starts (frame-0 evals);
4. **paper table**: the median frames to 90% (the early stop's rule) is at or below the paper's
   Table 3 figure on at least 4 of its 5 tasks; where half the runs or more never got there, the
   median is "> budget", a miss;
5. **make train**: no eval of ``make train``'s run below its frame-0 eval, and a final eval
   >= 0.8.

The last-3 scores are read at each run's end, as ``pick_default.py`` reads them (the matrix's
runs end at its 50k frames). The thresholds are compared as the decimals they are (:data:`EPS`).

Targets 1-3 wait for the whole matrix (``--runs`` runs of the arm and of ``rot_paper`` on the
same pairs, each at ``--frames``), as ``pick_default.py`` does, and show only the counts until
then; 4 waits for ``--table-seeds`` runs per task; 5 for ``--make-train`` runs that finished.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from paper_table import PAPER_TABLE3
from pick_default import incomplete

SHIPPED = ("drawer_close", "hammer", "door_open", "bin_picking", "door_unlock", "drawer_open",
           "button_press_topdown")  # fmt: skip
DROP_MAX, IQM_MIN, TABLE_MIN, MAKE_TRAIN_FINAL = 0.1, 0.75, 4, 0.8
EPS = 1e-9
"""Below what the targets read (an eval is a share of 50 episodes), above float rounding: a drop
of exactly 0.1 (0.62 - 0.52) meets target 1, and a last-3 mean equal to the mean start, summed in
another order, is not above it."""


def handoff(runs, arm: str) -> tuple[bool, str]:
    """Target 1: ``(met, what was measured)``."""
    from rot.analysis import stats

    drops = {(r.task, r.seed): stats.handoff_drop(r.frames, r.values, r.first_update_frame)
             for r in runs if r.method == arm}  # fmt: skip
    over = sorted((d, k) for k, d in drops.items() if not d <= DROP_MAX + EPS)  # NaN: over
    (task, seed), worst = max(drops.items(), key=lambda kd: np.inf if np.isnan(kd[1]) else kd[1])
    return not over, (
        f"{len(over)} of {len(drops)} runs drop more than {DROP_MAX:g}; worst {worst:.2f} "
        f"({task} seed {seed})"
    )


def shipped_iqm(runs, arm: str, reference: str = "rot_paper", reps: int = 2000):
    """Target 2: ``(met, what was measured)``."""
    from rot.analysis import ranking, stats

    picked = [r for r in runs if r.task in SHIPPED and r.method in (arm, reference)]
    _, last3 = ranking.score_matrices(picked)
    iqm = stats.iqm_with_ci({arm: last3[arm], reference: last3[reference]}, reps)
    (point, low, high), ref = iqm[arm], iqm[reference][0]
    text = f"IQM {point:.2f} [{low:.2f}, {high:.2f}] over {last3[arm].size} runs; {reference}"
    return point >= IQM_MIN - EPS and ref < low - EPS, f"{text} {ref:.2f}"


def above_start(runs, arm: str) -> tuple[bool, str]:
    """Target 3: ``(met, what was measured)``."""
    from rot.analysis import ranking

    tasks, last3 = ranking.score_matrices([r for r in runs if r.method == arm])
    ends, starts = last3[arm].mean(0), ranking.bc_starts(runs)[arm]  # (tasks,), {task: [start]}
    below = [
        f"{t} ({end:.2f} <= {np.mean(starts[t]):.2f})"
        for t, end in zip(tasks, ends, strict=True)
        if not end > np.mean(starts[t]) + EPS
    ]
    text = f"{len(tasks) - len(below)} of {len(tasks)} tasks above"
    return not below, text + (f"; not: {', '.join(below)}" if below else "")


def paper_table(runs, arm: str) -> tuple[bool, str]:
    """Target 4: ``(met, what was measured)``."""
    from rot.analysis import ranking

    parts, hits = [], 0
    for task, paper in PAPER_TABLE3.items():
        group = [r for r in runs if r.method == arm and r.task == task]
        median = ranking.median_frames([ranking.frames_to_target(r) for r in group])
        hits += median <= paper
        parts.append(f"{task} {'> budget' if np.isinf(median) else int(median)} (paper {paper})")
    return hits >= TABLE_MIN, f"{hits} of {len(PAPER_TABLE3)} at or below the paper: " + ", ".join(
        parts
    )


def make_train(runs) -> tuple[bool, str] | str:
    """Target 5: ``(met, what was measured)`` over the given ``make train`` runs, or why it waits:
    a run without its frame-0 eval and one after it, or one that has not finished as a study's run
    must (:func:`rot.launch.study.finished`: its ``num_train_frames`` and its final eval)."""
    from rot.launch.study import finished

    parts, met = [], True
    for r in runs:
        budget = r.config.get("num_train_frames", 0)
        if len(r.values) < 2 or r.frames[0] != 0:
            return f"{r.path}: no frame-0 eval and one after it"
        if not finished(Path(r.path)):
            last = "without its final eval" if r.frames[-1] >= budget else f"of {budget}"
            return f"{r.path}: unfinished (evals up to frame {int(r.frames[-1])} {last})"
        start, lowest, final = r.values[0], r.values[1:].min(), r.values[-1]
        ok = r.frames[0] == 0 and lowest >= start - EPS and final >= MAKE_TRAIN_FINAL - EPS
        met &= bool(ok)
        parts.append(f"seed {r.seed}: start {start:.2f}, lowest {lowest:.2f}, final {final:.2f}")
    return met, "; ".join(parts)


def _row(name: str, result: tuple[bool, str] | str) -> str:
    if isinstance(result, str):
        return f"| {name} | {result} | waiting |"
    met, text = result
    return f"| {name} | {text} | {'met' if met else 'missed'} |"


def main(argv: list[str] | None = None) -> None:
    from rot.analysis import tidy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("matrix", help="the matrix's tidy evals.csv")
    parser.add_argument("--arm", default="rot", help="the default's arm in the matrix")
    parser.add_argument("--reference", default="rot_paper")
    parser.add_argument("--runs", type=int, default=60, help="runs per arm when complete")
    parser.add_argument("--frames", type=int, default=50000, help="the frames a run must reach")
    parser.add_argument("--table", help="the default's paper-budget study: its tidy evals.csv")
    parser.add_argument("--table-arm", help="the default's arm there (default: --arm)")
    parser.add_argument("--table-seeds", type=int, default=3, help="runs per task when complete")
    parser.add_argument("--make-train", nargs="*", default=[], help="make train's run dirs")
    parser.add_argument("--reps", type=int, default=2000)
    args = parser.parse_args(argv)
    runs = [r for r in tidy.load_runs([args.matrix]) if r.method in (args.arm, args.reference)]
    short = incomplete(runs, [args.arm, args.reference], args.runs, args.frames)
    rows = ["| target | measured | verdict |", "|---|---|---|"]
    if short:
        wait = f"the matrix is partial: {', '.join(short)}"
        rows += [_row(n, wait) for n in ("1. handoff", "2. shipped IQM", "3. above start")]
    else:
        rows += [_row("1. handoff", handoff(runs, args.arm)),
                 _row("2. shipped IQM", shipped_iqm(runs, args.arm, args.reference, args.reps)),
                 _row("3. above start", above_start(runs, args.arm))]  # fmt: skip
    table_arm = args.table_arm or args.arm
    table = [r for r in tidy.load_runs([args.table]) if r.method == table_arm] if args.table else []
    counts = {t: sum(r.task == t for r in table) for t in PAPER_TABLE3}
    if not args.table or min(counts.values()) < args.table_seeds:
        have = ", ".join(f"{t} {n} of {args.table_seeds}" for t, n in counts.items())
        rows.append(_row("4. paper table", f"runs: {have}" if args.table else "no --table given"))
    else:
        rows.append(_row("4. paper table", paper_table(table, table_arm)))
    ours = tidy.load_runs(args.make_train) if args.make_train else []
    rows.append(_row("5. make train", make_train(ours) if ours else "no --make-train given"))
    print("\n".join(rows))


if __name__ == "__main__":
    main()
