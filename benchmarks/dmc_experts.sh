#!/usr/bin/env bash
# Issue 13: state-based DMC experts (scripts/train_expert.py), two at a time with one thread each,
# each resumable: rerun the same command after a kill and every run continues from its last
# checkpoint (resume=auto with a fixed run dir). Then collect demos from each (below).
#
#   bash benchmarks/dmc_experts.sh                                  # the five without demos, 500k
#   SUITE=gymnasium TASKS=hopper bash benchmarks/dmc_experts.sh     # any suite (issue 29: Hopper-v5)
#   TASKS=cheetah_run FRAMES=1000000 bash benchmarks/dmc_experts.sh  # one, longer
#   python scripts/collect_demos.py suite=dmc task=<task> expert=trained num_demos=10 min_return=<r>
#   python benchmarks/tidy_results.py runs/bench/dmc_experts/<task>_s1 \
#       --out benchmarks/results/expert_<task>/evals.csv           # the curve, committed
#
# The expert goes where collect_demos.py expert=trained reads it:
# weights/experts/<suite>_<task>/expert.pt (written when the run ends).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
SUITE=${SUITE:-dmc}
TASKS=${TASKS:-acrobot_swingup,hopper_stand,hopper_hop,quadruped_run,walker_run}
FRAMES=${FRAMES:-500000}
SEED=${SEED:-1}
OUT=${OUT:-runs/bench/dmc_experts}
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
mkdir -p "$OUT"
train() {  # task
  "$PY" scripts/train_expert.py suite="$SUITE" task="$1" seed="$SEED" device=cpu \
      num_train_frames="$FRAMES" use_tensorboard=false \
      hydra.run.dir="$OUT/$1_s$SEED" > "$OUT/$1_s$SEED.log" 2>&1 \
      && echo "$1: $(tail -1 "$OUT/$1_s$SEED.log")" || echo "$1: failed, see $OUT/$1_s$SEED.log"
}
export -f train
export PY SUITE SEED FRAMES OUT
echo "${TASKS//,/ }" | tr ' ' '\n' | xargs -P "${JOBS:-2}" -I{} bash -c 'train {}'
