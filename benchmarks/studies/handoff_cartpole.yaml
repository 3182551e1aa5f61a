# RESULTS 7.6, 7.11: cartpole_swingup (DMC), 10 demos, 5 seeds, 50k frames: the default's scale and its
# c (handoff_cartpole/NOTES.md); ran by OUT=runs/bench/handoff_cartpole SUITE=dmc TASKS=cartpole_swingup
# DEMOS=10 EVAL_EPISODES=10 EVAL_EVERY=10000 bash benchmarks/handoff_sweep.sh (7.6), then the same with
# METHODS=rot EXTRA="rewarder.scale_factor=25" and =50 (7.11), all at ad3d94a.
name: handoff_cartpole
code: ad3d94a
suite: dmc
obs_type: features
tasks: [cartpole_swingup]
seeds: [1, 2, 3, 4, 5]
frames: 50000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=10000, num_eval_episodes=10, save_every_frames=5000,
         final_eval_episodes=50]   # 50: the default at ad3d94a
arms:
  rot_paper: [method=rot_paper]
  rot: [method=rot, rewarder.scale_factor=10]   # c = 10: the default at ad3d94a (DMC's is 25 since)
  rot_factor25: [method=rot, rewarder.scale_factor=25]
  rot_factor50: [method=rot, rewarder.scale_factor=50]
report: [--metric, episode_reward, --reference, rot_paper]
notes: >-
  The `rot` arm ran as plain method=rot, whose c was 10 at ad3d94a; today's DMC default is 25
  (7.11), hence its explicit rewarder.scale_factor=10. Today's rot_paper (since 164df0f) also sets
  expert_batch_size=128 and rewarder.scale_counts_first_obs=true; at ad3d94a it did not. No DMC
  study has gone through `python -m rot.launch.study run` yet.
