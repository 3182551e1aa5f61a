# Evaluate a checkpoint (a run's checkpoints/<frame>, checkpoints/last, or a bc.pt).
# The keys' types, defaults and docs: rot/run_settings.py's EvalSettings (this file's schema).
defaults:
  - eval_schema
  - _self_

hydra:
  run:
    dir: runs/eval/${now:%Y%m%d_%H%M%S}
  job:
    chdir: false
