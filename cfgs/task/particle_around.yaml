# Paper Fig. 2: from the top-left to the bottom-right around a round obstacle; one scripted demo.
name: particle_around
suite: particle
episode_frames: 60
start: [0.1, 0.9]
goal: [0.9, 0.1]
start_noise: 0.1       # starts drawn within ±0.1 of start (the demo: collected with 0)
obstacle: [0.5, 0.5, 0.3]
step_size: 0.05
goal_radius: 0.05
num_train_frames: 20000   # a toy: BC, BC+OT and ROT each take a minute or two
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (2022 code: medium tasks, Meta-World)
