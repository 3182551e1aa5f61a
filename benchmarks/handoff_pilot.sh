#!/usr/bin/env bash
# Issue 11's pilot: the handoff levers on 3 Meta-World tasks x 3 seeds (features, 1 demo,
# hidden 256), a 2x2 factorial of the reward-scale rule (first_episode = the paper,
# null_reference) and the replay-state regularizer toward the BC policy (agent.bc.policy_reg 0, 1).
# Every run writes trace.csv (every metric of its first 2000 updates) for the diagnosis.
#
#   bash benchmarks/handoff_pilot.sh            # resumable: rerun the same command to continue
#   python scripts/plot.py runs/bench/handoff_pilot/sweep \
#       --group-by rewarder.scale_rule,agent.bc.policy_reg --reference first_episode,0.0
#
# CODE=<dir> runs a frozen copy of rot/, cfgs/, scripts/ (a worktree at a fixed commit).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
TASKS=${TASKS:-drawer_close,hammer,button_press_topdown}
SEEDS=${SEEDS:-1,2,3}
FRAMES=${FRAMES:-30000}
RULES=${RULES:-first_episode,null_reference}
REGS=${REGS:-0,1}
OUT=${OUT:-$ROOT/runs/bench/handoff_pilot}
export PYTHONPATH=$CODE OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
COMMON=(suite=metaworld obs_type=features num_demos=1 device=cpu agent.hidden_dim=256
        weights_dir=$OUT/weights use_tensorboard=false)
# BC checkpoints (skipped where they exist: pretrain_bc refuses nothing, so check first)
for task in ${TASKS//,/ }; do
  for seed in ${SEEDS//,/ }; do
    if [ ! -f "$OUT/weights/metaworld_features/$task/seed$seed/bc.pt" ]; then
      $PY "$CODE/scripts/pretrain_bc.py" "${COMMON[@]}" task=$task seed=$seed \
          hydra.run.dir=$OUT/bc/${task}_s$seed
    fi
  done
done
/usr/bin/time -f "sweep wall %e s" $PY "$CODE/scripts/train_rot.py" -m "${COMMON[@]}" \
    hydra/launcher=local hydra.launcher.n_jobs=2 \
    seed=$SEEDS task=$TASKS rewarder.scale_rule=$RULES agent.bc.policy_reg=$REGS \
    num_train_frames=$FRAMES eval_every_frames=2500 num_eval_episodes=20 trace_updates=2000 \
    save_every_frames=5000 \
    hydra.sweep.dir=$OUT/sweep \
    'hydra.sweep.subdir=${task.name}_${rewarder.scale_rule}_reg${agent.bc.policy_reg}_s${seed}'
