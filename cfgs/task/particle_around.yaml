# Paper Fig. 2: from the top-left to the bottom-right around a round obstacle; one scripted demo.
name: particle_around
suite: particle
episode_frames: 60
start: [0.1, 0.9]
goal: [0.9, 0.1]
start_noise: 0.0       # training/eval starts; the figure also starts off the demo (plot script)
obstacle: [0.5, 0.5, 0.3]
step_size: 0.05
goal_radius: 0.05
