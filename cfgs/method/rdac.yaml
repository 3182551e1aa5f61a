# @package _global_
# RDAC (paper Sec. 5): DAC's discriminator reward with ROT's BC init and soft Q-filtered BC term.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: dac
  - override /regularizer: qfilter

load_bc: true
agent:
  num_expl_steps: 0
  stddev_schedule: 0.1
