# gymnasium-robotics' PointMaze_UMaze-v3: a goal env (Dict observations: observation + desired_goal),
# success from info["success"], 300 steps, a free camera over the maze.
name: point_maze
suite: gymnasium
env_id: PointMaze_UMaze-v3
episode_frames: 300
camera: {distance: 9.0, azimuth: 90.0, elevation: -90.0, lookat: [0.0, 0.0, 0.0]}
obs_keys: null
make_kwargs: {continuing_task: false}
num_train_frames: 500000
stddev_schedule_drq: linear(1.0,0.1,500000)   # method=drqv2 exploration (DrQ-v2's medium tasks)
