"""The benchmark scripts that benchmarks/gpu.sh runs still run (tiny settings, CPU): a GPU session
is 15 minutes and cannot be spent on a script broken by an API change."""

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(script, *args):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
        env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


@pytest.mark.slow  # 17 s at Table 1's sizes; the same script in the fast suite: the next test
def test_update_step_benchmark_runs():
    out = _run("perf/update_step.py", "--obs", "features", "--repeats", "2", "--batch-size", "8")
    row = [line for line in out.splitlines() if line.startswith("| features | malloc default |")]
    assert len(row) == 1 and row[0].count("|") == 9  # ours and the 2022-style update both timed


def test_update_step_times_every_lever():
    out = _run(
        "perf/update_step.py", "--levers", "--obs", "features", "--hidden", "16",
        "--repeats", "3", "--batch-size", "8",
    )  # fmt: skip
    rows = [line for line in out.splitlines() if line.startswith("| features |")]
    assert len(rows) == 9 and "| default (rot) |" in rows[0] and rows[0].endswith("| 1.00x |")


def test_task_draw_is_seeded_and_takes_only_unused_eligible_tasks():
    out = _run("draw_tasks.py", "--seed", "27", "--n", "5")
    lines = dict(line.split(": ", 1) for line in out.splitlines())
    used = set(lines["used by a study"].split(", "))
    eligible = set(lines[next(k for k in lines if k.startswith("eligible"))].split(", "))
    drawn = lines["drawn (seed 27)"].split(", ")
    assert len(set(drawn)) == 5 and set(drawn) <= eligible and not set(drawn) & used
    assert {"drawer_close", "hammer", "door_lock"} <= used and "basketball" not in eligible
    assert out == _run("draw_tasks.py", "--seed", "27", "--n", "5")  # the same draw again


def test_ot_rewarder_benchmark_runs():
    out = _run("perf/ot_rewarder.py", "--repeats", "1", "--only", "features 63x1 shipped")
    row = [line for line in out.splitlines() if line.startswith("| features | 63x1 | shipped |")]
    assert len(row) == 1
    # the plans' minimum mass (ours, 2022's): no mass lost
    assert row[0].rstrip(" |").split("|")[-2:] == [" 1.0000 ", " 1.0000"]


def test_candidate_rule_by_hand():
    """RESULTS 10.3's rule: eligible at worst drop <= 0.1, else filled by drop below the
    baseline's while the last-3 IQM is within 0.05 of it; the two best last-3 IQMs; ties to the
    cheaper arm."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_candidates import pick

    def t(**arms):
        return {a: {"worst_drop": d, "last3": s} for a, (d, s) in arms.items()}

    table = t(rot=(0.5, 0.6), a=(0.05, 0.55), b=(0.1, 0.7), c=(0.3, 0.9), d=(0.0, 0.65))
    assert pick(table, "rot", {}) == ["b", "d"]  # c is better but drops 0.3
    table = t(rot=(0.5, 0.6), a=(0.05, 0.55), b=(0.2, 0.7), c=(0.3, 0.58), d=(0.4, 0.5))
    # one eligible (a); filled by worst drop below 0.5: b (0.7 >= 0.55), then c (0.58 >= 0.55)
    assert pick(table, "rot", {}) == ["b", "a"]
    table = t(rot=(0.5, 0.6), a=(0.6, 0.9), b=(0.45, 0.5))  # b too weak, a drops more than rot
    assert pick(table, "rot", {}) == []
    table = t(rot=(0.5, 0.6), a=(0.0, 0.701), b=(0.0, 0.699), c=(0.0, 0.6))
    assert pick(table, "rot", {"a": 9.0, "b": 3.0}) == ["b", "a"]  # 0.70 = 0.70: cheaper first
    # a tie on the fill's worst drop (0.66 = 0.66) goes to the cheaper arm, not the better one
    table = t(rot=(0.72, 0.61), ln=(0.64, 0.72), ens=(0.66, 0.73), utd=(0.66, 0.59))
    assert pick(table, "rot", {"ens": 3.19, "utd": 1.82}) == ["ln", "utd"]
    assert pick(table, "rot", {"ens": 1.0, "utd": 1.82}) == ["ens", "ln"]


def test_candidate_rule_waits_for_every_arm():
    """A partial pilot CSV (an arm short of its runs, or absent) names no candidate."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_candidates import partial, run_counts

    from rot.analysis.plotting import Run

    def run(arm, task, seed):
        return Run(Path(arm), arm, task, seed, np.zeros(1), np.zeros(1), {})

    runs = [run("a", t, s) for t in ("x", "y") for s in (1, 2)] + [run("b", "x", 1)] * 2
    assert run_counts(runs) == {"a": 4, "b": 1}  # a run is a (task, seed) pair
    table = {"rot": 9, "a": 9, "b": 4}
    assert partial(table, ["rot", "a", "b", "c"], 9) == ["b (4 of 9)", "c (0 of 9)"]
    assert partial(table, ["rot", "a"], 9) == []


