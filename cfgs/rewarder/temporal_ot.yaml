# TemporalOT's reward (Fu et al., NeurIPS 2024): the Sinkhorn OT reward with their temporal mask
# (k = 10) and context cost (3 frames), on this project's target features (they used a frozen
# ResNet-50). Everything else as sinkhorn_cosine; either part alone: rewarder.mask_k=,
# rewarder.context_window= on sinkhorn_cosine.
defaults:
  - sinkhorn_cosine
  - _self_

mask_k: 10
context_window: 3
