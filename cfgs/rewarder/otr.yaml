# OTR's reward shaping (Luo et al., ICLR 2023) on the Sinkhorn OT reward: exponential squashing
# 5 * exp(5 * n/d * r) and the mean over the top-k closest demos (theirs: k = 1 or 10; 1 here, as
# the shipped runs use 1 demo). The squash replaces the reward scale.
defaults:
  - sinkhorn_cosine
  - _self_

squash: exp
top_k: 1
