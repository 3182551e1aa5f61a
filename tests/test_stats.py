"""The ranking statistics (rot/analysis/stats.py, rot/analysis/ranking.py) on synthetic runs with
known answers."""

import csv

import numpy as np
import pytest
import yaml

from rot.analysis import plotting, ranking, stats


def test_handoff_drop_by_hand():
    frames = np.array([0, 5000, 10000, 12500, 15000, 20000])
    values = np.array([0.8, 0.8, 0.8, 0.3, 0.6, 1.0])
    # evals after the first update (frame 12000): 0.3, 0.6, 1.0 -> max(0.8 - v) = 0.5
    assert stats.handoff_drop(frames, values, 12000) == pytest.approx(0.5)
    # a run that never falls below its start has a negative drop
    higher = values + np.array([0, 0, 0, 0.6, 0.3, 0])  # 0.8, 0.8, 0.8, 0.9, 0.9, 1.0
    assert stats.handoff_drop(frames, higher, 12000) == pytest.approx(-0.1)
    # an eval at the first update's frame is before any update: not part of the drop
    assert stats.handoff_drop([0, 12000, 12500], [0.8, 0.0, 0.7], 12000) == pytest.approx(0.1)
    assert np.isnan(stats.handoff_drop(frames[1:], values[1:], 12000))  # no BC start
    assert np.isnan(stats.handoff_drop(frames, values, 30000))  # no eval after the update


def test_iqm_is_the_mean_of_the_middle_half():
    scores = np.arange(20, dtype=float).reshape(5, 4)  # 0..19: middle half 5..14
    assert stats.iqm(scores) == pytest.approx(9.5)
    point, low, high = stats.iqm_with_ci({"a": scores}, reps=500)["a"]
    assert point == pytest.approx(9.5) and low < 9.5 < high
    const = stats.iqm_with_ci({"c": np.full((5, 3), 0.7)}, reps=200)["c"]
    assert const == pytest.approx((0.7, 0.7, 0.7))


def test_probability_of_improvement_known_answers():
    ones, zeros = np.ones((5, 3)), np.zeros((5, 3))
    assert stats.probability_of_improvement(ones, zeros, reps=200) == pytest.approx((1, 1, 1))
    assert stats.probability_of_improvement(ones, ones, reps=200)[0] == pytest.approx(0.5)
    # per task P(X > Y) by hand: x = [1, 2] vs y = [0, 3] -> (1 + 0 + 1 + 0) / 4 = 0.5 (task 1);
    # x = [5, 6] vs y = [4, 4] -> 1 (task 2); averaged over tasks: 0.75
    x = np.array([[1.0, 5.0], [2.0, 6.0]])
    y = np.array([[0.0, 4.0], [3.0, 4.0]])
    assert stats.probability_of_improvement(x, y, reps=200)[0] == pytest.approx(0.75)
    with pytest.raises(ValueError, match="same tasks"):
        stats.probability_of_improvement(np.ones((3, 2)), np.ones((3, 1)))


def test_performance_profile_and_mean_ci():
    scores = {"a": np.array([[0.0, 0.5], [1.0, 1.0]])}
    profile, ci = stats.performance_profile(scores, np.array([-0.1, 0.25, 0.75]), reps=100)
    np.testing.assert_allclose(profile["a"], [1.0, 0.75, 0.5])
    assert ci["a"].shape == (2, 3)
    mean, low, high = stats.mean_ci(np.array([[0.0], [1.0], [0.5], [0.5]]), reps=500)
    assert mean[0] == pytest.approx(0.5) and low[0] < 0.5 < high[0]


