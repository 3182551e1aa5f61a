# Step-aligned euclidean distance to the closest demo, no OT (an ablation of the OT reward;
# the 2022 code's 'euclidean' reward): r_t = -scale * cost(o_t, e_min(t, T_e)), target features.
_target_: rot.rewarders.StepwiseRewarder
cost: euclidean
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
