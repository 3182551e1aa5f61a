# No BC term: the actor loss is DDPG's -Q (OT, DAC, DrQ-v2, BC+OT).
_target_: rot.agents.regularizers.NoRegularizer
