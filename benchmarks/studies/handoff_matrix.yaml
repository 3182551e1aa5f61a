# RESULTS 7.4, 7.5: the 7 shipped Meta-World tasks x 5 seeds, 50k frames, rot vs rot_paper
# (handoff_matrix/NOTES.md); ran by OUT=runs/bench/handoff_matrix bash benchmarks/handoff_sweep.sh.
name: handoff_matrix
code: null                 # four commits, by task (notes)
suite: metaworld
obs_type: features
tasks: [bin_picking, button_press_topdown, door_open, door_unlock, drawer_close, drawer_open, hammer]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at those commits
arms:
  rot_paper: [method=rot_paper]
  rot: [method=rot]
report: [--reference, rot_paper, --profile, profiles.png]
notes: >-
  The tasks ran at different commits over two sessions: door_open at 0f56be4; drawer_close,
  hammer and button_press_topdown at 2fefb42/ff98844; bin_picking, drawer_open and door_unlock at
  e20da7f (rot and rot_paper are the same at all four). Today's rot_paper (since 164df0f) also
  sets expert_batch_size=128 and rewarder.scale_counts_first_obs=true; then it did not. Its run
  folder runs/bench/handoff_matrix/sweep also holds handoff_levers', handoff_hammer_methods' and
  handoff_refresh's runs (tidy_results.py --only picked this study's).
