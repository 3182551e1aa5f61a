# @package _global_
# OT / SIL: random init, Sinkhorn OT reward, no BC term (Table 1 exploration for OT).
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: none

load_bc: false
agent:
  num_expl_steps: 2000
  stddev_schedule: linear(1.0,0.1,500000)
