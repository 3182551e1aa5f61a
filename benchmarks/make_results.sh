#!/usr/bin/env bash
# Every committed table and figure under benchmarks/results, made from the studies' tidy
# evals.csv (rot/tidy.py) by scripts/plot.py: table.md, curves.png (and profiles.png).
#   bash benchmarks/make_results.sh                 # all studies
#   bash benchmarks/make_results.sh handoff_matrix  # one
# A study's evals.csv comes from its runs: python benchmarks/tidy_results.py <runs> --out ...
# (each study's NOTES.md gives the command).
set -euo pipefail
cd "$(dirname "$0")/results"
PY=${PY:-../../.venv/bin/python}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

plot() {  # study, then plot.py options
  local study=$1
  shift
  $PY ../../scripts/plot.py "$study/evals.csv" --out "$study/curves.png" "$@" > "$study/table.md"
  echo "$study: table.md, curves.png"
}

declare -A OPTS=(
  [drawer_close_features]="--ours rot_paper"
  [methods_drawer_close]="--ours rot_paper --reference rot_paper"
  [methods_hammer]="--ours rot_paper --reference rot_paper"
  [rot_vs_bc_cartpole_swingup]="--ours rot_paper --metric episode_reward"
  [rot_vs_bc_fetch_reach]="--ours rot_paper"
  [investigation]="--ours rot_paper_heldout_eval"
  [particle]="--ours rot_paper"
  [handoff_pilot]="--ours null_reference_reg0 --reference first_episode_reg0 --profile handoff_pilot/profiles.png"
  [handoff_fetch]="--ours null_reference --reference first_episode"
  [handoff_cartpole]="--metric episode_reward --reference rot_paper"
  [handoff_matrix]="--reference rot_paper --profile handoff_matrix/profiles.png"
  [handoff_levers]="--reference rot --profile handoff_levers/profiles.png"
  [handoff_hammer_methods]="--reference rot_paper --profile handoff_hammer_methods/profiles.png"
  [handoff_refresh]="--reference rot --profile handoff_refresh/profiles.png"
  [handoff_drawer_1024]="--reference rot_paper"
  [new_tasks_bc_vs_rot]=""
  [successor_rewards]="--reference rot --profile successor_rewards/profiles.png"
)
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=("${!OPTS[@]}")
for s in "${studies[@]}"; do
  # shellcheck disable=SC2086  # the options split on spaces
  plot "$s" ${OPTS[$s]}
done
