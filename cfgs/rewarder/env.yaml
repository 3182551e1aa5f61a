# The environment's own reward (DrQ-v2 with task reward).
_target_: rot.rewarders.EnvRewarder
