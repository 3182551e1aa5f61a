name: door_unlock
suite: metaworld
env_name: door-unlock-v3
episode_frames: 125   # physics steps per episode (paper Appendix D)
camera: corner
num_train_frames: 1000000   # the paper's budget (Appendix D, Table 2)
