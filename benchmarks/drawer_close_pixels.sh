#!/usr/bin/env bash
# One ROT pixel run on drawer_close on the CPU. Defaults: 4000 seed frames + 4000 frames of
# training = 2000 agent steps = 1000 updates (update every 2 steps), ~30 min on 2 cores.
# Shorter: TRAIN_FRAMES=6000 bash benchmarks/drawer_close_pixels.sh (500 updates).
# More overrides for both runs: EXTRA="agent.bf16_encoder=true weights_dir=runs/bench/w" bash ...
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-runs/bench/drawer_close_pixels}
BC_STEPS=${BC_STEPS:-300}
TRAIN_FRAMES=${TRAIN_FRAMES:-8000}
EVAL_EPISODES=${EVAL_EPISODES:-10}
EXTRA=${EXTRA:-}
$PY scripts/pretrain_bc.py suite=metaworld task=drawer_close obs_type=pixels num_demos=1 seed=1 \
    device=cpu bc_steps=$BC_STEPS eval_every_steps=$BC_STEPS num_eval_episodes=$EVAL_EPISODES \
    hydra.run.dir=$OUT/bc_s1 $EXTRA
/usr/bin/time -f "wall %e s" $PY scripts/train_rot.py suite=metaworld task=drawer_close \
    obs_type=pixels num_demos=1 seed=1 device=cpu load_bc=true \
    num_seed_frames=4000 num_train_frames=$TRAIN_FRAMES eval_every_frames=2000 \
    num_eval_episodes=$EVAL_EPISODES save_video=true log_every_frames=500 hydra.run.dir=$OUT/rot_s1 $EXTRA
