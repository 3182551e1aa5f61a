name: fetch_pick_and_place
suite: fetch
env_id: FetchPickAndPlace-v4
episode_frames: 50          # env steps per episode (25 agent steps at action repeat 2)
goal: [1.40, 0.85, 0.60]    # in the air, fixed; the block's start is randomized by the env
start_jitter_steps: 0
camera: {distance: 1.0, azimuth: 150.0, elevation: -25.0, lookat: [1.3, 0.75, 0.45]}
num_train_frames: 1500000   # the paper's budget (Appendix D, Table 2)
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (2022 code: medium tasks, Meta-World)
