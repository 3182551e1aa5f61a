"""The settings classes as Hydra schemas: the YAML files build on them."""

from __future__ import annotations


def register_configs() -> None:
    """Give Hydra the settings classes as the schemas the YAML files build on
    (``cfgs/agent/ddpg.yaml``: ``defaults: [ddpg_schema]``). Every entry point that composes a
    config calls it first (the scripts, the sweep callback, ``tests/conftest.py``); calling it
    again changes nothing."""
    from hydra.core.config_store import ConfigStore

    from rot.agents.settings import AgentNode

    ConfigStore.instance().store(group="agent", name="ddpg_schema", node=AgentNode)
