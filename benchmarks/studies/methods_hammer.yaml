# RESULTS 4b: hammer, features, 2 seeds, 80k frames: ROT, BC, OT, DAC, RDAC (methods_hammer/NOTES.md);
# ran by OMP_NUM_THREADS=1 TASK=hammer METHODS=rot,ot,dac,rdac SEEDS=1,2 FRAMES=80000
# bash benchmarks/method_comparison.sh.
name: methods_hammer
code: null                 # no commit given
suite: metaworld
obs_type: features
tasks: [hammer]
seeds: [1, 2]
frames: 80000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, num_eval_episodes=20,
         use_tensorboard=false, eval_every_frames=5000]
arms:
  rot_paper: [method=rot_paper]
  ot: [method=ot]
  dac: [method=dac]
  rdac: [method=rdac]
report: [--ours, rot_paper, --reference, rot_paper]
notes: >-
  No commit recorded. The runs' `rot` (the default of the time, the paper's) was renamed rot_paper
  by tidy_results.py; today's rot_paper also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true, and DAC's reward timing was corrected since (section 7).
  The `bc` group of evals.csv is the pretrain_bc runs, not an arm.
