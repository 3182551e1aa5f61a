"""Checkpoints (atomic, weights_only) and CSV logging."""

import csv

import pytest
import torch

from rot.training import checkpoint
from rot.training.logger import CSVLog, Logger, eval_keys, eval_result, summary_line


def test_checkpoint_roundtrip_and_last_link(tmp_path):
    state = {"agent": {"w": torch.ones(3)}, "counters": {"step": 5}}
    checkpoint.save_run_checkpoint(tmp_path, 100, state)
    checkpoint.save_run_checkpoint(tmp_path, 200, {**state, "counters": {"step": 9}})
    last = tmp_path / "checkpoints" / "last"
    assert last.resolve().name == "200"
    loaded = checkpoint.load(last)
    assert loaded["counters"]["step"] == 9 and torch.equal(loaded["agent"]["w"], torch.ones(3))
    assert not list(tmp_path.rglob("*.tmp"))


class Evil:
    def __reduce__(self):
        return (print, ("code ran",))


def test_checkpoint_refuses_pickled_objects_and_garbage(tmp_path):
    bad = tmp_path / "evil.pt"
    torch.save({"format_version": 1, "x": Evil()}, bad)
    with pytest.raises(ValueError, match="not a readable checkpoint"):
        checkpoint.load(bad)
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="not a readable checkpoint"):
        checkpoint.load(tmp_path / "junk.pt")
    torch.save({"something": 1}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not a rot checkpoint"):
        checkpoint.load(tmp_path / "other.pt")
    with pytest.raises(FileNotFoundError, match="checkpoint .*missing.pt not found"):
        checkpoint.load(tmp_path / "missing.pt")


def test_csv_new_columns_rewrite_header(tmp_path):
    log = CSVLog(tmp_path / "t.csv")
    log.write({"frame": 1, "a": 1.0})
    log.write({"frame": 2, "a": 2.0, "b": 3.0})
    with open(tmp_path / "t.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows == [{"frame": "1", "a": "1.0", "b": ""}, {"frame": "2", "a": "2.0", "b": "3.0"}]
    again = CSVLog(tmp_path / "t.csv")  # reopening keeps appending under the same header
    again.write({"frame": 3, "a": 4.0, "b": 5.0})
    with open(tmp_path / "t.csv") as f:
        assert len(list(csv.DictReader(f))) == 3


def test_logger_namespaces(tmp_path):
    lg = Logger(tmp_path, use_tensorboard=False)
    lg.log("eval", 10, 5, {"eval/success_rate": 1.0, "bc/lambda": 0.5})
    with open(tmp_path / "eval.csv") as f:
        row = next(csv.DictReader(f))
    assert row == {"frame": "10", "step": "5", "success_rate": "1.0", "bc/lambda": "0.5"}


def test_every_checkpoint_kind_shares_one_layout_and_one_meta_check():
    from types import SimpleNamespace

    from omegaconf import OmegaConf

    from rot.errors import CheckpointError

    cfg = OmegaConf.create(
        {"suite": {"name": "metaworld"}, "task": {"name": "hammer"}, "obs_type": "features",
         "seed": 3}
    )  # fmt: skip
    agent = SimpleNamespace(obs_shape=(39,), action_shape=(4,), state_dict=lambda: {"w": 1})
    state = checkpoint.agent_checkpoint(cfg, agent, "bc", eval={"x": 1.0})
    assert state["kind"] == "bc" and state["agent"] == {"w": 1} and state["eval"] == {"x": 1.0}
    assert state["meta"] == {
        "suite": "metaworld", "task": "hammer", "obs_type": "features", "obs_shape": [39],
        "action_shape": [4], "seed": 3,
    }  # fmt: skip
    assert OmegaConf.create(state["config"]).task.name == "hammer"  # the agent is rebuilt from it
    checkpoint.check_meta(state, {"task": "hammer", "obs_shape": [39]}, "BC checkpoint x")
    with pytest.raises(CheckpointError, match="BC checkpoint x was trained for task='hammer', this "
                       "run needs 'drawer_close'"):  # fmt: skip
        checkpoint.check_meta(state, {"task": "drawer_close"}, "BC checkpoint x")
    with pytest.raises(CheckpointError, match="was trained for seed=None"):
        checkpoint.check_meta({}, {"seed": 1}, "resume: y")


def test_progress_and_eta_by_hand():
    from rot.training.logger import duration, progress

    # 3000 of 10000 frames, 1000 of them in this process's 10 s: 100 frames/s, 70 s left
    assert progress(3000, 10000, 2000, 10.0) == "3000/10000 (30%), ETA 1m10s"
    assert progress(0, 500, 0, 0.0) == "0/500 (0%), ETA ?"
    assert duration(3 * 3600 + 5 * 60 + 9) == "3h05m" and duration(12.4) == "12s"


def test_console_lines_leave_out_success_where_the_suite_reports_none():
    # DMC and most gymnasium envs (suite.has_success=false) log a success rate of 0 to the CSV;
    # their console lines do not show it
    metrics = {"eval/success_rate": 0.6, "eval/success_rate_strict": 0.5}
    metrics["eval/episode_reward"] = 512.34
    assert eval_result(metrics, True) == "success_rate 0.60 episode_reward 512.3"
    assert eval_result(metrics, False) == "episode_reward 512.3"
    with_rates = summary_line("eval", 5000, metrics, eval_keys(True))
    assert with_rates == (
        "eval  frame     5000 | success_rate 0.6 | success_rate_strict 0.5 | episode_reward 512"
    )
    assert summary_line("eval", 5000, metrics, eval_keys(False)) == (
        "eval  frame     5000 | episode_reward 512"
    )