def test_tidy_keeps_only_the_complete_groups_when_asked(tmp_path):
    # a study still running commits its complete arms only (levers_pilot's evals.csv)
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "tidy_results", ROOT / "benchmarks" / "tidy_results.py"
    )
    tidy_results = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tidy_results)
    path = tmp_path / "evals.csv"
    rows = ["group,task,seed,frame,success_rate"]
    rows += [f"rot,{t},{s},{f},0.5" for t in ("a", "b") for s in (1, 2) for f in (0, 10)]
    rows += [f"new,a,{s},{f},0.7" for s in (1, 2) for f in (0, 10)]  # 2 of its 4 runs
    path.write_text("\n".join(rows) + "\n")
    assert tidy_results.keep_complete_groups(path, 4) == (4, {"new": 2})
    lines = path.read_text().splitlines()
    assert lines[0] == rows[0] and lines[1:] == rows[1:9]
    assert tidy_results.keep_complete_groups(path, 4) == (4, {})  # nothing more to drop


def test_default_rule_by_hand():
    """RESULTS 10.5's rule: P(c > rot)'s CI above 0.5 and a paired drop at most 0.02 above
    rot's; the best last-3 IQM of those that pass, a tie to the cheaper arm; else rot."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_default import passes, pick

    def row(p_low, drop, last3):
        return {"p_low": p_low, "drop_diff": drop, "last3": last3}

    base = {"rot": {"last3": 0.6}}
    assert passes(row(0.51, 0.02, 0.7)) and not passes(row(0.50, 0.0, 0.7))
    assert not passes(row(0.9, 0.021, 0.9))  # learns more, drops more: fails rule 2
    # the thresholds as the decimals they are, not their float rounding: a mean drop of exactly
    # 0.02 summed from evals passes; a probability of exactly 0.5 does not
    drop = 0.08 - 0.06  # one pair's drop difference (shares of 50 episodes): 0.020000000000000004
    assert drop > 0.02 and passes(row(0.6, drop, 0.7))
    assert not passes(row(0.5 + 1e-15, 0.0, 0.7))
    table = {**base, "ln": row(0.55, 0.0, 0.70), "utd": row(0.6, -0.1, 0.75)}
    assert pick(table, "rot", {}) == "utd"
    # a tie at 2 decimals goes to the cheaper arm, though it is lower and listed second (a plain
    # max, or the first of a tie, would pick utd)
    table = {**base, "utd": row(0.6, -0.1, 0.701), "ln": row(0.55, 0.0, 0.699)}
    assert pick(table, "rot", {"ln": 0.91, "utd": 1.82}) == "ln"  # 0.70 = 0.70: cheaper
    table = {**base, "utd": row(0.6, -0.1, 0.701), "ln": row(0.55, 0.0, 0.694)}
    assert pick(table, "rot", {"ln": 0.91, "utd": 1.82}) == "utd"  # 0.70 > 0.69: no tie
    table = {**base, "ln": row(0.45, 0.0, 0.9), "utd": row(0.6, 0.05, 0.9)}
    assert pick(table, "rot", {}) == "rot"


def test_default_rule_waits_for_paired_complete_arms(tmp_path):
    """The matrix's numbers on synthetic runs: a candidate that ends higher on every pair and
    drops less passes; an arm short of its runs, or on other pairs, decides nothing."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_default import candidate_stats, incomplete, passes

    from rot.analysis.plotting import Run

    frames = np.array([0, 13000, 15000, 20000, 25000, 30000])

    def run(arm, task, seed, values):
        cfg = {"num_seed_frames": 12000}
        return Run(Path(arm), arm, task, seed, frames, np.array(values, float), cfg)

    runs = []
    for task in ("t1", "t2"):
        for seed in (1, 2, 3):
            runs.append(run("rot", task, seed, [0.5, 0.2, 0.4, 0.5, 0.5, 0.6]))
            runs.append(run("good", task, seed, [0.5, 0.45, 0.6, 0.8, 0.8, 0.9]))
    table = candidate_stats(runs, "rot", ["good"], reps=200)
    g = table["good"]
    assert g["p"] == pytest.approx(1.0) and g["p_low"] == pytest.approx(1.0)
    assert g["drop_diff"] == pytest.approx(0.05 - 0.3)  # drops 0.05 and 0.3 per pair
    assert g["last3"] == pytest.approx((0.8 + 0.8 + 0.9) / 3) and passes(g)
    assert incomplete(runs, ["rot", "good"], 6) == []
    assert incomplete(runs, ["rot", "good"], 7) == ["rot (6 of 7)", "good (6 of 7)"]
    moved = runs[:-1] + [run("good", "t3", 1, [0.5] * 6)]
    assert incomplete(moved, ["rot", "good"], 6) == ["rot (6 of 6, unpaired runs)",
                                                     "good (6 of 6, unpaired runs)"]  # fmt: skip
    assert incomplete(runs, ["rot", "good"], 6, frames=30000) == []
    cut = runs[:-1] + [Run(Path("good"), "good", "t2", 3, frames[:4], np.full(4, 0.5), {})]
    assert incomplete(cut, ["rot", "good"], 6, frames=30000) == [
        "rot (6 of 6, unpaired runs)", "good (5 of 6)"
    ]  # fmt: skip  # good's t2 seed 3 stopped at 20000


