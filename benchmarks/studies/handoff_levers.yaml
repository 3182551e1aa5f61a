# RESULTS 7.7: three more levers at 50k frames, 3 tasks x seeds 1-3, against 7.5's rot and rot_paper
# runs (handoff_levers/NOTES.md); ran by three handoff_sweep.sh commands (METHODS=rot, one EXTRA each).
name: handoff_levers
code: 115fd08              # the three lever arms; rot and rot_paper are handoff_matrix's runs
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, button_press_topdown]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at 115fd08
arms:
  rot: [method=rot]
  rot_paper: [method=rot_paper]
  rot_spread1: [method=rot, regularizer.spread=1]
  rot_replaypull1: [method=rot, regularizer.policy_reg=1, regularizer.policy_reg_weighting=constant,
                    regularizer.policy_reg_target=replay_action]
  rot_margin0.05: [method=rot, regularizer.margin=0.05]
report: [--reference, rot, --profile, profiles.png]
notes: >-
  Reuses runs: rot and rot_paper are handoff_matrix's runs of the same tasks and seeds (other
  commits: handoff_matrix.yaml); only the three lever arms ran for this study, at 115fd08, with
  OUT=runs/bench/handoff_matrix (the runs share that sweep folder: --out runs/bench/handoff_matrix).
  The runs were made when the BC term's keys lived under agent.bc.* (regularizer.spread was
  agent.bc.q_filter_spread, regularizer.margin agent.bc.q_filter_margin); the arms use today's
  names. Today's rot_paper (since 164df0f) also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true.
