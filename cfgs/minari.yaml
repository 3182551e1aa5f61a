# Demos in and out of Minari (rot/data/minari_io.py; the optional extra: pip install -e '.[minari]'):
#   python scripts/import_minari.py dataset=<local id or path> suite=gymnasium task=hopper
#   python scripts/export_minari.py dataset=<new id> suite=gymnasium task=hopper
# Local datasets only (MINARI_DATASETS_PATH, default ~/.minari/datasets): nothing is downloaded.
defaults:
  - suite: gymnasium
  - task: hopper
  - _self_

dataset: ???            # import: a local dataset id or path; export: the new dataset's id
demo_dir: expert_demos  # as training reads them (cfgs/common.yaml)
demo_path: null         # default: <demo_dir>/<suite>/<task>/demos.npz (import writes, export reads)
debug: false            # true: a user error raises with its traceback (default: one line)

hydra:
  run:
    dir: .
  output_subdir: null
