# Shell pieces the study drivers share (benchmarks/paper_table.sh, benchmarks/levers_pilot.sh):
# source it after setting PY, CODE, COMMON (the overrides every run shares), WEIGHTS and OUT.

pretrain_missing_bc() {  # "tasks" "seeds": BC checkpoints for each (task, seed) not in $WEIGHTS
  local task seed
  for task in $1; do
    for seed in $2; do
      if [ ! -f "$WEIGHTS/metaworld_features/$task/seed$seed/bc.pt" ]; then
        # shellcheck disable=SC2086  # COMMON: overrides split on spaces
        $PY "$CODE/scripts/pretrain_bc.py" $COMMON task="$task" \
            seed="$seed" hydra.run.dir="$OUT/bc/${task}_s$seed" > "$OUT/logs/bc_${task}_s$seed.log" 2>&1
      fi
    done
  done
}

kept() {  # group task seed: is the run done in $KEEP (a committed tidy evals.csv)?
  [ -n "${KEEP:-}" ] && [ -f "$KEEP" ] && python3 -c 'import csv, sys
want = tuple(sys.argv[2:])
rows = csv.DictReader(open(sys.argv[1]))
sys.exit(0 if any((r["group"], r["task"], r["seed"]) == want for r in rows) else 1)' "$KEEP" "$@"
}
