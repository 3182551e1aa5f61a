# Issue 27 section 3's pilot (RESULTS 10.3): each handoff lever alone against `rot` on the 7.2 tasks.
# The candidate rule was written in RESULTS 10.3 before the runs; benchmarks/pick_candidates.py applies it.
name: levers_pilot
code: 0e78e8f
suite: metaworld
obs_type: features
tasks: [drawer_close, hammer, button_press_topdown]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=1, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         save_every_frames=10000]
weights: runs/bench/paper_table/weights   # the paper table's BC checkpoints (the same BC config)
arms:
  rot: [method=rot, agent.eval_actor=ema]   # the EMA changes no training: its live column is `rot`
  ibrl: [method=rot, agent.ibrl_act=hard, agent.ibrl_bootstrap=hard]
  residual: [method=rot, agent.residual_scale=0.2]
  cal_ql: [method=rot, agent.conservative_weight=1, agent.conservative_floor=mc_return]
  ensemble: [method=rot, agent.num_critics=10, agent.target_min_of=2, agent.actor_q=mean,
             agent.critic_layer_norm=true]
  warmup: [method=rot, critic_warmup_frames=4000]
  cql: [method=rot, agent.conservative_weight=1]
  layernorm: [method=rot, agent.critic_layer_norm=true]
  utd2: [method=rot, update_repeat=2]
  ibrl_soft: [method=rot, agent.ibrl_act=soft, agent.ibrl_bootstrap=soft]
split: {rot: [live_, rot_ema]}
report: [--reference, rot, --every-task]   # curves.png: the dense evals show the handoff dip
# of every arm; --every-task: an arm still running is named, not scored on its tasks only
