seed: 1
device: cpu
obs_type: features
num_demos: 1
demo_dir: expert_demos
demo_path: null
weights_dir: runs/bench/particle/weights
bc_checkpoint: null
eval_seed_offset: 1000
eval_variation_seed: null
num_eval_episodes: 20
save_video: false
use_tensorboard: false
batch_size: ${oc.select:task.batch_size,256}
bc_regularize: true
bc_weight_type: qfilter
suite:
  name: particle
  action_repeat: 1
  frame_stack: 3
  img_size: 84
  strict_success_steps: 1
  success_at_end: false
  has_success: true
task:
  name: particle_around
  suite: particle
  episode_frames: 60
  start:
  - 0.1
  - 0.9
  goal:
  - 0.9
  - 0.1
  start_noise: 0.1
  obstacle:
  - 0.5
  - 0.5
  - 0.3
  step_size: 0.05
  goal_radius: 0.05
  num_train_frames: 20000
agent:
  _target_: rot.agents.DDPGAgent
  lr: 0.0001
  feature_dim: 50
  hidden_dim: 256
  critic_target_tau: 0.01
  num_expl_steps: 0
  stddev_schedule: 0.1
  stddev_clip: 0.3
  augmentation_pad: 4
  bc:
    regularize: ${bc_regularize}
    weight_type: ${bc_weight_type}
    alpha: 0.03
    loss: gaussian_nll
    sigma: 0.1
    linear_schedule: linear(1.0,0.0,10000)
rewarder:
  _target_: rot.rewarders.OTRewarder
  cost: euclidean
  epsilon: 0.01
  num_iters: 100
  scale: 1.0
  auto_scale: true
  scale_factor: 10
  target_update_frames: 20000
  encode_batch_size: 512
load_bc: true
num_train_frames: 20000
num_seed_frames: 2000
critic_warmup_frames: 0
agent_update_every_steps: 2
expert_batch_size: ${batch_size}
eval_every_frames: 2000
save_every_frames: 10000
log_every_frames: 2000
replay_buffer_size: 150000
resume: auto
keep_episodes: true
nstep: ${oc.select:task.nstep,3}
discount: 0.99
pretrain_missing_bc: false
