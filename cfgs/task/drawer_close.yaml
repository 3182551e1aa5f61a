name: drawer_close
suite: metaworld
env_name: drawer-close-v3
episode_frames: 125   # physics steps per episode (paper Appendix D)
camera: corner
