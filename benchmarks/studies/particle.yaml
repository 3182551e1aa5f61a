# RESULTS 5: the particle toy task, paper Fig. 2 (particle/NOTES.md); ran by bash benchmarks/particle.sh 1
# (BC 2000 steps, then BC+OT and ROT, 20k frames, 2000 seed frames, the Euclidean OT cost).
name: particle
code: null                 # no commit given
suite: particle
obs_type: features
tasks: [particle_around]
seeds: [1]
frames: 20000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, num_eval_episodes=20,
         use_tensorboard=false, rewarder=sinkhorn_euclidean, num_seed_frames=2000,
         eval_every_frames=2000]
arms:
  bc_ot: [method=bc_ot]
  rot_paper: [method=rot_paper]
report: [--ours, rot_paper]
notes: >-
  No commit recorded. The ROT run ran as method=rot, the default of the time (the paper's), and is
  rot_paper in evals.csv; today's rot_paper also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true. Single runs (hydra.run.dir), not a multirun; the `bc`
  group of evals.csv is the pretrain_bc run, not an arm. particle_s1.png is
  scripts/plot_particle.py's figure (particle.sh), and evals_cosine_cost.csv and its figures are the
  same runs with the default cosine cost: neither is made by `report`. No particle study has gone
  through `python -m rot.launch.study run` yet.
