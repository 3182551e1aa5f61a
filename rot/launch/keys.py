"""Every config key, from the settings classes: ``docs/keys.md``.

    python -m rot.launch.keys > docs/keys.md      # tests/test_config.py checks it is current

A key's type, default, doc and bound live in one field (:func:`rot.settings.setting`); this
module only prints them, one table per settings class, each listing the fields it adds to (or
whose default it changes from) the class it extends.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import Any

from rot.settings import Indices, Names, Number, OneOf, Pattern, Schedule


def describe(rule: Any) -> str:
    """What a rule accepts, in the words of its error message (``an integer >= 1``)."""
    if rule is None:
        return ""
    if isinstance(rule, Number):
        return rule._requirement("an integer" if rule.integer else "a number")
    if isinstance(rule, OneOf) and set(rule.choices) == {True, False}:
        return "true or false"
    if isinstance(rule, OneOf):
        choices = ", ".join(_value(c) for c in rule.choices)
        return f"one of {choices}" + (" or null" if rule.nullable else "")
    if isinstance(rule, Names):
        names = f"a list of distinct names from {', '.join(rule.choices)}"
        return names + (f", that includes {', '.join(rule.required)}" if rule.required else "")
    if isinstance(rule, (Indices, Pattern)):
        return rule.shown
    if isinstance(rule, Schedule):
        low = f", >= {rule.low:g}" if rule.low > float("-inf") else ""
        return f"a number or linear(init,final,duration){low}"
    return type(rule).__name__


def _value(value: Any) -> str:
    if value is None:
        return "null"
    if value == "":
        return '""'
    if isinstance(value, bool):
        return str(value).lower()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return ", ".join(f"{k}: {_value(v)}" for k, v in dataclasses.asdict(value).items())
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_value(v)}" for k, v in value.items()) + "}"
    return str(value)


def _type(field: dataclasses.Field) -> str:
    """A field without a rule: its annotation (``str | None``: a string or null)."""
    names = {"str": "a string", "int": "an integer", "float": "a number", "bool": "true or false"}
    parts = [p.strip() for p in str(field.type).split("|")]
    words = [names.get(p, "any value" if p == "Any" else p) for p in parts if p != "None"]
    return " or ".join(words) + (" or null" if "None" in parts else "")


def _default(field: dataclasses.Field) -> Any:
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return field.default


def _own_fields(cls: type) -> list[dataclasses.Field]:
    """The fields ``cls`` adds to its nearest settings base, or whose default it changes."""
    bases = [b for b in cls.__mro__[1:] if dataclasses.is_dataclass(b)]
    if not bases:
        return list(dataclasses.fields(cls))
    inherited = {f.name: _default(f) for f in dataclasses.fields(bases[0])}
    return [
        f
        for f in dataclasses.fields(cls)
        if f.name not in inherited or inherited[f.name] != _default(f)
    ]


def _table(cls: type, prefix: str, heading: str) -> list[str]:
    rows = [f"### {heading}", ""]
    first = (cls.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ").replace("``", "`")
    bases = [b for b in cls.__mro__[1:] if dataclasses.is_dataclass(b)]
    extends = f" Extends `{bases[0].__name__}`." if bases else ""
    rows += [f"`{cls.__module__}.{cls.__name__}`: {first}{extends}", ""]
    rows += ["| key | default | accepts | what it does |", "|---|---|---|---|"]
    for f in _own_fields(cls):
        key = f"{prefix}.{f.name}" if prefix else f.name
        default = _default(f)
        shown = "required" if default == "???" else f"`{_value(default)}`"
        doc = f.metadata.get("doc", "").replace("|", "\\|")
        accepts = describe(f.metadata.get("rule")) or _type(f)
        rows.append(f"| `{key}` | {shown} | {accepts} | {doc} |")
    return [*rows, ""]


def sections() -> list[tuple[str, list[tuple[type, str, str]]]]:
    """``(section, [(settings class, key prefix, heading)])`` in the order of the data flow."""
    from rot.agents.regularizers import LinearScheduleSettings, QFilterSettings, RegularizerSettings
    from rot.agents.settings import AgentSettings
    from rot.envs.suites import SuiteSettings
    from rot.rewarders.dac import DACSettings
    from rot.rewarders.ot import MatchingSettings, OTSettings
    from rot.rewarders.pwil import PWILSettings
    from rot.rewarders.target import TargetSettings
    from rot.run_settings import (
        BCRunSettings,
        CollectSettings,
        EvalSettings,
        MinariSettings,
        RewardCheckSettings,
        RunSettings,
        TrainSettings,
    )
    from rot.training.discount_schedules import ADSSettings

    return [
        (
            "Scripts (the top level)",
            [
                (RunSettings, "", "pretrain_bc and train_rot (cfgs/common.yaml)"),
                (BCRunSettings, "", "pretrain_bc (cfgs/pretrain_bc.yaml)"),
                (TrainSettings, "", "train_rot and train_expert (cfgs/train_rot.yaml)"),
                (CollectSettings, "", "collect_demos (cfgs/collect_demos.yaml)"),
                (EvalSettings, "", "eval (cfgs/eval.yaml)"),
                (MinariSettings, "", "import_minari, export_minari (cfgs/minari.yaml)"),
                (RewardCheckSettings, "", "check_reward (cfgs/check_reward.yaml)"),
            ],
        ),
        ("Suites", [(SuiteSettings, "suite", "every suite (cfgs/suite/*.yaml)")]),
        (
            "Rewarders",
            [
                (TargetSettings, "rewarder", "every demo-based rewarder"),
                (MatchingSettings, "rewarder", "trajectory matching (cosine, euclidean, ...)"),
                (OTSettings, "rewarder", "Sinkhorn OT (sinkhorn_*, temporal_*, otr)"),
                (PWILSettings, "rewarder", "pwil"),
                (DACSettings, "rewarder", "dac"),
            ],
        ),
        ("Agent", [(AgentSettings, "agent", "n-step DDPG and the handoff levers")]),
        (
            "BC terms",
            [
                (RegularizerSettings, "regularizer", "every BC term (regularizer=fixed)"),
                (QFilterSettings, "regularizer", "regularizer=qfilter"),
                (LinearScheduleSettings, "regularizer", "regularizer=linear"),
            ],
        ),
        ("Discount schedules", [(ADSSettings, "discount_schedule", "discount_schedule=ads")]),
    ]


def render() -> str:
    """``docs/keys.md``."""
    lines = [
        "# Every config key",
        "",
        "Generated from the settings classes by `python -m rot.launch.keys > docs/keys.md`; each",
        "key's one home is the field named in its table (its type, default, doc and bound). A",
        "method preset (`cfgs/method/*.yaml`) or a task (`cfgs/task/*.yaml`) may set other",
        "values; `python scripts/train_rot.py --cfg job method=<m>` prints a run's whole config.",
        "",
    ]
    for section, tables in sections():
        lines += [f"## {section}", ""]
        for cls, prefix, heading in tables:
            lines += _table(cls, prefix, heading)
    return "\n".join(lines).rstrip() + "\n"


def main() -> int:
    sys.stdout.write(render())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
