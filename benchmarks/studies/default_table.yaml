# Issue 27 section 4 for the default that the matrix kept (RESULTS 10.5: neither candidate passed),
# the paper's Table 3 as 10.1 ran it for `rot_paper` (paper_table.yaml: the same tasks, seeds,
# budgets, evals, early stop and BC checkpoints), with `method=rot`. benchmarks/paper_table.py
# makes the table; benchmarks/targets.py reads target 4 from it.
name: default_table
code: 848f550            # trains `rot` exactly as the matrix's 18cdaf5 (RESULTS 3e)
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, door_open, bin_picking, door_unlock]
seeds: [1, 2, 3]
frames: {drawer_close: 30000, hammer: 220000, door_open: 420000, bin_picking: 720000,
         door_unlock: 1020000}
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=10000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         early_stop_threshold=0.9, save_every_frames=10000]
per_task: {drawer_close: [eval_every_frames=5000]}
weights: runs/bench/paper_table/weights
arms:
  rot: [method=rot]
notes: >-
  Issue 27 section 4, the default's half (10.7): the matrix's rule (10.5) kept `method=rot`, so
  this is `rot` at the paper's budgets. Run with `git worktree add ../wt_848f550 848f550 && python
  -m rot.launch.study run default_table --code ../wt_848f550 --jobs 2`; the BC checkpoints are the
  paper table's (the same BC config; pretrained where missing).
