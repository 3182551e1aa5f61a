# The paper: the n-step returns and the bootstrap use `discount` for the whole run
# (rot/training/discount_schedules.py: ConstantDiscount).
defaults:
  - constant_schema
  - _self_
