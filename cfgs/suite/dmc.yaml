# DeepMind Control (paper Appendix D, DrQ-v2 conventions): action repeat 2, 84x84, frame stack 3.
# Every key's type, doc and bound: rot/envs/suites.py (SuiteSettings), this file's schema.
defaults:
  - suite_schema
  - _self_

_target_: rot.envs.suites.DMC
name: dmc
action_repeat: 2
frame_stack: 3
img_size: 84
strict_success_steps: 10   # DMC has no success signal: success_rate stays 0, use episode_reward
success_at_end: false
has_success: false         # demos are kept by return (collect_demos min_return), not success
ot_scale_factor: 25       # c of the OT reward scale rules: 10 under-scales 500-step DMC episodes (benchmarks/RESULTS.md 7.11)
