"""2022-format demo pickles: converted exactly, and nothing but numpy data is ever unpickled."""

import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rot.data.demos import load_demos
from rot.data.legacy_demos import convert, load_pickle
from rot.envs import stack_frames

ROOT = Path(__file__).resolve().parents[1]


def _payload(n=2, t=6, d=5, a=3):
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, (n, t, 3, 8, 8), dtype=np.uint8)
    obs = np.stack([stack_frames(f, 3) for f in frames])  # (n, t, 9, 8, 8), as the 2022 env
    states = rng.normal(size=(n, t, d)).astype(np.float32)
    actions = rng.uniform(-1, 1, (n, t, a)).astype(np.float32)
    rewards = [[None, *rng.normal(size=t - 1).tolist()] for _ in range(n)]  # reset reward: None
    return [obs, states, list(actions), rewards], frames


def test_convert_pairs_observations_actions_and_rewards(tmp_path):
    payload, frames = _payload()
    d = convert(payload, "metaworld", "hammer", frame_stack=3, successful=True)
    assert d.features.shape == (2, 6, 5) and d.actions.shape == (2, 5, 3)  # last action dropped
    np.testing.assert_array_equal(d.pixels, frames)  # unstacked: the newest frame of each stack
    np.testing.assert_array_equal(d.actions, np.stack(payload[2])[:, :5])
    np.testing.assert_allclose(d.rewards, np.array([r[1:] for r in payload[3]], np.float32))
    assert d.successes[:, -1].all() and not d.successes[:, :-1].any()


def test_script_converts_and_validates(tmp_path):
    payload, _ = _payload()
    src, out = tmp_path / "expert_demos.pkl", tmp_path / "demos.npz"
    src.write_bytes(pickle.dumps(payload))
    cmd = [
        sys.executable,
        str(ROOT / "scripts" / "convert_demos.py"),
        str(src),
        "--suite",
        "metaworld",
        "--task",
        "hammer",
        "--demo-path",
        str(out),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert "wrote 2 demos of 5 steps" in proc.stdout
    assert load_demos(out, suite="metaworld", task="hammer").pixels.shape == (2, 6, 3, 8, 8)


class Exploit:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_refuses_code_in_the_pickle(tmp_path):
    marker = tmp_path / "pwned"
    src = tmp_path / "evil.pkl"
    src.write_bytes(pickle.dumps([np.zeros(3), Exploit(marker)]))
    with pytest.raises(ValueError, match="refusing to load posix.system"):
        load_pickle(src)
    assert not marker.exists()  # nothing ran


def test_script_refuses_a_tampered_pickle_in_one_line(tmp_path):
    marker = tmp_path / "pwned"
    src = tmp_path / "expert_demos.pkl"
    src.write_bytes(pickle.dumps([np.zeros(3), Exploit(marker)]))
    out = tmp_path / "d.npz"
    script = str(ROOT / "scripts" / "convert_demos.py")
    cmd = [sys.executable, script, str(src), "--suite", "metaworld", "--task", "hammer"]
    cmd += ["--demo-path", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    first, hint = proc.stderr.strip().splitlines()
    assert first.startswith(f"error: {src}: refusing to load posix.system") and "--debug" in hint
    assert not marker.exists() and not out.exists()


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="demo pickle .*missing.pkl not found"):
        load_pickle(tmp_path / "missing.pkl")
    (tmp_path / "trunc.pkl").write_bytes(pickle.dumps(_payload()[0])[:100])
    with pytest.raises(ValueError, match="not a readable demo pickle"):
        load_pickle(tmp_path / "trunc.pkl")
    payload, _ = _payload()
    payload[0] = payload[0][:, :, :6]  # 6 channels are not 3 stacked RGB frames ... as stacks
    with pytest.raises(ValueError, match="not stacks of 3 frames"):
        convert(payload, "metaworld", "hammer")
    with pytest.raises(ValueError, match="expected a list"):
        convert({"obs": 1}, "metaworld", "hammer")
