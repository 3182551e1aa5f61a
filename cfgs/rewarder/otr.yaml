# OTR's reward shaping (Luo et al., ICLR 2023) on the Sinkhorn OT reward: exponential squashing
# 5 * exp(5 * n/d * r) and the mean over the top-k closest demos (theirs: k = 1 or 10; 1 here, as
# the shipped runs use 1 demo). The squash replaces the reward scale. With the agent's d = 50 target
# features and the cosine cost (r_t in [-2/n, 0]) it maps every reward into [4.09, 5]: nearly constant.
defaults:
  - sinkhorn_cosine
  - _self_

squash: exp
top_k: 1
