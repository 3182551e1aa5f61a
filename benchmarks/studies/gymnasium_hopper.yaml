# Issue 29: ROT on gymnasium's Hopper-v5 through the generic suite (MuJoCo locomotion, no success
# signal: the score is the episode return). Needs the demos first, from a trained expert:
#   SUITE=gymnasium TASKS=hopper FRAMES=500000 bash benchmarks/dmc_experts.sh
#   python scripts/collect_demos.py suite=gymnasium task=hopper expert=trained num_demos=10
# then: python -m rot.launch.study run gymnasium_hopper --code <worktree of this commit> --jobs 2.
# Not run yet; `code` is set when it runs.
name: gymnasium_hopper
code: null
suite: gymnasium
obs_type: features
tasks: [hopper]
seeds: [1, 2, 3]
frames: 100000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         num_eval_episodes=10, eval_every_frames=10000, dense_eval_every_frames=2000,
         dense_eval_frames=8000, save_every_frames=10000]
arms:
  rot: [method=rot]
  ot: [method=ot]
notes: >-
  Planned (issue 29): the second env of the generic suite, a MuJoCo locomotion task the project
  has no adapter for. Hopper's episodes are 1000 env steps (terminate_when_unhealthy=false, so
  every episode has the same length), action repeat 1; 10 eval episodes per eval (an eval is
  10000 env steps). The BC start is each run's frame-0 eval.
