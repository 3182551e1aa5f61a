# Expert demos: the suite's scripted experts (Meta-World, Fetch, particle), or a trained expert
# (DMC: scripts/train_expert.py, then expert=trained or expert=<path>).
defaults:
  - suite: metaworld
  - task: drawer_close
  - _self_

num_demos: 10
seed: 0                 # episode i is collected with env seed (seed + i)
max_attempts: 100
expert: scripted        # scripted | trained (the train_expert default path) | <expert.pt path>
min_return: null        # keep only demos with at least this return (DMC: the expert's quality)
weights_dir: weights
expert_path: ${weights_dir}/experts/${suite.name}_${task.name}/expert.pt   # expert=trained
record_pixels: false    # states are always stored; pixels are rendered from them on use
demo_dir: expert_demos  # as training reads them (cfgs/common.yaml)
demo_path: null         # default: <demo_dir>/<suite>/<task>/demos.npz
debug: false            # true: a user error raises with its traceback (default: one line)

hydra:
  run:
    dir: runs/collect_demos/${suite.name}_${task.name}/${now:%Y%m%d_%H%M%S}
  output_subdir: null
  job:
    chdir: false
