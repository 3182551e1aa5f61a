name: button_press_topdown
suite: metaworld
env_name: button-press-topdown-v3
episode_frames: 125   # physics steps per episode (paper Appendix D)
camera: corner
num_train_frames: 1000000   # the paper's budget (Appendix D, Table 2)
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (2022 code: medium tasks, Meta-World)
