# Automatic Discount Scheduling (Liu et al., ICLR 2024): the discount is alpha ** (1 / p) on the
# agent's progress p along the demo, which grows while the agent's first p steps follow the demo's in
# order; `discount` is not used. Every key (ADS's constants: alpha 0.2, threshold 0.9, start 0.2,
# <= 5 steps per update, percentiles 90 and 50; ours: 10 training episodes scored, every 10) is a
# field of rot/training/discount_schedules.py (ADSSettings), this file's schema.
defaults:
  - ads_schema
  - _self_
