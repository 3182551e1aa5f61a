# lambda from a schedule (the paper's fixed-schedule ablation): Table 1's linear(1,0.1,20000), in
# agent steps on the schedule clock (first_update: lambda = 1 at the first actor update, 0.1 after
# 20000 steps = 40k frames; the 2022 code counted from step 0, schedule_clock=agent_step).
defaults:
  - _base
  - _self_
_target_: rot.agents.regularizers.LinearSchedule
schedule: linear(1.0,0.1,20000)
