# Evaluate a checkpoint (a run's checkpoints/<frame>, checkpoints/last, or a bc.pt).
checkpoint: ???
num_eval_episodes: 20
device: auto
seed: null              # default: the checkpoint's eval seed (seed + eval_seed_offset)
save_video: false
debug: false            # true: a user error raises with its traceback (default: one line)

hydra:
  run:
    dir: runs/eval/${now:%Y%m%d_%H%M%S}
  job:
    chdir: false
