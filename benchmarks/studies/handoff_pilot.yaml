# RESULTS 7, 7.1, 7.2: the handoff pilot, 3 tasks x 3 seeds, 30k frames (handoff_pilot/NOTES.md);
# ran by bash benchmarks/handoff_pilot.sh (phase 1) and three handoff_sweep.sh commands (phases 2-4).
name: handoff_pilot
code: null                 # three commits, one per phase (notes)
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, button_press_topdown]
seeds: [1, 2, 3]
frames: 30000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=2500, num_eval_episodes=20, save_every_frames=5000,
         trace_updates=2000, final_eval_episodes=20]
arms:                      # phase 1: scale_rule x policy_reg (inside lambda)
  first_episode_reg0: [method=rot, rewarder.scale_rule=first_episode, regularizer.policy_reg=0]
  first_episode_reg1: [method=rot, rewarder.scale_rule=first_episode, regularizer.policy_reg=1]
  null_reference_reg0: [method=rot, rewarder.scale_rule=null_reference, regularizer.policy_reg=0]
  null_reference_reg1: [method=rot, rewarder.scale_rule=null_reference, regularizer.policy_reg=1]
  # phase 2
  null_reference_reg1_constant_w0: [method=rot, rewarder.scale_rule=null_reference,
                                    regularizer.policy_reg=1,
                                    regularizer.policy_reg_weighting=constant,
                                    critic_warmup_frames=0]
  null_reference_reg1_constant_w4000: [method=rot, rewarder.scale_rule=null_reference,
                                       regularizer.policy_reg=1,
                                       regularizer.policy_reg_weighting=constant,
                                       critic_warmup_frames=4000]
  # phases 3-4
  null_reference_reg1decay5000_constant_w0: [method=rot, rewarder.scale_rule=null_reference,
                                             "regularizer.policy_reg='linear(1.0,0.0,5000)'",
                                             regularizer.policy_reg_weighting=constant]
  null_reference_reg0.25_constant_normq: [method=rot, rewarder.scale_rule=null_reference,
                                          regularizer.policy_reg=0.25,
                                          regularizer.policy_reg_weighting=constant,
                                          agent.normalize_q=true]
report: [--ours, null_reference_reg0, --reference, first_episode_reg0, --profile, profiles.png]
notes: >-
  Phases at different commits, each from a worktree: 079788a (phase 1, the four *_reg0/*_reg1
  arms), d98dd9f (phase 2, *_constant_w0 and *_constant_w4000), a91eceb (phases 3-4, the decay
  and normalize_q arms). The runs were made when the BC term's keys lived under agent.bc.*
  (regularizer.margin was agent.bc.q_filter_margin, regularizer.spread agent.bc.q_filter_spread,
  every other regularizer.X agent.bc.X); the arms use today's names, as the NOTES' commands do.
  Phase 1's policy_reg is inside lambda (today's policy_reg_weighting=lambda, the default). The
  arms are named after the run directories (tidy_results.py --group-from-dirname).
