# @package _global_
# Demo-DrQ-v2: BC init, environment reward, soft Q-filtered BC term.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: env
  - override /regularizer: qfilter

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
