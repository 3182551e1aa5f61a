"""Rewarders relabel finished episodes before they enter the replay."""

from rot.rewarders.ot import EnvRewarder, OTRewarder, StepwiseRewarder

__all__ = ["EnvRewarder", "OTRewarder", "StepwiseRewarder"]
