# Expert demos from the suite's scripted experts.
defaults:
  - suite: metaworld
  - task: drawer_close
  - _self_

num_demos: 10
seed: 0                 # episode i is collected with env seed (seed + i)
max_attempts: 100
record_pixels: true
out: null               # default: expert_demos/<suite>/<task>/demos.npz

hydra:
  run:
    dir: runs/collect_demos/${suite.name}_${task.name}/${now:%Y%m%d_%H%M%S}
  output_subdir: null
  job:
    chdir: false
