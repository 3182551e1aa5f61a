"""Rewarders relabel finished episodes before they enter the replay."""

from rot.rewarders.ot import EnvRewarder, OTRewarder

__all__ = ["EnvRewarder", "OTRewarder"]
