# Local parallel sweeps through joblib: python scripts/train_rot.py -m hydra/launcher=local seed=1,2
# Each job uses torch's threads: on a small CPU keep n_jobs x threads <= cores.
defaults:
  - joblib

n_jobs: 2
