# RESULTS 5: ROT vs BC on cartpole_swingup, features, 10 demos, 2 seeds, hidden 256
# (rot_vs_bc_cartpole_swingup/NOTES.md); ran by SUITE=dmc TASK=cartpole_swingup FRAMES=100000
# SEEDS=1,2 NUM_DEMOS=10 bash benchmarks/rot_vs_bc.sh.
name: rot_vs_bc_cartpole_swingup
code: null                 # no commit given
suite: dmc
obs_type: features
tasks: [cartpole_swingup]
seeds: [1, 2]
frames: 100000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, num_eval_episodes=10,
         use_tensorboard=false, eval_every_frames=10000]
arms:
  rot_paper: [method=rot_paper]
report: [--ours, rot_paper, --metric, episode_reward]
notes: >-
  No commit recorded. The runs ran as method=rot, the default of the time (the paper's), renamed
  rot_paper in evals.csv; today's rot_paper also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true. The `bc` group of evals.csv is the pretrain_bc runs, not an
  arm. No DMC study has gone through `python -m rot.launch.study run` yet.
