# gymnasium's Hopper-v5 (MuJoCo): 1000 env steps, no early termination (terminate_when_unhealthy
# false: every episode has the same length, as DMC's), the model's tracking camera.
name: hopper
suite: gymnasium
env_id: Hopper-v5
episode_frames: 1000
camera: track
obs_keys: null
make_kwargs: {terminate_when_unhealthy: false}
num_train_frames: 1000000
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (DrQ-v2's medium tasks)
