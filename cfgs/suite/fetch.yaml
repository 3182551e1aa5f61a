# gymnasium-robotics Fetch (v4): action repeat 2, 84x84, frame stack 3; success = the episode's end.
# Every key's type, doc and bound: rot/envs/suites.py (SuiteSettings), this file's schema.
defaults:
  - suite_schema
  - _self_

_target_: rot.envs.suites.Fetch
name: fetch
action_repeat: 2
frame_stack: 3
img_size: 84
strict_success_steps: 10
success_at_end: true       # info['is_success'] at the last step counts (paper)
has_success: true
ot_scale_factor: 10       # c of the OT reward scale rules (rewarder.scale_factor): "nothing happened" scores -c
