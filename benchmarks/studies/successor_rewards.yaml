# RESULTS 9, 9.1, 9.2: the OT rewards after ROT on the same agent (method=rot), 4 tasks x 5 seeds, 50k
# frames (successor_rewards/NOTES.md); ran by bash benchmarks/successor_rewards.sh (handoff_sweep.sh
# multiruns: the five rewarders, then the ADS arm).
name: successor_rewards
code: df778bc              # 9.1's rewarders; the ads arm ran at 8cd5bc5
suite: metaworld
obs_type: features
tasks: [door_lock, door_open, lever_pull, stick_push]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, num_eval_episodes=50, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at df778bc and 8cd5bc5
arms:
  rot: [method=rot, rewarder=sinkhorn_cosine]
  temporal_mask: [method=rot, rewarder=temporal_mask]
  context_cost: [method=rot, rewarder=context_cost]
  temporal_ot: [method=rot, rewarder=temporal_ot]
  pwil: [method=rot, rewarder=pwil]
  ads: [method=rot, discount_schedule=ads]
report: [--reference, rot, --profile, profiles.png]
notes: >-
  Two commits: the five rewarders at df778bc (one multirun sweeping rewarder=, runs named
  <task>_<rewarder>_s<seed>: the rot arm's runs are <task>_sinkhorn_cosine_s<seed>, renamed rot by
  tidy_results.py --rename sinkhorn_cosine=rot), the ads arm at 8cd5bc5 (CODE_ADS). The runs
  were made over several sessions, runs/ lost between them: KEEP=evals.csv and
  benchmarks/missing_runs.py ran only the missing ones, as `run` does. tidy_results.py --finished
  50000 kept the finished runs.
