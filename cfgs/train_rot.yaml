# Phase 2: ROT finetuning (paper Algorithm 1). Defaults follow the paper's Table 1.
defaults:
  - train_rot_schema
  - common
  - suite: metaworld
  - task: drawer_close
  - agent: ddpg
  - rewarder: sinkhorn_cosine
  - regularizer: qfilter      # the actor loss's BC term: none | qfilter | linear | fixed
  - discount_schedule: constant   # the n-step discount: constant | ads (progress-based)
  - _self_
  - method: rot               # a preset of the keys below (cfgs/method/): rot, ot, bc_ot, ...

# The run's own keys: their types, defaults and docs are rot/run_settings.py's TrainSettings
# (this file's schema); here only the interpolations.
num_train_frames: ${task.num_train_frames}   # the paper's budget per task (cfgs/task)
expert_batch_size: ${batch_size}   # the 2022 code: batch_size // 2 (method=rot_paper)
nstep: ${oc.select:task.nstep,3}             # Walker tasks: 1 (paper)

hydra:
  callbacks:
    slurm_sweep:              # hydra/launcher=slurm: one obs_type per sweep; without
      _target_: rot.launch.slurm.SlurmSweep   # accounting, job states from scontrol (runs first)
    bc_checkpoints:           # multirun: check (or make) the BC checkpoints the jobs need first
      _target_: rot.launch.sweep.BCCheckpoints
      pretrain_missing: ${pretrain_missing_bc}
  run:
    dir: runs/train_rot/${suite.name}_${task.name}_${obs_type}/${now:%Y%m%d_%H%M%S}_${hydra:runtime.choices.method}_s${seed}
  sweep:
    dir: runs/multirun/${now:%Y%m%d_%H%M%S}
    subdir: ${hydra.job.num}_${hydra:runtime.choices.method}_${task.name}_s${seed}
  job:
    chdir: false
  output_subdir: null         # the run writes .hydra/ itself: once it holds its dir and is built
