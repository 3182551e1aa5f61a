# Issue 27 section 4 (RESULTS 10.1): the paper's Table 3 with `rot_paper`, each task up to the paper's
# frames + 2 evals, stopping once 3 counted evals are >= 0.9; benchmarks/paper_table.py makes the table.
name: paper_table
code: 164df0f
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
  rot_paper: [method=rot_paper]
