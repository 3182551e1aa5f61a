# @package _global_
# ROT (paper Sec. 4): BC init, Sinkhorn OT reward, soft Q-filtered BC regularizer.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: qfilter

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
