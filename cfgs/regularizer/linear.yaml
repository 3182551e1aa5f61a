# lambda from a schedule (the paper's fixed-schedule ablation): Table 1's linear(1,0.1,20000), in
# agent steps on the schedule clock (first_update: lambda = 1 at the first actor update, 0.1 after
# 20000 steps = 40k frames; the 2022 code counted from step 0, schedule_clock=agent_step). Every key
# is a field of rot/agents/regularizers.py (LinearScheduleSettings), this file's schema.
defaults:
  - linear_schema
  - _self_
