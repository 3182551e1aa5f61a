# @package _global_
# DAC: random init, discriminator reward, no BC term (Table 1 exploration for DAC).
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: dac
  - override /regularizer: none

load_bc: false
agent:
  num_expl_steps: 2000
  stddev_schedule: linear(1.0,0.1,500000)
