# RESULTS 7.8: the method comparison on hammer, 5 seeds, 50k frames (handoff_hammer_methods/NOTES.md);
# ran by OUT=runs/bench/handoff_matrix CODE=<worktree at ad3d94a> TASKS=hammer
# METHODS=rdac,ot,dac,fixed_schedule bash benchmarks/handoff_sweep.sh.
name: handoff_hammer_methods
code: ad3d94a              # rdac, ot, dac, fixed_schedule; rot and rot_paper are handoff_matrix's
suite: metaworld
obs_type: features
tasks: [hammer]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at ad3d94a
arms:
  rot: [method=rot]
  rot_paper: [method=rot_paper]
  rdac: [method=rdac]
  ot: [method=ot]
  dac: [method=dac]
  fixed_schedule: [method=fixed_schedule]
report: [--reference, rot_paper, --profile, profiles.png]
notes: >-
  Reuses runs: rot and rot_paper are handoff_matrix's hammer runs (at 2fefb42/ff98844); the four
  other methods ran for this study at ad3d94a with OUT=runs/bench/handoff_matrix (--out
  runs/bench/handoff_matrix shares that folder). Today's rot_paper (since 164df0f) also sets
  expert_batch_size=128 and rewarder.scale_counts_first_obs=true.
