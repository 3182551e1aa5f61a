# RESULTS 7.9: the OT target refreshed every 20000 frames vs never, 3 tasks x 5 seeds, 50k frames
# (handoff_refresh/NOTES.md); ran by OUT=runs/bench/handoff_matrix CODE=<worktree at ad3d94a>
# TASKS=drawer_close,hammer,button_press_topdown METHODS=rot
# EXTRA="rewarder.target_update_frames=null" bash benchmarks/handoff_sweep.sh.
name: handoff_refresh
code: ad3d94a              # rot_norefresh; the rot arm is handoff_matrix's runs
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, button_press_topdown]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at ad3d94a
arms:
  rot: [method=rot]
  rot_norefresh: [method=rot, rewarder.target_update_frames=null]
report: [--reference, rot, --profile, profiles.png]
notes: >-
  Reuses runs: the rot arm (a refresh every 20000 frames) is handoff_matrix's rot runs of the same
  tasks and seeds (at 2fefb42/ff98844); only rot_norefresh ran for this study, at ad3d94a, with
  OUT=runs/bench/handoff_matrix (--out runs/bench/handoff_matrix shares that folder).
