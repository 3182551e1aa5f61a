# The 2D toy task of the paper's Sec. 3 / Fig. 2 (state observations; pixels render a map).
# Every key's type, doc and bound: rot/envs/suites.py (SuiteSettings), this file's schema.
defaults:
  - suite_schema
  - _self_

_target_: rot.envs.suites.Particle
name: particle
action_repeat: 1
frame_stack: 3
img_size: 84
strict_success_steps: 1
success_at_end: false
has_success: true
ot_scale_factor: 10       # c of the OT reward scale rules (rewarder.scale_factor): "nothing happened" scores -c
