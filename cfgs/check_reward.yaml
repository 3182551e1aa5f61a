# Does the run's reward rank behaviour the way the task does, at ROT's start? A run's config, as
# cfgs/train_rot.yaml composes it (every override of a run applies: method=, rewarder=, ...), and
# the check_* keys. Their types, defaults and docs: rot/run_settings.py's RewardCheckSettings
# (this file's schema; it extends train_rot's).
defaults:
  - check_reward_schema
  - common
  - suite: metaworld
  - task: drawer_close
  - agent: ddpg
  - rewarder: sinkhorn_cosine
  - regularizer: qfilter
  - discount_schedule: constant
  - _self_
  - method: rot

# train_rot.yaml's interpolations
num_train_frames: ${task.num_train_frames}
expert_batch_size: ${batch_size}
nstep: ${oc.select:task.nstep,3}

hydra:
  run:
    dir: runs/check_reward/${suite.name}_${task.name}_${obs_type}/${now:%Y%m%d_%H%M%S}_${hydra:runtime.choices.method}_s${seed}
  job:
    chdir: false
