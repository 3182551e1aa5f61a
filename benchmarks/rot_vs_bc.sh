#!/usr/bin/env bash
# ROT vs BC on one task (issue 4): BC checkpoints then ROT, features, several seeds.
#   SUITE=dmc TASK=cartpole_swingup FRAMES=100000 SEEDS=1,2 NUM_DEMOS=10 bash benchmarks/rot_vs_bc.sh
#   python scripts/plot.py runs/bench/rot_vs_bc_<task> --metric episode_reward
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
SUITE=${SUITE:-dmc}
TASK=${TASK:-cartpole_swingup}
FRAMES=${FRAMES:-100000}
SEEDS=${SEEDS:-1,2}
NUM_DEMOS=${NUM_DEMOS:-10}
HIDDEN=${HIDDEN:-256}
OUT=${OUT:-$ROOT/runs/bench/rot_vs_bc_$TASK}
COMMON=(suite=$SUITE task=$TASK obs_type=features num_demos=$NUM_DEMOS device=cpu
        agent.hidden_dim=$HIDDEN weights_dir=$OUT/weights num_eval_episodes=${EPISODES:-10}
        use_tensorboard=false)
export PYTHONPATH=$CODE
$PY "$CODE/scripts/pretrain_bc.py" -m "${COMMON[@]}" seed=$SEEDS \
    hydra.sweep.dir=$OUT/bc hydra.sweep.subdir=bc_${TASK}_s\${seed}
/usr/bin/time -f "sweep wall %e s" $PY "$CODE/scripts/train_rot.py" -m "${COMMON[@]}" \
    seed=$SEEDS method=rot num_train_frames=$FRAMES eval_every_frames=${EVAL_EVERY:-10000} \
    hydra.sweep.dir=$OUT/sweep
