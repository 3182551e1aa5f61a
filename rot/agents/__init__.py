"""Agents: one DDPG family whose variants are selected by config."""

from rot.agents.ddpg import DDPGAgent, ExpertBatch

__all__ = ["DDPGAgent", "ExpertBatch"]
