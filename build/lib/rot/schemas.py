"""The settings classes as Hydra schemas: the YAML files build on them."""

from __future__ import annotations


def register_configs() -> None:
    """Give Hydra the settings classes as the schemas the YAML files build on
    (``cfgs/train_rot.yaml``: ``defaults: [train_rot_schema, ...]``; ``cfgs/agent/ddpg.yaml``:
    ``[ddpg_schema]``; ``cfgs/regularizer/qfilter.yaml``: ``[qfilter_schema]``). Every entry
    point that composes a config calls it first (the scripts, the sweep callback,
    ``tests/conftest.py``); calling it again changes nothing."""
    from hydra.core.config_store import ConfigStore

    from rot.agents.regularizers import SCHEMAS as REGULARIZERS
    from rot.agents.settings import AgentNode
    from rot.envs.suites import SuiteNode
    from rot.rewarders import SCHEMAS as REWARDERS
    from rot.run_settings import NODES
    from rot.training.discount_schedules import SCHEMAS as DISCOUNT_SCHEDULES

    store = ConfigStore.instance()
    for script, node in NODES.items():  # cfgs/<script>.yaml: defaults: [<script>_schema, ...]
        store.store(name=f"{script}_schema", node=node)
    store.store(group="agent", name="ddpg_schema", node=AgentNode)
    store.store(group="suite", name="suite_schema", node=SuiteNode)
    for name, node in REGULARIZERS.items():
        store.store(group="regularizer", name=f"{name}_schema", node=node)
    for name, node in REWARDERS.items():
        store.store(group="rewarder", name=f"{name}_schema", node=node)
    for name, node in DISCOUNT_SCHEDULES.items():
        store.store(group="discount_schedule", name=f"{name}_schema", node=node)
