# Issue 27 section 3's matrix (RESULTS 10.5): `rot`, `rot_paper` and the pilot's candidates (chosen by
# RESULTS 10.3's rule, benchmarks/pick_candidates.py, then added here as arms) on the 7 shipped
# Meta-World tasks and the 5 drawn ones (RESULTS 10.3, draw_tasks.py --seed 27), 5 seeds, 50k frames,
# 50 fixed eval episodes every 5000 frames and every 1000 frames for 8000 frames after the first update.
# Every arm runs at the same commit (the drawn tasks' demos are in it).
name: matrix
code: 18cdaf5
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, door_open, bin_picking, door_unlock, drawer_open, button_press_topdown,
        assembly, coffee_push, faucet_close, plate_slide, window_open]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         save_every_frames=10000]
weights: runs/bench/paper_table/weights   # the same BC config as the pilot's and the table's
blocks: 2   # every arm of a (task, seed) from one BC checkpoint (RESULTS 10.3)
arms:   # rot, rot_paper, and the pilot's candidates by RESULTS 10.3's rule (named 2026-12-18)
  rot: [method=rot]
  rot_paper: [method=rot_paper]
  layernorm: [method=rot, agent.critic_layer_norm=true]
  utd2: [method=rot, update_repeat=2]
report: [--reference, rot, --reference, rot_paper, --above-start, --per-task-ci, --every-task,
         "--task-set=shipped=drawer_close,hammer,door_open,bin_picking,door_unlock,drawer_open,button_press_topdown",
         "--task-set=drawn=assembly,coffee_push,faucet_close,plate_slide,window_open"]
