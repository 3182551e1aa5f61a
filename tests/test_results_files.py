"""Committed results and reference data: no machine paths; the reference curves in the repo."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
MACHINE_PATH = re.compile(r"(?<![\w.])/(work|root|tmp|home|Users)/")


def test_committed_results_hold_no_machine_paths():
    texts = [p for p in RESULTS.rglob("*") if p.suffix in {".yaml", ".md", ".csv", ".json", ".txt"}]
    assert texts, "no result files found"
    bad = [str(p.relative_to(RESULTS)) for p in texts if MACHINE_PATH.search(p.read_text())]
    assert not bad, f"absolute machine paths in {bad[:5]} (benchmarks/tidy_results.py)"


def test_drqv2_reference_curves_are_in_the_repository():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "drqv2_reference", ROOT / "benchmarks" / "drqv2_reference.py"
    )
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    at_300k = ref.returns_at("cartpole_swingup", 300000)
    assert len(at_300k) == 10  # seeds
    # the range RESULTS quotes for our cartpole expert's check
    assert round(min(at_300k.values())) == 776 and round(max(at_300k.values())) == 867


def test_committed_studies_are_tidy():
    """Each study holds its curves as one tidy evals.csv (rot/analysis/tidy.py), tables, figures
    and raw
    benchmark outputs: no run directories, videos or logs of one machine."""
    from rot.analysis.tidy import load_tidy

    studies = [p for p in RESULTS.iterdir() if p.is_dir()]
    assert studies
    for study in studies:
        assert not [p for p in study.iterdir() if p.is_dir()], f"{study.name} holds directories"
        for f in study.iterdir():
            assert f.suffix in {".csv", ".md", ".png"}, f"{study.name}/{f.name}"
        for f in study.glob("evals*.csv"):
            runs = load_tidy(f)
            assert runs and all(len(r.frames) == len(r.values) > 0 for r in runs), f
