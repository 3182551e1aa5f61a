# Sinkhorn OT reward on the target feature processor (paper Sec. 4, Appendix B/C, Table 1).
_target_: rot.rewarders.OTRewarder
cost: cosine
epsilon: 0.01
num_iters: 100
tol: 0.0                  # > 0: stop once the column marginals are within tol (relative)
precision: mixed          # float64 costs, float32 kernel iterations: rewards ~1e-7 from float64
# Reward scale (rot/rewarders/scale.py): null_reference (scale_factor / |return of a demo's first
# observation held still|; the default, benchmarks/RESULTS.md section 7) | first_episode (the paper:
# scale_factor / |first episode's return|; method=rot_paper) | fixed (scale). scale_cap bounds any
# rule. The replay keeps raw rewards; batches get the current scale.
scale_rule: null_reference
scale: 1.0                # the fixed rule's scale; the other rules' fallback
scale_factor: ${suite.ot_scale_factor}   # c: 10, DMC 25 (cfgs/suite/*.yaml; benchmarks/RESULTS.md 7.11)
scale_cap: null
scale_counts_first_obs: false   # first_episode: count o_0's reward too (the 2022 code; method=rot_paper)
target_update_frames: 20000   # refresh the target features every this-many frames; null: never
encode_batch_size: 512
# Later works' settings (benchmarks/RESULTS.md 9); the defaults are ROT's.
top_k: 1                  # OTR: mean reward over the k closest demos; 1: the closest (ROT)
squash: null              # OTR: exp -> squash_alpha * exp(squash_beta * n/d * r), replaces the scale
squash_alpha: 5.0
squash_beta: 5.0
squash_per_dim: true      # OTR's normalize_by_atom: the slope is divided by the feature dimension
mask_k: null              # TemporalOT: plan restricted to |i T_e/T - j| <= k (theirs: 10); null: none
context_window: 1         # TemporalOT: cost averaged over the next w step pairs (theirs: 3); 1: none
