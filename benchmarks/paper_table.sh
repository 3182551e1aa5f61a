#!/usr/bin/env bash
# Issue 27 section 4: the paper's Table 3 (frames to 90% of the expert) on the five Meta-World tasks
# its ROT reaches 90% on, each run up to the paper's frames (+ two evals, so a streak that starts at
# the paper's figure can be confirmed), stopping early once 3 counted evals are >= 0.9
# (rot/training/eval_schedule.py). Features, 1 demo, hidden 256 (the paper: pixels); dense evals every 1000
# frames for the 8000 frames after the first update; 50 fixed eval episodes.
#
#   CODE=<frozen worktree> bash benchmarks/paper_table.sh                 # rot_paper, seeds 1-3
#   CODE=<frozen worktree> SEEDS="4 5" bash benchmarks/paper_table.sh     # more seeds
#   METHOD=rot bash benchmarks/paper_table.sh                             # another method
#
# Rerun the same command to continue: finished runs return at once, killed ones resume from their
# last checkpoint; KEEP=<committed evals.csv> also skips the runs done there (runs/ lost).
# Each job's console goes to $OUT/logs/<task>_<method>_s<seed>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
METHOD=${METHOD:-rot_paper}
SEEDS=${SEEDS:-1 2 3}
JOBS=${JOBS:-2}
OUT=$(realpath -m "${OUT:-$ROOT/runs/bench/paper_table}")
# task:paper frames (Table 3):eval spacing
TABLE=${TABLE:-drawer_close:20000:5000 hammer:200000:10000 door_open:400000:10000 bin_picking:700000:10000 door_unlock:1000000:10000}
export PYTHONPATH=$CODE OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PY CODE METHOD OUT KEEP=${KEEP:-}
export WEIGHTS=$OUT/weights
export COMMON="suite=metaworld obs_type=features num_demos=1 device=cpu agent.hidden_dim=256 \
weights_dir=$WEIGHTS use_tensorboard=false ${EXTRA:-}"
mkdir -p "$OUT/logs"
# shellcheck source=benchmarks/study_lib.sh
source "$ROOT/benchmarks/study_lib.sh"
pretrain_missing_bc "$(for e in $TABLE; do echo "${e%%:*}"; done)" "$SEEDS"
run() {  # task paper_frames eval_every seed
  local task=$1 frames=$2 every=$3 seed=$4
  local name=${task}_${METHOD}_s$seed
  if kept "$METHOD" "$task" "$seed"; then echo "kept $name (in $KEEP)"; return; fi
  # shellcheck disable=SC2086
  $PY "$CODE/scripts/train_rot.py" $COMMON task="$task" seed="$seed" method="$METHOD" \
      num_train_frames=$((frames + 2 * every)) eval_every_frames="$every" \
      dense_eval_every_frames=1000 dense_eval_frames=8000 early_stop_threshold=0.9 \
      save_every_frames=10000 hydra.run.dir="$OUT/sweep/$name" >> "$OUT/logs/$name.log" 2>&1 \
      && echo "done $name" || echo "FAILED $name (see $OUT/logs/$name.log)"
}
export -f run kept
for entry in $TABLE; do
  IFS=: read -r task frames every <<< "$entry"
  for seed in $SEEDS; do echo "$task $frames $every $seed"; done
done | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' _