def _write_run(root, name, task, seed, values, method="rot", extra=None):
    d = root / name
    (d / ".hydra").mkdir(parents=True)
    cfg = {"task": {"name": task}, "seed": seed, "num_seed_frames": 12000, **(extra or {})}
    (d / ".hydra" / "config.yaml").write_text(yaml.safe_dump(cfg))
    hydra = {"hydra": {"runtime": {"choices": {"method": method}}}}
    (d / ".hydra" / "hydra.yaml").write_text(yaml.safe_dump(hydra))
    frames = [0, 10000, 15000, 20000]
    with open(d / "eval.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["frame", "success_rate", "success_rate_strict"])
        for fr, v in zip(frames, values, strict=True):
            w.writerow([fr, v, v / 2])
    return d


def test_ranking_table_on_synthetic_runs(tmp_path):
    # method "good" keeps its BC start 0.5 and ends at 1.0; "bad" drops to 0.1 and ends at 0.4
    for task in ("t1", "t2"):
        for seed in (1, 2, 3):
            _write_run(tmp_path, f"g_{task}_{seed}", task, seed, [0.5, 0.5, 0.6, 1.0], "good")
            _write_run(tmp_path, f"b_{task}_{seed}", task, seed, [0.5, 0.5, 0.1, 0.4], "bad")
    dirs = plotting.find_runs([tmp_path])
    runs = [plotting.load_run(p) for p in dirs]
    tasks, scores = ranking.score_matrices(runs)
    assert tasks == ["t1", "t2"] and scores["good"].shape == (3, 2)
    drops = ranking.handoff_drops(runs)
    assert drops["good"]["t1"] == pytest.approx([-0.1] * 3)  # never below its start
    assert drops["bad"]["t2"] == pytest.approx([0.4] * 3)
    strict = [plotting.load_run(p, "success_rate_strict") for p in dirs]
    table = ranking.summary_markdown(runs, strict, reference="bad", reps=200)
    # last-3: the evals at 10000, 15000, 20000 (0.5, 0.6, 1.0); final 1.0; strict: half
    assert (
        "| good | 3 x 2 | 0.50 | 0.70 [0.70, 0.70] | 1.00 [1.00, 1.00] | 0.35 [0.35, 0.35] | "
        "-0.10 / -0.10 |"
    ) in table
    assert "1.00 [1.00, 1.00] |" in table.split("| good |")[1].split("\n")[0]  # P(good > bad)
    assert "| bad | 3 x 2 | 0.50 | 0.33 [0.33, 0.33] | 0.40 [0.40, 0.40] |" in table
    curves = ranking.iqm_curves(runs, reps=100)
    frames, iqm, _, _ = curves["bad"]
    np.testing.assert_allclose(iqm, [0.5, 0.5, 0.1, 0.4])
    with pytest.raises(ValueError, match="reference 'none' is not among"):
        ranking.summary_markdown(runs, reference="none", reps=50)
    # a method still running, on t1 only: every method is scored on t1 alone, or, with
    # every_task, it is left out of the tables and named
    _write_run(tmp_path, "n_t1_1", "t1", 1, [0.5, 0.9, 0.9, 0.9], "new")
    more = [plotting.load_run(p) for p in plotting.find_runs([tmp_path])]
    assert ranking.summary_markdown(more, reps=50).startswith("Tasks: t1.")  # the default
    table = ranking.summary_markdown(more, reference="bad", reps=200, every_task=True)
    assert table.startswith("Tasks: t1, t2.") and "| good | 3 x 2 |" in table
    assert "| new |" not in table
    assert table.endswith("Partial, not in the tables (not on every task yet): new (1 runs: t1)")


def test_ranking_with_two_references_task_sets_and_above_start(tmp_path):
    """The matrix's report: a P column per reference, one more table per task set, the runs
    ending above their BC start, and the per-task table with CIs. "good" ends above its start
    on t1 only (t2 starts higher, at 0.8)."""
    for task, start in (("t1", 0.5), ("t2", 0.8)):
        for seed in (1, 2, 3):
            vals = [start, 0.5, 0.6, 1.0] if task == "t1" else [start, 0.5, 0.6, 0.7]
            _write_run(tmp_path, f"g_{task}_{seed}", task, seed, vals, "good")
            _write_run(tmp_path, f"b_{task}_{seed}", task, seed, [start, 0.5, 0.1, 0.4], "bad")
    runs = [plotting.load_run(p) for p in plotting.find_runs([tmp_path])]
    table = ranking.summary_markdown(
        runs, reference=["bad", "good"], reps=200, with_above=True, per_task_ci=True,
        task_sets={"one": ["t1"], "half": ["t2", "t9"]},
    )  # fmt: skip
    lines = table.split("\n")
    head = lines[2]
    assert head.endswith(
        "| handoff drop: median / worst | last-3 above BC start | P(method > bad) [95% CI] | "
        "P(method > good) [95% CI] |"
    )
    assert lines[3] == "|" + "---|" * 9
    good = next(x for x in lines if x.startswith("| good | 3 x 2 |"))
    # last-3 of good: 0.70 on t1 (> 0.5), 0.60 on t2 (< 0.8): 3 of 6 runs above their start
    assert good.endswith("| 3/6 | 1.00 [1.00, 1.00] | - |")
    bad = next(x for x in lines if x.startswith("| bad | 3 x 2 |"))
    assert bad.endswith("| 0/6 | - | 0.00 [0.00, 0.00] |")
    one = table.split("Task set one: 1 of its 1 tasks have runs (t1).")[1]
    assert "| good | 3 x 1 | 0.50 | 0.70 [0.70, 0.70] |" in one.split("Task set half")[0]
    assert "Task set half: 1 of its 2 tasks have runs (t2)." in table
    assert "| task | method | runs (seeds x tasks) |" in table
    # t2's good: drop = 0.8 - 0.6 at frame 15000 (frame 10000 is before the first update)
    assert (
        "| t2 | good | 3 x 1 | 0.80 | 0.60 [0.60, 0.60] | 0.70 [0.70, 0.70] | 0.20 / 0.20 | 0/3 | "
        "1.00 [1.00, 1.00] | - |"
    ) in table
    # the means table (the default) has the column too
    plain = ranking.summary_markdown(runs, reps=50, with_above=True)
    assert "| t1 | good | 3 | 0.50 | 0.70 ± 0.00 | 1.00 ± 0.00 | -0.10 / -0.10 | 3/3 |" in plain


def test_group_by_config_keys(tmp_path):
    for rule in ("first_episode", "null_reference"):
        extra = {"rewarder": {"scale_rule": rule}}
        _write_run(tmp_path, rule, "t1", 1, [0.5, 0.5, 0.5, 0.5], extra=extra)
    runs = [
        plotting.load_run(p, group_by=["rewarder.scale_rule"])
        for p in plotting.find_runs([tmp_path])
    ]
    assert sorted(r.method for r in runs) == ["first_episode", "null_reference"]
    run = plotting.load_run(tmp_path / "first_episode", group_by=["rewarder.nope", "method"])
    assert run.method == "-,rot"  # a key the run's config lacks
    with pytest.raises(KeyError, match="no key 'rewarder.nope'"):
        plotting.config_value(run.config, "rewarder.nope")


def test_config_value_reads_dotted_keys():
    cfg = {"regularizer": {"policy_reg": 0.0, "margin": 0.1}}
    assert plotting.config_value(cfg, "regularizer.margin") == 0.1
    with pytest.raises(KeyError, match="no key 'regularizer.spread'"):
        plotting.config_value(cfg, "regularizer.spread")
    # the agent.bc.* keys of runs saved before cfgs/regularizer are not read any more
    with pytest.raises(KeyError, match="no key 'regularizer.policy_reg'"):
        plotting.config_value({"agent": {"bc": {"policy_reg": 1.0}}}, "regularizer.policy_reg")


def test_bootstrap_tables_are_reproducible_and_leave_numpys_rng_alone():
    # rliable's stratified bootstrap reads numpy's global RNG: without seeding it the CIs moved
    # by 0.01 between two runs of the same plot.py command
    scores = {
        "a": np.random.default_rng(1).random((5, 4)),
        "b": np.random.default_rng(2).random((5, 4)),
    }
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    first = stats.iqm_with_ci(scores, reps=300)
    assert np.array_equal(np.random.get_state()[1], before)  # the caller's stream is untouched
    np.random.random(10)  # whatever the global RNG did in between
    assert stats.iqm_with_ci(scores, reps=300) == first
    p1 = stats.probability_of_improvement(scores["a"], scores["b"], reps=300)
    np.random.random(10)
    assert stats.probability_of_improvement(scores["a"], scores["b"], reps=300) == p1
    # the profile and the curve too: reproducible, and the caller's stream untouched
    taus = np.linspace(0, 1, 5)
    for call in (
        lambda: stats.performance_profile(scores, taus, reps=300),
        lambda: stats.iqm_curve(np.stack([scores["a"], scores["b"]], -1), reps=300),
    ):
        key, pos = np.random.get_state()[1].copy(), np.random.get_state()[2]
        once = call()
        assert np.array_equal(np.random.get_state()[1], key) and np.random.get_state()[2] == pos
        np.random.random(10)
        again = call()
        for x, y in zip(once, again, strict=True):
            for k in x if isinstance(x, dict) else [None]:
                np.testing.assert_array_equal(x[k] if k else x, y[k] if k else y)


def test_paired_comparison_by_hand():
    a = np.array([0.5, 0.2, 0.3, 0.9, 0.4])
    b = np.array([0.1, 0.2, 0.6, 0.5, 0.0])
    c = stats.paired_comparison(a, b, tie=0.005, reps=500)
    # differences 0.4, 0, -0.3, 0.4, 0.4: 3 wins, 1 loss, 1 tie, mean 0.18
    assert (c["wins"], c["losses"], c["ties"], c["pairs"]) == (3, 1, 1, 5)
    assert c["mean_diff"] == pytest.approx(0.18)
    assert c["low"] <= 0.18 <= c["high"]
    from scipy.stats import wilcoxon

    assert c["wilcoxon_p"] == pytest.approx(wilcoxon([0.4, -0.3, 0.4, 0.4]).pvalue)
    with pytest.raises(ValueError, match="same non-empty"):
        stats.paired_comparison(a, b[:3])


def test_tidy_split_makes_two_groups_from_one_run(tmp_path):
    """The EMA arm logs the live actor beside it: --split rot=live_:rot_ema writes the live
    columns as `rot` and the EMA's as `rot_ema`."""
    from rot.analysis.tidy import load_tidy, write_tidy

    suite = {"suite": {"name": "metaworld"}}
    d = _write_run(tmp_path, "hammer_rot_s1", "hammer", 1, [0.5] * 4, "rot", suite)
    with open(d / "eval.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["frame", "success_rate", "live_success_rate"])
        for fr, ema, live in [(0, 0.5, 0.5), (10000, 0.5, 0.5), (15000, 0.7, 0.2), (20000, 0.9, 1)]:
            w.writerow([fr, ema, live])
    out = tmp_path / "evals.csv"
    write_tidy([d], out, split={"rot": ("live_", "rot_ema")})
    runs = {r.method: r for r in load_tidy(out)}
    assert runs["rot"].values.tolist() == [0.5, 0.5, 0.2, 1.0]
    assert runs["rot_ema"].values.tolist() == [0.5, 0.5, 0.7, 0.9]


def test_a_train_run_with_bc_steps_in_its_config_is_not_a_bc_run(tmp_path):
    """A sweep given +bc_steps=N (for its BC checkpoints) writes bc_steps into its train runs'
    configs: they stay train runs (a BC run has no num_train_frames)."""
    extra = {"bc_steps": 20, "num_train_frames": 20000}
    d = _write_run(tmp_path, "hammer_rot_s1", "hammer", 1, [0.5, 0.5, 0.6, 1.0], "rot", extra)
    run = plotting.load_run(d)
    assert run.method == "rot" and len(run.frames) == 4
    bc = _write_run(tmp_path, "bc", "hammer", 1, [0.5, 0.5, 0.6, 1.0], "rot", {"bc_steps": 20})
    assert plotting.load_run(bc).method == "bc"
