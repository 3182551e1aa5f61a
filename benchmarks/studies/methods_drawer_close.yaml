# RESULTS 4: every method on drawer_close, features, 1 demo, hidden 256 (methods_drawer_close/NOTES.md);
# ran by benchmarks/method_comparison.sh in two sweeps (sweep_a, then sweep_b with SKIP_BC=1).
name: methods_drawer_close
code: null                 # no commit given
suite: metaworld
obs_type: features
tasks: [drawer_close]
seeds: [1, 2, 3]
frames: 30000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, num_eval_episodes=20,
         use_tensorboard=false, eval_every_frames=5000]
arms:
  rot_paper: [method=rot_paper]
  ot: [method=ot]
  bc_ot: [method=bc_ot]
  ot_bc_reg: [method=ot_bc_reg]
  fixed_weight: [method=fixed_weight]
  fixed_schedule: [method=fixed_schedule]
  dac: [method=dac]
  rdac: [method=rdac]
report: [--ours, rot_paper, --reference, rot_paper]
notes: >-
  Two sweeps: METHODS=rot,ot,bc_ot,ot_bc_reg,fixed_weight,fixed_schedule SWEEP_NAME=sweep_a, then
  METHODS=dac,rdac SKIP_BC=1 SWEEP_NAME=sweep_b, at the code of the time (no commit recorded).
  The runs' `rot` (the default of the time, the paper's) was renamed rot_paper by tidy_results.py;
  today's rot_paper also sets expert_batch_size=128 and rewarder.scale_counts_first_obs=true, and
  section 7 corrected the fixed schedule's clock and DAC's reward timing since, so today's arms do
  not rerun these runs exactly. The `bc` group of evals.csv is the three pretrain_bc runs, not an
  arm.
