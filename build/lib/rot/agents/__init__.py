"""Agents: one DDPG family whose variants are selected by config."""

from rot.agents.ddpg import DDPGAgent
from rot.data.replay import ExpertBatch  # beside Batch; imported from here too

__all__ = ["DDPGAgent", "ExpertBatch"]
