# Issue 29, RESULTS 11.1.6: Reacher-v5 as 11.1, with the reward that 11.1.5 found carries the target:
# the euclidean cost on the fingertip-to-target vector (observations 8-9) instead of the trunk
# features. Does ROT then improve on its BC start? The runs of 11.1's `rot` arm are the reference:
# the same BC checkpoints if this study's frame-0 evals equal theirs (checked before reading).
name: gymnasium_reacher_goal
code: c6150e8              # rewarder.observation_dims (with its review fixes)
suite: gymnasium
obs_type: features
tasks: [reacher]
seeds: [1, 2, 3]
frames: 50000
common: [num_demos=10, device=cpu, agent.hidden_dim=256, use_tensorboard=false,
         eval_every_frames=5000, dense_eval_every_frames=1000, dense_eval_frames=8000,
         save_every_frames=10000]
arms:
  rot_goal:
    - method=rot
    - rewarder.features=observation
    - "rewarder.observation_dims=[8,9]"
    - rewarder.cost=euclidean
report: [--metric, episode_reward, --above-start, --per-task-ci]
notes: >-
  Issue 29, run 2026-12-24: `git worktree add ../wt_c6150e8 c6150e8 && python -m
  rot.launch.study run gymnasium_reacher_goal --code ../wt_c6150e8 --jobs 2 --tidy`. The
  prediction, written before any run, and the reading are in
  benchmarks/results/gymnasium_reacher/NOTES.md (11.1.6).
