# The environment's own reward (DrQ-v2 with task reward): no settings.
defaults:
  - env_schema
  - _self_
