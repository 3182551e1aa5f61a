#!/usr/bin/env bash
# GPU benchmarks (issue 5, item 6): the OT rewarder, the update step and end to end, device=cuda.
# Under 8 minutes on one H100. Output: benchmarks/results/gpu/*.md (and stdout).
# Usage: bash benchmarks/gpu.sh            (needs the venv: make venv, and a CUDA build of torch)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-benchmarks/results/gpu}
mkdir -p "$OUT"
export MUJOCO_GL=${MUJOCO_GL:-egl}
$PY - <<'PY' | tee "$OUT/device.txt"
import torch
assert torch.cuda.is_available(), "no CUDA device: this script is for a GPU machine"
print(torch.__version__, torch.version.cuda, torch.cuda.get_device_name(0))
PY
timeout 150 $PY benchmarks/ot_rewarder.py --device cuda --repeats 9 | tee "$OUT/ot_rewarder.md"
timeout 150 $PY benchmarks/update_step.py --device cuda --repeats 60 --pixel-repeats 30 --bf16 \
    | tee "$OUT/update_step.md"
timeout 200 $PY benchmarks/end_to_end.py --device cuda --out runs/bench/end_to_end_gpu \
    | tee "$OUT/end_to_end.md"
