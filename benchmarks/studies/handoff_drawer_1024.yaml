# RESULTS 7.10: drawer_close at the paper's size (hidden 1024), 5 seeds, the 20k-frame target
# (handoff_drawer_1024/NOTES.md); ran by OUT=runs/bench/handoff_drawer_1024 CODE=<worktree at ad3d94a>
# TASKS=drawer_close HIDDEN=1024 FRAMES=20000 bash benchmarks/handoff_sweep.sh.
name: handoff_drawer_1024
code: ad3d94a
suite: metaworld
obs_type: features
tasks: [drawer_close]
seeds: [1, 2, 3, 4, 5]
frames: 20000
common: [num_demos=1, device=cpu, agent.hidden_dim=1024, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at ad3d94a
arms:
  rot_paper: [method=rot_paper]
  rot: [method=rot]
report: [--reference, rot_paper]
notes: >-
  Started with FRAMES=30000 and cut to 20000 after the first pair: the seed-1 pair ran with
  num_train_frames=30000 and its last eval is the one at 20000 (the other seeds' at 20034).
  Today's rot_paper (since 164df0f) also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true; at ad3d94a it did not.
