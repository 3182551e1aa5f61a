"""Rewarders relabel finished episodes before they enter the replay (DAC also rescores batches);
the contract every one follows is in ``rot/rewarders/base.py``."""

from rot.rewarders.base import EnvNode, EnvRewarder, LearnedRewarder, Rewarder, RewarderContext
from rot.rewarders.dac import DACNode, DACRewarder
from rot.rewarders.ot import ClosestDemoRewarder, OTNode, OTRewarder, StepwiseNode, StepwiseRewarder
from rot.rewarders.pwil import PWILNode, PWILRewarder

SCHEMAS = {
    "sinkhorn": OTNode,
    "stepwise": StepwiseNode,
    "pwil": PWILNode,
    "dac": DACNode,
    "env": EnvNode,
}
"""The schemas of ``cfgs/rewarder/*.yaml``, stored as ``<name>_schema`` (a YAML names its
class's: ``sinkhorn_cosine.yaml``, ``defaults: [sinkhorn_schema]``)."""

__all__ = [
    "SCHEMAS",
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
