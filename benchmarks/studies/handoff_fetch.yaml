# RESULTS 7.3: FetchReach, 50 demos, 5 seeds, the scale rule alone (handoff_fetch/NOTES.md); ran by
# OUT=runs/bench/handoff_fetch SUITE=fetch TASKS=fetch_reach DEMOS=50 METHODS=rot FRAMES=30000
# EVAL_EVERY=2500 EVAL_EPISODES=20 EXTRA="rewarder.scale_rule=first_episode,null_reference"
# bash benchmarks/handoff_sweep.sh.
name: handoff_fetch
code: a91eceb
suite: fetch
obs_type: features
tasks: [fetch_reach]
seeds: [1, 2, 3, 4, 5]
frames: 30000
common: [num_demos=50, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=2500, num_eval_episodes=20, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at a91eceb
arms:
  first_episode: [method=rot, rewarder.scale_rule=first_episode]
  null_reference: [method=rot, rewarder.scale_rule=null_reference]
report: [--ours, null_reference, --reference, first_episode]
notes: >-
  One multirun sweeping rewarder.scale_rule, its runs named <task>_<scale_rule>_s<seed>. No Fetch
  study has gone through `python -m rot.launch.study run` yet.
