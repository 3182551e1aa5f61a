# Phase 1: BC pretraining of encoder + actor (paper Eq. 1).
defaults:
  - pretrain_bc_schema   # rot/run_settings.py: BCRunSettings (bc_steps, eval_every_steps, ...)
  - common
  - suite: metaworld
  - task: drawer_close
  - agent: ddpg
  - _self_

hydra:
  callbacks:
    slurm_sweep:              # hydra/launcher=slurm: one obs_type per sweep; without
      _target_: rot.launch.slurm.SlurmSweep   # accounting, job states from scontrol
  run:
    dir: runs/pretrain_bc/${suite.name}_${task.name}_${obs_type}/${now:%Y%m%d_%H%M%S}_s${seed}
  job:
    chdir: false
