# Demos in and out of Minari (rot/data/minari_io.py; the optional extra: pip install -e '.[minari]'):
#   python scripts/import_minari.py dataset=<local id or path> suite=gymnasium task=hopper
#   python scripts/export_minari.py dataset=<new id> suite=gymnasium task=hopper
# Local datasets only (MINARI_DATASETS_PATH, default ~/.minari/datasets): nothing is downloaded.
# The keys' types, defaults and docs: rot/run_settings.py's MinariSettings (this file's schema).
defaults:
  - minari_schema
  - suite: gymnasium
  - task: hopper
  - override hydra/job_logging: stdout   # no <script>.log in the working directory
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
