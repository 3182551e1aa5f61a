# Phase 2: ROT finetuning (paper Algorithm 1). Defaults follow the paper's Table 1.
defaults:
  - common
  - suite: metaworld
  - task: drawer_close
  - agent: ddpg
  - rewarder: sinkhorn_cosine
  - regularizer: qfilter      # the actor loss's BC term: none | qfilter | linear | fixed
  - discount_schedule: constant   # the n-step discount: constant | ads (progress-based)
  - _self_
  - method: rot               # a preset of the keys below (cfgs/method/): rot, ot, bc_ot, ...

load_bc: true
num_train_frames: ${task.num_train_frames}   # the paper's budget per task (cfgs/task)
num_seed_frames: 12000        # no updates before this (the BC policy acts, with exploration noise)
critic_warmup_frames: 0       # critic-only updates over the last this-many seed frames
agent_update_every_steps: 2
update_repeat: 1              # agent updates each time one is due: update-to-data ratio update_repeat / agent_update_every_steps
expert_batch_size: ${batch_size}   # expert (obs, action) pairs per BC term (2022 code: batch_size // 2)
eval_every_frames: 5000
num_eval_episodes: 50         # every eval plays the same 50 fixed episodes: flat until the first update
# Dense evals around the handoff (rot/training/eval_schedule.py): every dense_eval_every_frames frames for the
# first dense_eval_frames frames after num_seed_frames (an update is every 4 frames); 0: off
dense_eval_every_frames: 0
dense_eval_frames: 8000
# Early stop: the run ends once early_stop_evals consecutive regular evals have
# early_stop_metric >= early_stop_threshold (null: never); the first of them is its frames to target
early_stop_threshold: null
early_stop_metric: eval/success_rate
early_stop_evals: 3
save_every_frames: 10000
log_every_frames: 2000
trace_updates: 0              # > 0: every metric of the first this-many updates in trace.csv
replay_buffer_size: 150000
# A killed run continues from its last checkpoint (rot/training/resume.py). auto: when hydra.run.dir already
# holds a checkpoint (rerun the same command); true: also the newest earlier run of this
# method/seed next to the new run dir; false: never (a used run dir is refused).
resume: auto
keep_episodes: true           # replay episodes on disk (<run_dir>/episodes), so resume is exact
nstep: ${oc.select:task.nstep,3}             # Walker tasks: 1 (paper)
discount: 0.99                # discount_schedule=ads sets its own from the agent's progress

# Multirun: before any job starts, the BC checkpoints the jobs need are checked for (rot/launch/sweep.py);
# true pretrains the missing ones first (BC-only keys from the sweep: +bc_steps=500).
pretrain_missing_bc: false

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
