# Issue 29: ROT on gymnasium's Reacher-v5 through the generic suite (MuJoCo, no success signal: the
# score is the episode return), 10 scripted demos (shipped), 3 seeds; the BC start is each run's
# frame-0 eval (the sweep pretrains the BC checkpoints).
name: gymnasium_reacher
code: a6223f6              # the Reacher expert, its task and its demos
suite: gymnasium
obs_type: features
tasks: [reacher]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         save_every_frames=10000]
arms:
  rot: [method=rot]
  ot: [method=ot]
report: [--metric, episode_reward, --reference, ot, --above-start, --per-task-ci]
notes: >-
  Issue 29's second env of the generic suite. Run with `git worktree add ../wt_a6223f6 a6223f6 &&
  python -m rot.launch.study run gymnasium_reacher --code ../wt_a6223f6 --jobs 2`. Reacher's
  episodes are 50 env steps (action repeat 1), so 50k frames are 1000 episodes; an eval is 50
  episodes. The scripted expert's return is -3.8 on average (seeds 0-49), zero torque's -11.5.
  Before any run, a look at the BC start (not a result: a6223f6's parent, seed 1, 10 demos,
  hidden 256, 2000 BC steps, 10 eval episodes): -11.4, no better than zero torque.
