# @package _global_
# BC+OT: BC init, Sinkhorn OT reward, no BC term (shows the forgetting).
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: none

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
