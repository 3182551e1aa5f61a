# Issue 29: ROT on a Gymnasium env the project has no adapter for, through the generic suite:
# gymnasium-robotics' PointMaze_UMaze-v3 (features), 10 scripted demos (shipped), 3 seeds; the BC
# start is each run's frame-0 eval (the sweep pretrains the BC checkpoints). Results: RESULTS 11.2.
name: gymnasium_point_maze
code: 6a5dad3              # the generic suite (with both reviews' fixes), the maze expert and its demos
suite: gymnasium
obs_type: features
tasks: [point_maze]
seeds: [1, 2, 3]
frames: 100000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         save_every_frames=10000, suite.has_success=true]
arms:
  rot: [method=rot]
  ot: [method=ot]
report: [--reference, rot, --above-start, --per-task-ci]   # 3 seeds: P is descriptive
notes: >-
  Issue 29, run 2026-12-24: the first study of the generic Gymnasium suite. Run with
  `git worktree add ../wt_6a5dad3 6a5dad3 && python -m rot.launch.study run gymnasium_point_maze
  --code ../wt_6a5dad3 --jobs 2 --tidy`; suite.has_success=true: the maze reports info["success"].
  Before any run, a look at the BC start (not a result: HEAD 4a317eb, seed 1, 10 demos, hidden
  256, 2000 BC steps, 20 eval episodes): success 0.70 at step 1000, 0.60 at step 2000, so there is
  room above it.
