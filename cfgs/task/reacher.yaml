# gymnasium's Reacher-v5 (MuJoCo): a two-link arm puts its fingertip on a target drawn in a disc of
# radius 0.2; 50 env steps, no success signal (the score is the return: minus the distance, minus
# |a|^2, a step); a scripted expert (rot/envs/gymnasium_experts.py: reacher_action); a free
# camera looking down on the arena.
name: reacher
suite: gymnasium
env_id: Reacher-v5
episode_frames: 50
camera: {distance: 0.7, azimuth: 90.0, elevation: -90.0, lookat: [0.0, 0.0, 0.0]}
obs_keys: null
make_kwargs: {}
num_train_frames: 100000
stddev_schedule_drq: linear(1.0,0.1,100000)   # method=drqv2 exploration (DrQ-v2: reacher_easy is easy)
