name: finger_spin
suite: dmc
domain: finger
task: spin
episode_frames: 1000   # physics steps per episode (500 agent steps at action repeat 2)
camera: 0             # DrQ-v2: camera 0, camera 2 for quadruped
num_train_frames: 2000000   # the paper's budget (Appendix D, Table 2)
stddev_schedule_drq: linear(1.0,0.1,100000)   # method=drqv2 exploration (2022 code: easy tasks)
