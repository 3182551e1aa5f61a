"""Agents: one DDPG family whose variants are selected by config."""

from rot.agents.ddpg import BCConfig, DDPGAgent, ExpertBatch

__all__ = ["BCConfig", "DDPGAgent", "ExpertBatch"]
