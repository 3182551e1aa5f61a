# @package _global_
# OT+BC Reg.: random init, Sinkhorn OT reward, soft Q-filtered BC term (the BC checkpoint is
# only the filter's reference policy); exploration as OT, since the policy starts random.
# A method preset sets only these keys; override any of them after it on the command line.
defaults:
  - override /rewarder: sinkhorn_cosine
  - override /regularizer: qfilter

load_bc: false
agent:
  num_expl_steps: 2000
  stddev_schedule: linear(1.0,0.1,500000)
