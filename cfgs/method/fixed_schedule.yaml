# @package _global_
# Finetune with a fixed schedule: BC init, OT reward, lambda from regularizer.schedule (cfgs/regularizer/linear.yaml).
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: linear

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
