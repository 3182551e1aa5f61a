# @package _global_
# ROT as the paper and the 2022 code: BC init, Sinkhorn OT reward with the scale taken from the
# first episode (10 / |its return|, o_0's reward counted as the 2022 train.py does), target features
# refreshed every 20000 frames, soft Q-filtered BC term on the demo only with an expert batch of
# batch_size // 2, no Q normalization. Reproduce the paper with this preset.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: qfilter

load_bc: true
expert_batch_size: 128        # the 2022 code's batch_size // 2 of Table 1's 256 (Walker's 512: set 256)
rewarder:
  scale_rule: first_episode
  scale_factor: 10
  scale_cap: null
  scale_counts_first_obs: true
  target_update_frames: 20000
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
  normalize_q: false
  conservative_weight: 0.0
regularizer:
  policy_reg: 0.0
  margin: 0.0
  spread: 0.0
