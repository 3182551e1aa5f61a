# RESULTS 1c, 4c and two groups of section 1: the diagnosis runs on drawer_close (critic warm-up,
# expert batch, fixed reward scale, held-out eval variations) (investigation/NOTES.md): single
# scripts/train_rot.py runs, no driver script.
name: investigation
code: null                 # no commit given
suite: metaworld
obs_type: features
tasks: [drawer_close]
seeds: [1, 2]
frames: 20000              # 1c's; the arms that ran longer say so
common: [num_demos=1, device=cpu, num_eval_episodes=20, eval_every_frames=5000]   # hidden 1024
arms:
  w8_rot: [method=rot_paper, critic_warmup_frames=8000]
  w12_rot: [method=rot_paper, critic_warmup_frames=12000]
  e128_rot: [method=rot_paper, expert_batch_size=128]
  w8_50k_rot: [method=rot_paper, critic_warmup_frames=8000, num_train_frames=50000]
  scale44: [method=rot_paper, rewarder.scale_rule=fixed, rewarder.scale=44, num_train_frames=30000]
  scale20: [method=rot_paper, agent.hidden_dim=256, rewarder.scale_rule=fixed, rewarder.scale=20,
            num_train_frames=30000]
  rot_paper_heldout_eval: [method=rot_paper, num_train_frames=50000]
report: [--ours, rot_paper_heldout_eval]
notes: >-
  Not one grid: each group is a few single runs at the code of the time (no commit recorded), as
  the default method of then (the paper's; today's rot_paper also sets expert_batch_size=128 and
  rewarder.scale_counts_first_obs=true, so e128_rot's override is today's default). Exceptions
  to tasks x seeds: w8_50k_rot also ran seed 3; scale44 and scale20 ran seed 1 on drawer_close
  only (`missing` lists their seed 2); scale20 also ran fetch_reach seeds 1-2 (suite=fetch
  num_demos=50 eval_every_frames=2500 with section 5's BC weights), which this Meta-World study
  cannot hold. The fixed scales were rewarder.auto_scale=false rewarder.scale=N then
  (rewarder.scale_rule=fixed today). rot_paper_heldout_eval evaluated on a held-out set of
  variations (eval_variation_seed=<int>, its value not recorded) and its seed 2 stopped at 25000
  frames. BC checkpoints: section 1's (hidden 1024) for 1c, scale44 and rot_paper_heldout_eval,
  section 4's (hidden 256) for scale20; not this runner's weights folder.
