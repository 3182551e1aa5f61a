#!/usr/bin/env bash
# BC alone vs ROT on Meta-World drawer_close, features, 1 demo, seeds 1-3, 50k frames.
# BC alone = the frame-0 eval of each ROT run (the BC policy, before any update, same eval episodes).
# Usage: bash benchmarks/drawer_close_rot.sh [seeds...]   (results: runs/bench/drawer_close_features)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-runs/bench/drawer_close_features}
SEEDS=${*:-1 2 3}
for s in $SEEDS; do
  $PY scripts/pretrain_bc.py suite=metaworld task=drawer_close obs_type=features num_demos=1 \
      seed=$s device=cpu num_eval_episodes=20 hydra.run.dir=$OUT/bc_s$s
  /usr/bin/time -f "wall %e s" $PY scripts/train_rot.py suite=metaworld task=drawer_close \
      obs_type=features num_demos=1 seed=$s device=cpu load_bc=true \
      num_train_frames=50000 eval_every_frames=5000 num_eval_episodes=20 \
      hydra.run.dir=$OUT/rot_s$s
done
