# The paper's fixed-weight ablation: -Q + alpha * BC (lambda = 1, the Q term unscaled). Every key is a
# field of rot/agents/regularizers.py (RegularizerSettings), this file's schema.
defaults:
  - fixed_schema
  - _self_
