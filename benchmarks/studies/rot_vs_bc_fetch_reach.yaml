# RESULTS 5: ROT vs BC on FetchReach, features, 50 demos, 2 seeds, hidden 256 (no NOTES.md of its own:
# its text is in rot_vs_bc_cartpole_swingup/NOTES.md); ran by SUITE=fetch TASK=fetch_reach
# FRAMES=30000 SEEDS=1,2 NUM_DEMOS=50 EVAL_EVERY=2500 EPISODES=20 bash benchmarks/rot_vs_bc.sh.
name: rot_vs_bc_fetch_reach
code: null                 # no commit given
suite: fetch
obs_type: features
tasks: [fetch_reach]
seeds: [1, 2]
frames: 30000
common: [num_demos=50, device=cpu, agent.hidden_dim=256, num_eval_episodes=20,
         use_tensorboard=false, eval_every_frames=2500]
arms:
  rot_paper: [method=rot_paper]
report: [--ours, rot_paper]
notes: >-
  No commit recorded; the study's text is in rot_vs_bc_cartpole_swingup/NOTES.md. The runs ran as
  method=rot, the default of the time (the paper's), renamed rot_paper in evals.csv; today's
  rot_paper also sets expert_batch_size=128 and rewarder.scale_counts_first_obs=true. The `bc`
  group of evals.csv is the pretrain_bc runs, not an arm. No Fetch study has gone through
  `python -m rot.launch.study run` yet.
