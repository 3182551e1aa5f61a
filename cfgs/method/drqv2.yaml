# @package _global_
# DrQ-v2 (RL with the environment reward): random init, no BC term, DrQ-v2 exploration.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: env
  - override /regularizer: none

load_bc: false
agent:
  num_expl_steps: 2000
  stddev_schedule: ${task.stddev_schedule_drq}   # per task, as the 2022 code (cfgs/task)
