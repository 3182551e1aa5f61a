"""Committed results name no machine: their configs and tables hold no absolute paths."""

import re
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"
MACHINE_PATH = re.compile(r"(?<![\w.])/(work|root|tmp|home|Users)/")


def test_committed_results_hold_no_machine_paths():
    texts = [p for p in RESULTS.rglob("*") if p.suffix in {".yaml", ".md", ".csv", ".json", ".txt"}]
    assert texts, "no result files found"
    bad = [str(p.relative_to(RESULTS)) for p in texts if MACHINE_PATH.search(p.read_text())]
    assert not bad, f"absolute machine paths in {bad[:5]} (run benchmarks/keep_results.py)"
