# RESULTS 8.3: BC vs ROT (the default) on four of the new tasks, 3 seeds (new_tasks_bc_vs_rot/NOTES.md);
# ran by OUT=runs/bench/new_tasks CODE=<worktree at c0bdcbb> TASKS=basketball,door_lock,lever_pull,
# stick_push METHODS=rot SEEDS=1,2,3 bash benchmarks/handoff_sweep.sh.
name: new_tasks_bc_vs_rot
code: c0bdcbb              # the task configs and demos of 8.2
suite: metaworld
obs_type: features
tasks: [basketball, door_lock, lever_pull, stick_push]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at c0bdcbb
arms:
  rot: [method=rot]
report: []                 # plot.py's defaults
notes: >-
  The runs' folder was runs/bench/new_tasks (--out runs/bench/new_tasks), not the runner's
  default runs/bench/new_tasks_bc_vs_rot. BC is each run's frame-0 eval.
