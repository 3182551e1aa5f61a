"""The eval schedule (dense handoff evals), the early stop's rule and the last-3 score, on
synthetic curves with known answers; the paper-table markdown and the tidy round trip of the
dense flag."""

from pathlib import Path

import numpy as np
import pytest

from rot.analysis import ranking
from rot.analysis.plotting import Run
from rot.errors import ConfigError
from rot.training.eval_schedule import EarlyStop, EvalSchedule, first_sustained, last_k_score


def test_schedule_regular_and_dense_frames():
    s = EvalSchedule(every_frames=5000, dense_start=12000, dense_every=1000, dense_frames=8000)
    assert s.frames_until(30000) == [
        0, 5000, 10000, 13000, 14000, 15000, 16000, 17000, 18000, 19000, 20000, 25000, 30000,
    ]  # fmt: skip
    assert [f for f in s.frames_until(30000) if s.is_dense(f)] == [
        13000, 14000, 16000, 17000, 18000, 19000,
    ]  # fmt: skip
    assert EvalSchedule(5000).frames_until(12000) == [0, 5000, 10000]  # no dense evals
    # an eval taken late (the frame moved past it) schedules the next one after the scheduled frame
    assert s.next_after(13000) == 14000 and s.next_after(20000) == 25000
    with pytest.raises(ConfigError, match="eval_every_frames must be an integer >= 1, got 0"):
        EvalSchedule(0)


def test_first_sustained_by_hand():
    frames = [0, 5000, 10000, 13000, 15000, 20000, 25000]
    dense = [0, 0, 0, 1, 0, 0, 0]
    # the BC policy at 1.0 (frames 0-10000 count once), a dense dip at 13000 breaks the streak
    values = [1, 1, 1, 0.5, 1, 1, 1]
    assert first_sustained(frames, values, 0.9, 3, dense, 12000) == 15000
    # no dip: frames 0 (once), 15000, 20000 are the three counted evals -> from frame 0
    values = [1, 1, 1, 0.95, 1, 1, 1]
    assert first_sustained(frames, values, 0.9, 3, dense, 12000) == 0
    # the BC evals alone never make three
    assert first_sustained(frames[:4], values[:4], 0.9, 3, dense[:4], 12000) is None
    # a late streak broken once, then held
    values = [0, 0, 0, 0, 0.9, 0.8, 0.9]
    assert first_sustained(frames, values, 0.9, 3, dense, 12000) is None
    assert first_sustained(frames + [30000], values + [0.95], 0.9, 2, dense + [0], 12000) == 25000
    assert first_sustained(frames, [np.nan] * 7, 0.9, 1, dense, 12000) is None  # NaN: never
    # an eval at the first update's frame (12000) is a BC eval: it counts once with frame 0's
    at = [0, 12000, 15000, 20000]
    assert first_sustained(at, [1, 1, 1, 1], 0.9, 3, None, 12000) == 0
    assert first_sustained(at, [1, 1, 0, 1], 0.9, 3, None, 12000) is None
    assert first_sustained(at[:3], [1, 1, 1], 0.9, 3, None, 12000) is None  # 2 counted, not 3
    assert first_sustained(at[:3], [1, 1, 1], 0.9, 3, None, 11999) == 0  # after it: 3 counted


def test_early_stop_state_round_trip_and_checks():
    stop = EarlyStop("eval/success_rate", 0.9, 2)
    assert not stop.observe(0, {"eval/success_rate": 0.95}, False, True)
    other = EarlyStop("eval/success_rate", 0.9, 2)
    other.load_state_dict(stop.state_dict())
    for s in (stop, other):  # the same decision after a resume
        assert not s.observe(5000, {"eval/success_rate": 1.0}, False, True)  # BC again: no count
        assert s.observe(15000, {"eval/success_rate": 0.9}, False, False)
        assert s.stopped and s.target_frame == 0
    assert not EarlyStop("eval/success_rate", None).observe(0, {}, False, True)  # off
    with pytest.raises(ConfigError, match="not an eval metric"):
        EarlyStop("eval/return", 0.9).observe(0, {"eval/success_rate": 1.0}, False, True)
    with pytest.raises(ConfigError, match="early_stop_evals"):
        EarlyStop("eval/success_rate", 0.9, 0)


