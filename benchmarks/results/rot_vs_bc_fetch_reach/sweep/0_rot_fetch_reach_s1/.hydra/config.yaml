seed: 1
device: cpu
obs_type: features
num_demos: 50
demo_dir: expert_demos
demo_path: null
weights_dir: runs/bench/rot_vs_bc_fetch_reach/weights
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
  name: fetch
  action_repeat: 2
  frame_stack: 3
  img_size: 84
  strict_success_steps: 10
  success_at_end: true
  has_success: true
task:
  name: fetch_reach
  suite: fetch
  env_id: FetchReach-v4
  episode_frames: 50
  goal:
  - 1.45
  - 0.85
  - 0.6
  start_jitter_steps: 5
  camera:
    distance: 1.0
    azimuth: 150.0
    elevation: -25.0
    lookat:
    - 1.3
    - 0.75
    - 0.45
  num_train_frames: 1500000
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
  cost: cosine
  epsilon: 0.01
  num_iters: 100
  scale: 1.0
  auto_scale: true
  scale_factor: 10
  target_update_frames: 20000
  encode_batch_size: 512
load_bc: true
num_train_frames: 30000
num_seed_frames: 12000
critic_warmup_frames: 0
agent_update_every_steps: 2
expert_batch_size: ${batch_size}
eval_every_frames: 2500
save_every_frames: 10000
log_every_frames: 2000
replay_buffer_size: 150000
nstep: ${oc.select:task.nstep,3}
discount: 0.99
pretrain_missing_bc: false
