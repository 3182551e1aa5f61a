# @package _global_
# Finetune with a fixed schedule: BC init, OT reward, lambda from agent.bc.linear_schedule.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine

load_bc: true
bc_regularize: true
bc_weight_type: linear
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
