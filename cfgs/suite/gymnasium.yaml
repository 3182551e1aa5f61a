# Any registered Gymnasium env (rot/envs/gymnasium_suite.py): task=gymnasium task.env_id=<id>, or a
# named task (cfgs/task/hopper.yaml, point_maze.yaml). Action repeat 1: gymnasium's MuJoCo envs
# already skip frames (Hopper: 4 physics steps per env step), and their step limits count env steps.
# Every key's type, doc and bound: rot/envs/suites.py (SuiteSettings), this file's schema.
defaults:
  - suite_schema
  - _self_

_target_: rot.envs.suites.Gymnasium
name: gymnasium
action_repeat: 1
frame_stack: 3
img_size: 84
strict_success_steps: 10
success_at_end: false
has_success: false        # most gymnasium envs report none: demos are kept by return; a goal env
                          # with info["is_success"] (Fetch) or info["success"] (mazes) may set
                          # suite.has_success=true (collect_demos.py says so in a note: line)
ot_scale_factor: 10       # c of the OT reward scale rules (rewarder.scale_factor)
