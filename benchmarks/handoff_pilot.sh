#!/usr/bin/env bash
# Issue 11's pilot, phase 1: the handoff levers on 3 Meta-World tasks x 3 seeds (features, 1 demo,
# hidden 256, 30k frames), a 2x2 factorial of the reward-scale rule (first_episode = the paper,
# null_reference) and the replay-state pull toward the BC policy (regularizer.policy_reg 0, 1, inside
# lambda). Every run writes trace.csv (every metric of its first 2000 updates) for the diagnosis.
#
#   bash benchmarks/handoff_pilot.sh            # resumable: rerun the same command to continue
#   python scripts/plot.py runs/bench/handoff_pilot/sweep/*_reg[01]_s? \
#       --group-by rewarder.scale_rule,regularizer.policy_reg --reference first_episode,0
#   python benchmarks/handoff_traces.py runs/bench/handoff_pilot/sweep
#
# The later phases are handoff_sweep.sh commands (benchmarks/RESULTS.md section 7).
set -euo pipefail
cd "$(dirname "$0")/.."
export OUT=${OUT:-runs/bench/handoff_pilot} METHODS=rot
export TASKS=${TASKS:-drawer_close,hammer,button_press_topdown} SEEDS=${SEEDS:-1,2,3}
export FRAMES=${FRAMES:-30000} EVAL_EVERY=2500 EVAL_EPISODES=20
export EXTRA="rewarder.scale_rule=${RULES:-first_episode,null_reference} regularizer.policy_reg=${REGS:-0,1} trace_updates=2000 final_eval_episodes=20"
export SUBDIR='${task.name}_${rewarder.scale_rule}_reg${regularizer.policy_reg}_s${seed}'
exec bash benchmarks/handoff_sweep.sh
