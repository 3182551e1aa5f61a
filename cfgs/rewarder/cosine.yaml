# Step-aligned cosine distance to the closest demo, no OT (an ablation of the OT reward;
# the 2022 code's 'cosine' reward): r_t = -scale * cost(o_t, e_min(t, T_e)), target features.
# Every key is a field of rot/rewarders/ot.py (MatchingSettings), this file's schema.
defaults:
  - stepwise_schema
  - _self_

cost: cosine
scale_factor: ${suite.ot_scale_factor}