def test_last_k_score_skips_evals_too_close_together():
    # the final eval 22 frames after the one at 50000: 50022, 45000, 40000 are the last three
    frames = [0, 40000, 45000, 50000, 50022]
    values = [0.0, 0.2, 0.4, 0.9, 0.3]
    assert last_k_score(frames, values, 3, 2500) == pytest.approx((0.3 + 0.4 + 0.2) / 3)
    assert last_k_score(frames, values, 1, 2500) == 0.3
    assert last_k_score([0], [0.5], 3, 2500) == 0.5  # fewer evals than k
    assert np.isnan(last_k_score([], [], 3, 2500))


def _run(task, method, seed, frames, values, dense=None, seed_frames=12000):
    cfg = {"num_seed_frames": seed_frames, "task": {"name": task}, "seed": seed}
    d = None if dense is None else np.array(dense, bool)
    return Run(Path("."), method, task, seed, np.array(frames), np.array(values, float), cfg, d)


def test_frames_to_target_table_by_hand():
    frames = [0, 5000, 10000, 13000, 15000, 20000, 25000, 30000]
    dense = [0, 0, 0, 1, 0, 0, 0, 0]
    runs = [
        _run("hammer", "rot", 1, frames, [0.2, 0.2, 0.2, 0.0, 0.9, 0.95, 1.0, 1.0], dense),
        _run("hammer", "rot", 2, frames, [0.2, 0.2, 0.2, 0.0, 0.5, 0.9, 0.9, 0.92], dense),
        _run("hammer", "rot", 3, frames, [0.2, 0.2, 0.2, 0.1, 0.3, 0.5, 0.6, 0.4], dense),
    ]
    assert [ranking.frames_to_target(r) for r in runs] == [15000.0, 20000.0, None]
    assert ranking.best_last3(runs[2]) == pytest.approx((0.5 + 0.6 + 0.4) / 3)
    table = ranking.frames_to_target_markdown(runs, {"hammer": 200000})
    row = next(line for line in table.splitlines() if line.startswith("| hammer"))
    # median of (15000, 20000, > 30000) is 20000; range 15000 to > 30000; drops 0.2, 0.2, 0.1
    assert row == (
        "| hammer | rot | 3 | 2 / 3 | 20000 [15000, > 30000] | 200000 | 0.50 (max 0.50) | "
        "0.20 / 0.20 |"
    )


def test_summary_headline_is_the_last3_score():
    frames = [0, 15000, 20000, 25000, 30000]
    a = [_run("t", "a", s, frames, [0.2, 0.2, 0.6, 0.6, 0.6]) for s in (1, 2)]
    b = [_run("t", "b", s, frames, [0.2, 0.2, 0.0, 0.0, 0.9]) for s in (1, 2)]
    _, last3 = ranking.score_matrices(a + b)
    _, final = ranking.score_matrices(a + b, score="final")
    assert last3["a"][0, 0] == pytest.approx(0.6) and last3["b"][0, 0] == pytest.approx(0.3)
    assert final["a"][0, 0] == pytest.approx(0.6) and final["b"][0, 0] == pytest.approx(0.9)
    table = ranking.summary_markdown(a + b, reference="a", reps=50)
    assert "last-3 IQM [95% CI]" in table and "final IQM [95% CI]" in table
    row_b = next(line for line in table.splitlines() if line.startswith("| b | 2 x 1"))
    assert "| 0.30 [0.30, 0.30] | 0.90 [0.90, 0.90] |" in row_b


def test_tidy_keeps_the_dense_flag(tmp_path):
    import csv

    from rot.analysis.tidy import load_tidy

    rows = [
        {"group": "rot", "method": "rot", "suite": "metaworld", "task": "hammer", "seed": "1",
         "first_update_frame": "12000", "frame": str(f), "dense": str(d), "success_rate": str(v)}
        for f, d, v in [(0, 0, 0.2), (13000, 1, 0.0), (15000, 0, 0.5)]
    ]  # fmt: skip
    path = tmp_path / "evals.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (run,) = load_tidy(path)
    assert run.dense.tolist() == [False, True, False]
    assert run.regular()[0].tolist() == [0, 15000]
