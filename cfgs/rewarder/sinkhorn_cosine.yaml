# Sinkhorn OT reward on the target feature processor (paper Sec. 4, Appendix B/C, Table 1): epsilon
# 0.01, 100 iterations, the cosine cost, the null_reference scale rule (benchmarks/RESULTS.md 7) with
# the suite's c, the target refreshed every 20000 frames. Every key, with its type, default, doc and
# bound, is a field of rot/rewarders/ot.py (OTSettings: the Sinkhorn plan, the scale rule, OTR's top-k
# and squash, TemporalOT's mask and context cost), this file's schema: `python scripts/train_rot.py
# --cfg job --package rewarder` prints them.
defaults:
  - sinkhorn_schema
  - _self_

scale_factor: ${suite.ot_scale_factor}   # c: 10, DMC 25 (cfgs/suite/*.yaml; benchmarks/RESULTS.md 7.11)
