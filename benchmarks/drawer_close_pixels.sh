#!/usr/bin/env bash
# One ROT pixel run on drawer_close: >= 1000 agent updates after the seed frames, on the CPU.
# 4000 seed frames + 8000 frames of training = 2000 steps = 1000 updates (update every 2 steps).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-runs/bench/drawer_close_pixels}
$PY scripts/pretrain_bc.py suite=metaworld task=drawer_close obs_type=pixels num_demos=1 seed=1 \
    device=cpu bc_steps=300 eval_every_steps=300 hydra.run.dir=$OUT/bc_s1
/usr/bin/time -f "wall %e s" $PY scripts/train_rot.py suite=metaworld task=drawer_close \
    obs_type=pixels num_demos=1 seed=1 device=cpu load_bc=true bc_regularize=true \
    num_seed_frames=4000 num_train_frames=12000 eval_every_frames=4000 num_eval_episodes=10 \
    save_video=true hydra.run.dir=$OUT/rot_s1
