"""Rewarders relabel finished episodes before they enter the replay (DAC also rescores batches)."""

from rot.rewarders.dac import DACRewarder
from rot.rewarders.ot import EnvRewarder, OTRewarder, StepwiseRewarder

__all__ = ["DACRewarder", "EnvRewarder", "OTRewarder", "StepwiseRewarder"]
