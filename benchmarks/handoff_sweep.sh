#!/usr/bin/env bash
# Issue 11's evidence: one resumable multirun of methods x tasks x seeds (features, CPU, 2 jobs of
# one thread each), BC checkpoints first. Rerun the same command to continue a killed sweep.
#
#   # the matrix: the paper's method vs the default on every shipped Meta-World task
#   OUT=runs/bench/handoff_matrix bash benchmarks/handoff_sweep.sh
#   # drawer_close at the paper's size
#   OUT=runs/bench/handoff_drawer_1024 TASKS=drawer_close HIDDEN=1024 FRAMES=30000 \
#       bash benchmarks/handoff_sweep.sh
#   # FetchReach with 50 demos
#   OUT=runs/bench/handoff_fetch SUITE=fetch TASKS=fetch_reach DEMOS=50 FRAMES=30000 \
#       bash benchmarks/handoff_sweep.sh
#   python scripts/plot.py $OUT/sweep --reference rot_paper --profile $OUT/profiles.png
#
# EXTRA: more overrides (swept ones too: then name their values in SUBDIR, a hydra.sweep.subdir).
# CODE=<dir> runs a frozen copy of rot/, cfgs/, scripts/ (a worktree at a fixed commit).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
SUITE=${SUITE:-metaworld}
TASKS=${TASKS:-bin_picking,button_press_topdown,door_open,door_unlock,drawer_close,drawer_open,hammer}
SEEDS=${SEEDS:-1,2,3,4,5}
METHODS=${METHODS:-rot_paper,rot}
FRAMES=${FRAMES:-50000}
HIDDEN=${HIDDEN:-256}
DEMOS=${DEMOS:-1}
EVAL_EPISODES=${EVAL_EPISODES:-50}
EVAL_EVERY=${EVAL_EVERY:-5000}
OUT=${OUT:-$ROOT/runs/bench/handoff_matrix}
OUT=$(realpath -m "$OUT")
export PYTHONPATH=$CODE OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
COMMON=(suite=$SUITE obs_type=features num_demos=$DEMOS device=cpu agent.hidden_dim=$HIDDEN
        weights_dir=$OUT/weights use_tensorboard=false)
for task in ${TASKS//,/ }; do
  for seed in ${SEEDS//,/ }; do
    if [ ! -f "$OUT/weights/${SUITE}_features/$task/seed$seed/bc.pt" ]; then
      $PY "$CODE/scripts/pretrain_bc.py" "${COMMON[@]}" task=$task seed=$seed \
          hydra.run.dir=$OUT/bc/${task}_s$seed
    fi
  done
done
# shellcheck disable=SC2086  # EXTRA: more overrides, split on spaces
/usr/bin/time -f "sweep wall %e s" $PY "$CODE/scripts/train_rot.py" -m "${COMMON[@]}" \
    hydra/launcher=local hydra.launcher.n_jobs=${JOBS:-2} \
    seed=$SEEDS task=$TASKS method=$METHODS \
    num_train_frames=$FRAMES eval_every_frames=$EVAL_EVERY num_eval_episodes=$EVAL_EPISODES \
    save_every_frames=5000 ${EXTRA:-} \
    hydra.sweep.dir=$OUT/sweep \
    "hydra.sweep.subdir=${SUBDIR:-\${task.name\}_\${hydra:runtime.choices.method\}_s\${seed\}}"
