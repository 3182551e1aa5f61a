# Phase 1: BC pretraining of encoder + actor (paper Eq. 1).
defaults:
  - common
  - suite: metaworld
  - task: drawer_close
  - agent: ddpg
  - _self_

bc_steps: 2000
eval_every_steps: 1000
log_every_steps: 100

hydra:
  callbacks:
    slurm_sweep:              # hydra/launcher=slurm: one obs_type per sweep; without
      _target_: rot.launch.slurm.SlurmSweep   # accounting, job states from scontrol
  run:
    dir: runs/pretrain_bc/${suite.name}_${task.name}_${obs_type}/${now:%Y%m%d_%H%M%S}_s${seed}
  job:
    chdir: false
