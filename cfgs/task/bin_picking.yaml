name: bin_picking
suite: metaworld
env_name: bin-picking-v3
episode_frames: 175   # physics steps per episode (paper Appendix D)
camera: corner
