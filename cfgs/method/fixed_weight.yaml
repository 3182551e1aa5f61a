# @package _global_
# Finetune with a fixed weight: BC init, OT reward, actor loss -Q + alpha * BC (no filter).
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: fixed

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
