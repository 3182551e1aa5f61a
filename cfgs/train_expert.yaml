# Train a state-based expert with the task reward (DrQ-v2: method=drqv2, features), for suites
# without scripted experts (DMC). Then: python scripts/collect_demos.py suite=dmc task=<task>
defaults:
  - train_rot
  - override method: drqv2
  - _self_

obs_type: features
num_train_frames: 300000
num_seed_frames: 4000          # DrQ-v2's
eval_every_frames: 20000
num_eval_episodes: 5
agent:
  hidden_dim: 256              # a state-based expert needs no more; 4x+ cheaper on a CPU
  stddev_schedule: linear(1.0,0.1,100000)   # DrQ-v2's schedule for its easy tasks
# where the trained agent goes; collect_demos reads it with expert=trained
expert_path: ${weights_dir}/experts/${suite.name}_${task.name}/expert.pt

hydra:
  run:
    dir: runs/train_expert/${suite.name}_${task.name}/${now:%Y%m%d_%H%M%S}_s${seed}
