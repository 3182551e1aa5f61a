name: hammer
suite: metaworld
env_name: hammer-v3
episode_frames: 125   # physics steps per episode (paper Appendix D)
camera: corner3   # as the 2022 ROT code
num_train_frames: 1000000   # the paper's budget (Appendix D, Table 2)
