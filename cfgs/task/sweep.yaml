name: sweep
suite: metaworld
env_name: sweep-v3
episode_frames: 125   # physics steps: the scripted expert succeeds within it on 50/50 variations (benchmarks/metaworld_tasks.py)
camera: corner
num_train_frames: 1000000   # the paper's Meta-World budget
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (2022 code: Meta-World)
