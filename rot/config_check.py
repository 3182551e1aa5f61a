"""A run config checked in one place when a run starts, by the settings classes' own rules.

:func:`check_config` makes the script's settings (:data:`rot.run_settings.SCRIPTS`) from the
config's top-level keys, and each component's settings from its node (its ``_target_`` class's
``settings_class``), so the first value outside its field's bound raises one
:class:`~rot.errors.ConfigError` naming the key, the value and what it must be: ``num_demos must
be an integer >= 1, got 0``. The entry points that take a config
(:class:`rot.training.trainer.Trainer`, :func:`rot.training.bc.pretrain_bc`,
:func:`rot.data.collect.collect_demos`,
:func:`rot.training.eval_checkpoint.evaluate_checkpoint`) call it first, so a bad value fails
before an env is built, never thousands of steps in. No bound lives here: each is a field's
(``rot/run_settings.py``, ``rot/agents/settings.py``, ``rot/rewarders/*.py``, ...).
"""

from __future__ import annotations

import dataclasses

from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf

from rot.errors import ConfigError
from rot.run_settings import SCRIPTS
from rot.settings import Settings

COMPONENTS = ("suite", "agent", "regularizer", "rewarder", "discount_schedule")
"""The config groups whose node names a class with a ``settings_class``."""


def component_settings(node: DictConfig, key: str) -> Settings | None:
    """The settings the component node ``node`` (at ``cfg.<key>``) makes: its ``_target_``
    class's ``settings_class`` (a :class:`rot.settings.Settings`) from its keys, checked; a key
    the node lacks takes its default. None: the class has no settings class."""
    try:
        settings_class = getattr(get_class(node._target_), "settings_class", None)
    except Exception as e:
        raise ConfigError(f"{key}._target_={node._target_!r} cannot be imported: {e}") from e
    if settings_class is None:
        return None
    container = OmegaConf.to_container(node, resolve=True)
    assert isinstance(container, dict)
    values = {str(k): v for k, v in container.items() if k != "_target_"}
    return settings_class.of(**values)


def _check_settings(cfg: DictConfig, key: str) -> None:
    """The component at ``cfg.<key>`` checks its keys itself (:func:`component_settings`)."""
    node = OmegaConf.select(cfg, key, default=None)
    if node is not None and "_target_" in node:
        component_settings(node, key)


def run_settings(cfg: DictConfig, script: str) -> Settings:
    """``cfg``'s top-level keys as ``script``'s settings (:data:`rot.run_settings.SCRIPTS`),
    checked; a key the config lacks takes its default, a mandatory one (``???``) is an error."""
    if script not in SCRIPTS:
        raise ConfigError(f"unknown script {script!r}; known: {sorted(SCRIPTS)}")
    settings_class = SCRIPTS[script]
    values = {}
    for field in dataclasses.fields(settings_class):  # type: ignore[arg-type]
        if field.name not in cfg.keys():
            continue
        if OmegaConf.is_missing(cfg, field.name):  # ``???``, and not in ``cfg`` for OmegaConf
            raise ConfigError(f"{field.name} must be set ({field.name}=...)")
        values[field.name] = OmegaConf.select(cfg, field.name)
    return settings_class.of(**values)


def check_config(cfg: DictConfig, script: str) -> Settings:
    """Raise :class:`ConfigError` on the first key of ``cfg`` outside its field's bound: the
    script's own keys first, then each component's. Returns the script's settings."""
    settings = run_settings(cfg, script)
    for key in COMPONENTS:
        _check_settings(cfg, key)
    return settings
