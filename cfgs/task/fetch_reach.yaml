name: fetch_reach
suite: fetch
env_id: FetchReach-v4
episode_frames: 50          # env steps per episode (25 agent steps at action repeat 2)
goal: [1.45, 0.85, 0.60]    # fixed for every episode (the paper fixed the goal per task)
start_jitter_steps: 5       # random gripper moves before each episode (Reach's own start is fixed)
camera: {distance: 1.0, azimuth: 150.0, elevation: -25.0, lookat: [1.3, 0.75, 0.45]}
num_train_frames: 1500000   # the paper's budget (Appendix D, Table 2)
stddev_schedule_drq: linear(1.0,0.1,100000)   # method=drqv2 exploration (2022 code: easy tasks)
