# Sinkhorn OT reward with a euclidean cost on the target feature processor; the rest as
# sinkhorn_cosine (rot/rewarders/ot.py: OTSettings).
defaults:
  - sinkhorn_schema
  - _self_

cost: euclidean
scale_factor: ${suite.ot_scale_factor}