def test_default_rule_reads_dense_evals_for_the_drop_and_not_for_last3():
    """A dense dip below the regular evals counts in the drop; a high dense eval among the last
    ones does not count in the last-3 score (the 10.5 definitions, by hand)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_default import candidate_stats

    from rot.analysis.plotting import Run

    frames = np.array([0, 13000, 14000, 15000, 20000, 25000, 26000, 30000])
    dense = np.array([0, 1, 1, 0, 0, 0, 1, 0], bool)
    cfg = {"num_seed_frames": 12000}
    runs = []
    for task in ("t1", "t2"):
        for seed in (1, 2):
            base = [0.6, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
            dips = [0.6, 0.6, 0.1, 0.6, 0.6, 0.6, 1.0, 0.6]  # dense 0.1 at 14k, 1.0 at 26k
            runs.append(Run(Path("b"), "rot", task, seed, frames, np.array(base), cfg, dense))
            runs.append(Run(Path("c"), "dip", task, seed, frames, np.array(dips), cfg, dense))
    c = candidate_stats(runs, "rot", ["dip"], reps=100)["dip"]
    assert c["drop_diff"] == pytest.approx((0.6 - 0.1) - (0.6 - 0.5))  # 0.5 - 0.1
    # last-3: the regular evals 30000, 25000, 20000 (2500 frames apart), not the dense 26000
    assert c["last3"] == pytest.approx(0.6)


def test_pick_default_prints_nothing_of_the_rule_until_the_matrix_is_complete(tmp_path, capsys):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from pick_default import main

    head = "group,method,suite,task,seed,first_update_frame,frame,dense,success_rate"
    rows = [head]
    for arm, v in [("rot", 0.5), ("rot_paper", 0.4), ("ln", 0.8), ("utd", 0.3)]:
        for task in ("t1", "t2"):
            for seed in (1, 2, 3):
                end = 0.02 * seed + v
                rows += [f"{arm},rot,metaworld,{task},{seed},12000,{f},0,{x}"
                         for f, x in [(0, 0.6), (15000, v), (20000, end), (25000, end),
                                      (30000, end)]]  # fmt: skip
    path = tmp_path / "evals.csv"
    path.write_text("\n".join(rows[:-5]) + "\n")  # utd's t2 seed 3 missing
    args = [str(path), "--candidates", "ln", "utd", "--cost", "ln=1", "utd=2", "--runs", "6",
            "--frames", "30000", "--reps", "200"]  # fmt: skip
    main(args)
    out = capsys.readouterr().out
    assert out == (
        "partial, nothing decided (nor shown): rot (6 of 6, unpaired runs), ln (6 of 6, unpaired "
        "runs), utd (5 of 6), rot_paper (6 of 6, unpaired runs)\n"
    )  # the table's rows wait too
    path.write_text("\n".join(rows) + "\n")
    main(args)
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "the default by the rule: ln"  # higher on every pair, drops less
    assert [line.split(" | ")[-1] for line in out[2:5]] == ["- |", "pass |", "fail |"]


def _targets_csv(path, arms, tasks, seeds, curve):
    """A tidy CSV: ``curve(arm, task, seed) -> [(frame, dense, value)]`` per run."""
    rows = ["group,method,suite,task,seed,first_update_frame,frame,dense,success_rate"]
    for arm in arms:
        for task in tasks:
            for seed in seeds:
                rows += [f"{arm},rot,metaworld,{task},{seed},12000,{f},{int(d)},{v}"
                         for f, d, v in curve(arm, task, seed)]  # fmt: skip
    path.write_text("\n".join(rows) + "\n")
    return str(path)


def test_targets_by_hand(tmp_path, capsys):
    """Issue 27's targets on synthetic runs whose verdicts are known: the matrix's wait until it
    is complete, then each is met or missed by the numbers, at their edges."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from paper_table import PAPER_TABLE3
    from targets import SHIPPED, main, shipped_iqm

    from rot.analysis import tidy

    tasks = [*SHIPPED, "extra", "tie"]

    def curve(arm, task, seed):
        if arm == "rot_paper":
            return [(0, 0, 0.5), (13000, 1, 0.2), (20000, 0, 0.4), (25000, 0, 0.4), (30000, 0, 0.4)]
        start = 0.62
        dip = start - (0.2 if (task, seed) == ("hammer", 2) else 0.1)  # 0.1: met, exactly
        end = 0.6 if task == "extra" else 0.9  # extra ends below its start: target 3 missed
        if task == "tie":  # mean start (0.3 + 0.6) / 2 = 0.44999999999999996 in floats
            start, dip, end = (0.3, 0.3, 0.45) if seed == 1 else (0.6, 0.55, 0.45)
        return [(0, 0, start), (13000, 1, dip), (20000, 0, end), (25000, 0, end), (30000, 0, end)]

    matrix = _targets_csv(tmp_path / "m.csv", ["rot", "rot_paper"], tasks, [1, 2], curve)
    args = [matrix, "--runs", "18", "--frames", "30000", "--reps", "200"]
    main([*args[:2], "19", *args[3:]])  # one run short of complete
    rows = capsys.readouterr().out.splitlines()
    assert rows[2] == ("| 1. handoff | the matrix is partial: rot (18 of 19), rot_paper (18 of 19) "
                       "| waiting |")  # fmt: skip
    assert rows[5] == "| 4. paper table | no --table given | waiting |"

    def table_curve(arm, task, seed):  # 0.9 reached at 5000 + half the paper's frames
        if task == "door_open" and seed < 3:  # 2 of 4 never: the median is '> budget'
            return [(0, 0, 0.5), (100000, 0, 0.5), (400000, 0, 0.5)]
        at = 5000 + PAPER_TABLE3[task] // 2 + (10000 * (seed - 1) if task == "bin_picking" else 0)
        if task == "hammer":
            at = PAPER_TABLE3[task]  # exactly the paper's figure: at or below it
        return [(0, 0, 0.5), (at, 0, 0.95), (at + 10000, 0, 0.95), (at + 20000, 0, 0.95)]

    table = _targets_csv(tmp_path / "t.csv", ["rot"], list(PAPER_TABLE3), [1, 2, 3, 4], table_curve)
    run = tmp_path / "make_train"
    run.mkdir()
    (run / "eval.csv").write_text("frame,success_rate\n0,0.5\n5000,0.5\n10000,0.8\n")
    (run / "config.yaml").write_text(
        "seed: 1\nnum_seed_frames: 4000\nnum_train_frames: 10000\ntask: {name: drawer_close}\n"
    )
    main([*args, "--table", table, "--table-seeds", "5", "--make-train", str(run)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[5] == ("| 4. paper table | runs: drawer_close 4 of 5, hammer 4 of 5, door_open 4 of"
                       " 5, bin_picking 4 of 5, door_unlock 4 of 5 | waiting |")  # fmt: skip
    main([*args, "--table", table, "--table-seeds", "4", "--make-train", str(run)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[2] == ("| 1. handoff | 2 of 18 runs drop more than 0.1; worst 0.20 (hammer seed 2)"
                       " | missed |")  # fmt: skip
    assert rows[3].startswith("| 2. shipped IQM | IQM 0.90 [0.90, 0.90] over 14 runs; rot_paper "
                              "0.40 |") and rows[3].endswith("| met |")  # fmt: skip
    assert rows[4] == ("| 3. above start | 7 of 9 tasks above; not: extra (0.60 <= 0.62), tie "
                       "(0.45 <= 0.45) | missed |")  # fmt: skip
    assert rows[5] == (
        "| 4. paper table | 4 of 5 at or below the paper: drawer_close 15000 (paper 20000), hammer "
        "200000 (paper 200000), door_open > budget (paper 400000), bin_picking 370000 (paper "
        "700000), door_unlock 505000 (paper 1000000) | met |"
    )  # bin_picking: 4 seeds at 355000-385000, the mean of the middle two
    assert rows[6] == ("| 5. make train | seed 1: start 0.50, lowest 0.50, final 0.80 | met |")
    dipped = tmp_path / "make_train_2"
    shutil.copytree(run, dipped)
    (dipped / "eval.csv").write_text("frame,success_rate\n0,0.5\n5000,0.48\n10000,0.9\n")
    cut = tmp_path / "make_train_3"  # killed at 5000 frames of 10000
    shutil.copytree(run, cut)
    (cut / "eval.csv").write_text("frame,success_rate\n0,0.5\n5000,0.9\n")
    main([*args, "--make-train", str(run), str(dipped)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[6].endswith("seed 1: start 0.50, lowest 0.48, final 0.90 | missed |")
    main([*args, "--make-train", str(run), str(cut)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[6] == (f"| 5. make train | {cut}: unfinished (evals up to frame 5000 of 10000) | "
                       "waiting |")  # fmt: skip
    # at its budget, but killed before the final eval of 50 episodes that ends a run: it waits
    no_final = tmp_path / "make_train_4"
    shutil.copytree(run, no_final)
    (no_final / "eval.csv").write_text(
        "frame,success_rate,episode_length,num_episodes\n"
        "0,0.5,100,50\n5000,0.5,100,10\n10000,0.9,100,10\n"
    )
    with (no_final / "config.yaml").open("a") as f:
        f.write("suite: {action_repeat: 2}\nfinal_eval_episodes: 50\n")
    main([*args, "--make-train", str(run), str(no_final)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[6] == (f"| 5. make train | {no_final}: unfinished (evals up to frame 10000 "
                       "without its final eval) | waiting |")  # fmt: skip
    no_start = tmp_path / "make_train_5"  # its frame-0 eval (the BC start) missing
    shutil.copytree(run, no_start)
    (no_start / "eval.csv").write_text("frame,success_rate\n5000,0.5\n10000,0.9\n")
    main([*args, "--make-train", str(no_start)])
    rows = capsys.readouterr().out.splitlines()
    assert rows[6] == f"| 5. make train | {no_start}: no frame-0 eval and one after it | waiting |"
    # rot_paper's IQM inside the default's CI: target 2 missed, though the IQM is above 0.75
    even = [r for r in tidy.load_runs([matrix]) if r.method == "rot"]
    for r in list(even):
        if r.seed == 1:
            r.values = r.values.copy()
            r.values[2:] = 0.8  # seed 1 ends at 0.8, seed 2 at 0.9
    twin = [dataclasses.replace(r, method="rot_paper") for r in even]
    met, text = shipped_iqm([*even, *twin], "rot", reps=200)
    assert (
        not met and text.startswith("IQM 0.85 [") and text.endswith("over 14 runs; rot_paper 0.85")
    )
