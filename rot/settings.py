"""Settings as typed fields: each a dataclass field with its doc and its bound, checked once.

A component's settings are one dataclass (``rot/agents/settings.py``: the agent's); each field is
made by :func:`setting` with its default, a one-line doc and a rule (:class:`Number`,
:class:`OneOf`, :class:`Names`, :class:`Indices`, :class:`Pattern`, :class:`Schedule`).
:func:`check` raises one :class:`~rot.errors.ConfigError` in the project's one format,
``agent.lr must be a number > 0, got nan``, and :func:`rules` gives the fields' rules to
:mod:`rot.config_check`, which checks a whole run config before anything is built.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

from rot.errors import ConfigError
from rot.schedules import parse_schedule, schedule_range


@dataclass(frozen=True)
class Number:
    """A number in ``[low, high]`` (``(low, ...`` with ``open_low``), an integer if ``integer``."""

    low: float = -math.inf
    high: float = math.inf
    integer: bool = False
    open_low: bool = False
    nullable: bool = False

    def problem(self, value) -> str | None:
        kind = "an integer" if self.integer else "a number"
        ok_type = isinstance(value, int) if self.integer else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok_type or (not self.integer and math.isnan(value)):
            return self._requirement(kind)
        below = value <= self.low if self.open_low else value < self.low
        if below or value > self.high:
            return self._requirement(kind)
        return None

    def _requirement(self, kind: str) -> str:
        parts = []
        if self.low > -math.inf:
            parts.append(f"{'>' if self.open_low else '>='} {self.low:g}")
        if self.high < math.inf:
            parts.append(f"<= {self.high:g}")
        text = f"{kind} {' and '.join(parts)}".strip()
        return text + (" or null" if self.nullable else "")


@dataclass(frozen=True)
class OneOf:
    """One of ``choices``."""

    choices: tuple
    nullable: bool = False

    def problem(self, value) -> str | None:
        if value in self.choices:
            return None
        return f"one of {list(self.choices)}" + (" or null" if self.nullable else "")


@dataclass(frozen=True)
class Names:
    """A non-empty list of distinct names, each one of ``choices``, that includes ``required``."""

    choices: tuple[str, ...]
    required: tuple[str, ...] = ()

    def problem(self, value) -> str | None:
        shown = f"a list of distinct names from {list(self.choices)}"
        if self.required:
            shown += f" that includes {list(self.required)}"
        if isinstance(value, str) or not isinstance(value, Sequence) or not value:
            return shown
        names = list(value)
        unknown = [n for n in names if n not in self.choices]
        if unknown or len(set(names)) < len(names) or not set(self.required) <= set(names):
            return shown
        return None


@dataclass(frozen=True)
class Indices:
    """A non-empty list of distinct integers >= 0 (positions along an axis whose length only the
    constructor knows: it checks the upper bound)."""

    nullable: bool = False

    @property
    def shown(self) -> str:
        return "a non-empty list of distinct integers >= 0" + (" or null" if self.nullable else "")

    def problem(self, value) -> str | None:
        if isinstance(value, str) or not isinstance(value, Sequence) or not value:
            return self.shown
        items = list(value)
        ints = all(isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in items)
        if not ints or len(set(items)) < len(items):
            return self.shown
        return None


@dataclass(frozen=True)
class Pattern:
    """A string matching ``regex`` (``shown`` is what the error says it must be)."""

    regex: re.Pattern
    shown: str

    def problem(self, value) -> str | None:
        return None if isinstance(value, str) and self.regex.match(value) else self.shown


@dataclass(frozen=True)
class Schedule:
    """A number or ``linear(init,final,duration)`` (:mod:`rot.schedules`), never below ``low``."""

    low: float = -math.inf

    def problem(self, value) -> str | None:
        shape = "a number or 'linear(init,final,duration)' with duration > 0"
        try:
            parse_schedule(value)
        except ValueError:
            return shape
        if schedule_range(value)[0] < self.low:
            return f"{shape}, never below {self.low:g}"
        return None


Rule = Number | OneOf | Names | Indices | Pattern | Schedule  # what a value must be: .problem()


def integer(low: float = -math.inf, nullable: bool = False) -> Number:
    """An integer >= ``low``."""
    return Number(low=low, integer=True, nullable=nullable)


def positive(nullable: bool = False) -> Number:
    """A number > 0."""
    return Number(low=0.0, open_low=True, nullable=nullable)


NON_NEGATIVE = Number(low=0.0)


S = TypeVar("S", bound="Settings")


class Settings:
    """A component's settings (subclass it as a ``@dataclass`` of :func:`setting` fields and give
    it ``prefix``, its config key): each field checked once, when it is made."""

    prefix: ClassVar[str] = ""

    def __post_init__(self) -> None:
        check(self, self.prefix)

    @classmethod
    def of(cls: type[S], base: S | None = None, **overrides: Any) -> S:
        """``base`` (default: the defaults) with ``overrides``; an unknown name is a
        :class:`ConfigError` that lists the known ones."""
        known = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ConfigError(f"unknown {cls.prefix} setting(s) {unknown}; known: {sorted(known)}")
        if base is None:
            return cls(**overrides)
        return dataclasses.replace(base, **overrides)  # type: ignore[type-var]


def setting(default: Any, doc: str, rule: Rule | None = None) -> Any:
    """A settings field: its default, its one-line doc and its rule (None: any value)."""
    return dataclasses.field(default=default, metadata={"doc": doc, "rule": rule})


def rules(cls: type, prefix: str) -> dict[str, Rule]:
    """``{"<prefix>.<field>": rule}`` for the fields of settings class ``cls`` that have one
    (``{"<field>": rule}`` for an empty ``prefix``: a run's top-level keys)."""
    return {
        f"{prefix}.{f.name}" if prefix else f.name: f.metadata["rule"]
        for f in dataclasses.fields(cls)
        if f.metadata.get("rule") is not None
    }


def docs(cls: type) -> dict[str, str]:
    """``{field: doc}`` of settings class ``cls``."""
    return {f.name: f.metadata.get("doc", "") for f in dataclasses.fields(cls)}


def check(settings: Any, prefix: str) -> None:
    """Raise :class:`ConfigError` on the first field of ``settings`` outside its rule."""
    for key, rule in rules(type(settings), prefix).items():
        value = getattr(settings, key.rsplit(".", 1)[-1])
        if value is None and getattr(rule, "nullable", False):
            continue
        problem = rule.problem(value)
        if problem is not None:
            raise ConfigError(f"{key} must be {problem}, got {value!r}")


def check_at_most(settings: Any, key: str, bound: str) -> None:
    """Raise :class:`ConfigError` unless field ``key`` of ``settings`` is <= field ``bound``
    (``agent.target_min_of must be <= agent.num_critics=2, got 3``)."""
    value, limit = getattr(settings, key), getattr(settings, bound)
    if value > limit:
        prefix = f"{settings.prefix}." if settings.prefix else ""
        raise ConfigError(f"{prefix}{key} must be <= {prefix}{bound}={limit}, got {value}")
