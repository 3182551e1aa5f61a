# n-step DDPG, DrQ-v2 style (paper Table 1), and the handoff levers (off). Every key, with its type,
# default, doc and bound, is a field of rot/agents/settings.py (AgentSettings), this file's schema:
# `python scripts/train_rot.py --cfg job --package agent` prints them; a method preset or the command
# line sets them (agent.hidden_dim=256). obs_spec, action_shape and device come at runtime.
defaults:
  - ddpg_schema
  - _self_
