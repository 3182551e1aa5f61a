# Meta-World v3 (paper Appendix D): action repeat 2, 84x84 pixels, frame stack 3.
# Every key's type, doc and bound: rot/envs/suites.py (SuiteSettings), this file's schema.
defaults:
  - suite_schema
  - _self_

_target_: rot.envs.suites.MetaWorld
name: metaworld
action_repeat: 2
frame_stack: 3
img_size: 84
strict_success_steps: 10   # the 2022 ROT code's criterion: success on more than 10 agent steps
success_at_end: false     # an episode succeeds if any step does (Meta-World's convention)
has_success: true
ot_scale_factor: 10       # c of the OT reward scale rules (rewarder.scale_factor): "nothing happened" scores -c
