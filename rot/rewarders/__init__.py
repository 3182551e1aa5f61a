"""Rewarders relabel finished episodes before they enter the replay (DAC also rescores batches);
the contract every one follows is in ``rot/rewarders/base.py``."""

from rot.rewarders.base import EnvRewarder, LearnedRewarder, Rewarder, RewarderContext
from rot.rewarders.dac import DACRewarder
from rot.rewarders.ot import ClosestDemoRewarder, OTRewarder, StepwiseRewarder
from rot.rewarders.pwil import PWILRewarder

__all__ = [
    "ClosestDemoRewarder",
    "DACRewarder",
    "EnvRewarder",
    "LearnedRewarder",
    "OTRewarder",
    "PWILRewarder",
    "Rewarder",
    "RewarderContext",
    "StepwiseRewarder",
]
