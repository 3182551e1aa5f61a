# RESULTS 1, 1b: BC alone vs ROT on drawer_close, features, 1 demo (drawer_close_features/NOTES.md);
# ran by benchmarks/drawer_close_rot.sh 1 2 3 (one pretrain_bc then one train_rot per seed; retired,
# `git show dc75bcb:benchmarks/drawer_close_rot.sh`); rerun today: python -m rot.launch.study run
# drawer_close_features.
name: drawer_close_features
code: null                 # no commit given
suite: metaworld
obs_type: features
tasks: [drawer_close]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=1, device=cpu, num_eval_episodes=20, eval_every_frames=5000]   # hidden 1024
arms:
  rot_paper: [method=rot_paper]
report: [--ours, rot_paper]
notes: >-
  The runs predate the default's change: they ran as the default method of the time (`rot`, the
  paper's), renamed rot_paper by tidy_results.py --rename rot=rot_paper; today's rot_paper also
  sets expert_batch_size=128 and rewarder.scale_counts_first_obs=true, which these runs did not
  have. The `bc` group of evals.csv is each run's frame-0 eval (the BC checkpoint), not an arm.
  Single runs with hydra.run.dir=runs/bench/drawer_close_features/rot_s<seed> and the BC
  weights in the default weights_dir, not a multirun.
