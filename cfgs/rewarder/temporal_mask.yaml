# TemporalOT's temporal mask alone (Fu et al., NeurIPS 2024): the Sinkhorn plan restricted,
# exactly, to |i T_e/T - j| <= 10; the cost as sinkhorn_cosine. Both parts: rewarder=temporal_ot.
defaults:
  - sinkhorn_cosine
  - _self_

mask_k: 10
