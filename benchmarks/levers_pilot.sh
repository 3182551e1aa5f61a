#!/usr/bin/env bash
# Issue 27 section 3's pilot: each handoff lever alone against `rot` (method=rot: BC init, OT reward
# with the null-reference scale, soft Q-filter) on the 7.2 tasks, features, 1 demo, hidden 256,
# 50k frames, 50 fixed eval episodes every 5000 frames and every 1000 frames for the 8000 frames
# after the first update (frame 12000). Jobs run arm by arm, so whole arms finish first.
#
#   CODE=<frozen worktree> bash benchmarks/levers_pilot.sh
#   ARMS="ibrl residual" CODE=... bash benchmarks/levers_pilot.sh     # some arms only
#
# Rerun the same command to continue (finished runs return at once, killed ones resume;
# KEEP=<committed evals.csv> also skips the runs done there, for when runs/ was lost). Runs:
# $OUT/sweep/<task>_<arm>_s<seed>; logs: $OUT/logs. The BC checkpoints are shared with the paper
# table's (the same BC config), pretrained where missing.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PY:-$ROOT/.venv/bin/python}
CODE=${CODE:-$ROOT}
TASKS=${TASKS:-drawer_close hammer button_press_topdown}
SEEDS=${SEEDS:-1 2 3}
JOBS=${JOBS:-2}
OUT=$(realpath -m "${OUT:-$ROOT/runs/bench/levers_pilot}")
WEIGHTS=$(realpath -m "${WEIGHTS:-$ROOT/runs/bench/paper_table/weights}")
# arm|overrides: `rot` evaluates the EMA actor beside the live one (eval/live_*): the EMA changes no
# training, so its live column is plain `rot` (tests/test_levers.py checks the rows are the same)
declare -A ARM=(
  [rot]="agent.eval_actor=ema"
  [ibrl]="agent.ibrl_act=hard agent.ibrl_bootstrap=hard"
  [residual]="agent.residual_scale=0.2"
  [cal_ql]="agent.conservative_weight=1 agent.conservative_floor=mc_return"
  [ensemble]="agent.num_critics=10 agent.target_min_of=2 agent.actor_q=mean agent.critic_layer_norm=true"
  [warmup]="critic_warmup_frames=4000"
  [cql]="agent.conservative_weight=1"
  [layernorm]="agent.critic_layer_norm=true"
  [utd2]="update_repeat=2"
  [ibrl_soft]="agent.ibrl_act=soft agent.ibrl_bootstrap=soft"
)
ARMS=${ARMS:-rot ibrl residual cal_ql ensemble warmup cql layernorm utd2 ibrl_soft}
export PYTHONPATH=$CODE OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PY CODE OUT KEEP=${KEEP:-}
export WEIGHTS
export COMMON="suite=metaworld obs_type=features num_demos=1 device=cpu agent.hidden_dim=256 \
weights_dir=$WEIGHTS use_tensorboard=false"
mkdir -p "$OUT/logs"
# shellcheck source=benchmarks/study_lib.sh
source "$ROOT/benchmarks/study_lib.sh"
pretrain_missing_bc "$TASKS" "$SEEDS"
run() {  # arm task seed overrides...
  local arm=$1 task=$2 seed=$3
  shift 3
  local name=${task}_${arm}_s$seed
  if kept "$arm" "$task" "$seed"; then echo "kept $name (in $KEEP)"; return; fi
  # shellcheck disable=SC2086
  $PY "$CODE/scripts/train_rot.py" $COMMON task="$task" seed="$seed" method=rot "$@" \
      num_train_frames=50000 eval_every_frames=5000 dense_eval_every_frames=1000 \
      dense_eval_frames=8000 save_every_frames=10000 hydra.run.dir="$OUT/sweep/$name" \
      >> "$OUT/logs/$name.log" 2>&1 && echo "done $name" || echo "FAILED $name (see $OUT/logs/$name.log)"
}
export -f run kept
for arm in $ARMS; do
  [ -n "${ARM[$arm]+x}" ] || { echo "unknown arm $arm; known: ${!ARM[*]}" >&2; exit 2; }
  for task in $TASKS; do
    for seed in $SEEDS; do echo "$arm $task $seed ${ARM[$arm]}"; done
  done
done | xargs -P "$JOBS" -L 1 bash -c 'run "$@"' _
