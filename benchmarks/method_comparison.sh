#!/usr/bin/env bash
# Issue 3's comparison: every method on one Meta-World task, features, 1 demo, several seeds.
# BC checkpoints are made first (one pretrain_bc multirun), then one train_rot multirun over
# methods x seeds (the basic launcher runs the jobs one after another: on 2 cores that is fastest).
#
#   TASK=drawer_close METHODS=rot,ot,bc_ot SEEDS=1,2,3 FRAMES=30000 HIDDEN=256 \
#       bash benchmarks/method_comparison.sh
#   python scripts/plot.py runs/bench/methods_drawer_close --out curves.png
#
# CODE=<dir> runs a frozen copy of rot/, cfgs/, scripts/ (so editing the tree does not change a
# running sweep). BC weights go to runs/bench/methods_<task>/weights (HIDDEN must match them).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
TASK=${TASK:-drawer_close}
METHODS=${METHODS:-rot,ot,bc_ot,ot_bc_reg,dac,rdac,fixed_weight,fixed_schedule}
SEEDS=${SEEDS:-1,2,3}
FRAMES=${FRAMES:-30000}
HIDDEN=${HIDDEN:-256}
OUT=${OUT:-$ROOT/runs/bench/methods_$TASK}
COMMON=(suite=metaworld task=$TASK obs_type=features num_demos=1 device=cpu
        agent.hidden_dim=$HIDDEN weights_dir=$OUT/weights num_eval_episodes=20
        use_tensorboard=false)
export PYTHONPATH=$CODE
if [ "${SKIP_BC:-0}" != 1 ]; then
  $PY "$CODE/scripts/pretrain_bc.py" -m "${COMMON[@]}" seed=$SEEDS \
      hydra.sweep.dir=$OUT/bc hydra.sweep.subdir=bc_${TASK}_s\${seed}
fi
/usr/bin/time -f "sweep wall %e s" $PY "$CODE/scripts/train_rot.py" -m "${COMMON[@]}" \
    seed=$SEEDS method=$METHODS num_train_frames=$FRAMES eval_every_frames=5000 \
    hydra.sweep.dir=$OUT/${SWEEP_NAME:-sweep}
