# Any registered Gymnasium env: suite=gymnasium task=gymnasium task.env_id=<id> (rot/envs/suites.py:
# Gymnasium). Its name (the demos' and weights' folder) is its id.
name: ${oc.select:task.env_id,gymnasium}   # the id (gymnasium while it is not given yet)
suite: gymnasium
env_id: ???               # e.g. Hopper-v5, HalfCheetah-v5, PointMaze_UMaze-v3
episode_frames: null      # null: the env spec's max_episode_steps
camera: null              # a MuJoCo camera name or id, or {distance, azimuth, elevation, lookat};
                          # null: MuJoCo's default free camera (fixed: not the env's own view)
obs_keys: null            # a Dict observation's keys to concatenate; null: observation +
                          # desired_goal (+ achieved_goal between them where the observation
                          # leaves it out: AntMaze), else every key sorted
make_kwargs: {}           # passed to gymnasium.make
num_train_frames: 1000000
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (DrQ-v2's medium tasks)
