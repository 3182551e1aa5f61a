# The paper's fixed-weight ablation: -Q + alpha * BC (lambda = 1, the Q term unscaled).
defaults:
  - _base
  - _self_
_target_: rot.agents.regularizers.FixedWeight
