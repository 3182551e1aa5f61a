#!/usr/bin/env bash
# The paper's Fig. 2 on the particle toy task: BC, BC+OT and ROT from one demo, then their
# trajectories from the demo's start and from starts off the demo.
# Usage: bash benchmarks/particle.sh [seed]   (results: runs/bench/particle; ~5 min on 2 cores)
# The OT cost is Euclidean here: on a 2-D position, cosine distance between the trunk's
# layer-normed features barely separates points along a ray (with cosine, BC+OT and ROT both
# ended in the corner next to the goal; RESULTS.md section 5).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
SEED=${1:-1}
OUT=${OUT:-runs/bench/particle}
COMMON=(suite=particle task=particle_around obs_type=features num_demos=1 seed=$SEED device=cpu
        agent.hidden_dim=256 weights_dir=$OUT/weights num_eval_episodes=20 use_tensorboard=false)
$PY scripts/pretrain_bc.py "${COMMON[@]}" hydra.run.dir=$OUT/bc_s$SEED
for m in bc_ot rot; do
  /usr/bin/time -f "$m wall %e s" $PY scripts/train_rot.py "${COMMON[@]}" method=$m \
      rewarder=sinkhorn_euclidean \
      num_seed_frames=2000 num_train_frames=20000 eval_every_frames=2000 \
      hydra.run.dir=$OUT/${m}_s$SEED
done
$PY scripts/plot_particle.py bc=$OUT/weights/particle_features/particle_around/seed$SEED/bc.pt \
    bc_ot=$OUT/bc_ot_s$SEED/checkpoints/last rot=$OUT/rot_s$SEED/checkpoints/last \
    --out $OUT/particle_s$SEED.png
$PY scripts/plot.py $OUT --out $OUT/curves_s$SEED.png
