# TemporalOT's context cost alone (Fu et al., NeurIPS 2024): each cost averaged over the next 3
# pairs of steps; no mask. Both parts: rewarder=temporal_ot.
defaults:
  - sinkhorn_cosine
  - _self_

context_window: 3
