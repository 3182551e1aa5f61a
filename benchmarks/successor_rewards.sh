#!/usr/bin/env bash
# Issue 14's comparison: ROT's reward vs the later works' rewards on the same agent (method=rot:
# BC init, soft Q-filter), features, 1 demo, hidden 256, 5 seeds, 50k frames, 50-episode evals
# every 5000 frames (the handoff issue's protocol). Resumable: rerun to continue.
#
#   bash benchmarks/successor_rewards.sh
#   python benchmarks/tidy_results.py runs/bench/successor_rewards/sweep --finished 50000 \
#       --group-from-dirname --rename sinkhorn_cosine=rot \
#       --keep benchmarks/results/successor_rewards/evals.csv --out benchmarks/results/successor_rewards/evals.csv
#   python -m rot.study report successor_rewards
#
# Tasks: those in both the TemporalOT and the ADS papers' task lists but basketball,
# where BC never succeeds from one demo (RESULTS 8.3), so there is no handoff to measure.
# The rewarders: sinkhorn_cosine (ROT), temporal_mask (k=10), context_cost (3 frames),
# temporal_ot (both: the combination fixed before the sweep ran), pwil; then ROT's reward with
# ADS's discount schedule (discount_schedule=ads, runs <task>_ads_s<seed>), from CODE_ADS (a
# checkout that has it; default CODE). ADS=0 skips that arm. After runs/ was lost:
#   KEEP=benchmarks/results/successor_rewards/evals.csv CODE=... bash $0
# runs only the runs that file does not hold finished (the tidy above, --keep, adds them to it).
set -euo pipefail
cd "$(dirname "$0")/.."
export OUT=${OUT:-runs/bench/successor_rewards}
export TASKS=${TASKS:-door_lock,door_open,lever_pull,stick_push}
export SEEDS=${SEEDS:-1,2,3,4,5}
export METHODS=rot
REWARDERS=${REWARDERS:-sinkhorn_cosine,temporal_mask,context_cost,temporal_ot,pwil}
BASE_EXTRA=${EXTRA:-}
PY=${PY:-.venv/bin/python}

# KEEP=<tidy csv>: run only what it does not hold finished (runs/ lost between sessions), in
# batches of seeds x tasks x rewarders that are all missing (benchmarks/missing_runs.py)
missing() {  # missing VALUES [RENAME...]: "seeds tasks values" lines; the whole matrix without KEEP
  local values=$1
  shift
  if [ -z "${KEEP:-}" ]; then
    echo "$SEEDS $TASKS $values"
  else
    $PY benchmarks/missing_runs.py "$KEEP" --seeds "$SEEDS" --tasks "$TASKS" --values "$values" \
      --frames "${FRAMES:-50000}" --rename "$@"
  fi
}

sweep() {  # sweep CODE EXTRA SUBDIR: one handoff_sweep.sh multirun per missing batch (on stdin)
  local code=$1 extra=$2 subdir=$3 seeds tasks values
  while read -r seeds tasks values; do
    [ -n "$seeds" ] || continue
    SEEDS=$seeds TASKS=$tasks CODE=$code EXTRA="${extra//@VALUES@/$values} $BASE_EXTRA" \
      SUBDIR=$subdir bash benchmarks/handoff_sweep.sh < /dev/null
  done
}

sweep "${CODE:-$(pwd)}" 'rewarder=@VALUES@' '${task.name}_${hydra:runtime.choices.rewarder}_s${seed}' \
  <<< "$(missing "$REWARDERS" sinkhorn_cosine=rot)"
if [ "${ADS:-1}" = 1 ]; then
  sweep "${CODE_ADS:-${CODE:-$(pwd)}}" discount_schedule=ads '${task.name}_ads_s${seed}' \
    <<< "$(missing ads)"
fi
