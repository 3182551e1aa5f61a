"""Schedules written as strings in config, as DrQ-v2: ``0.1`` or ``linear(init,final,duration)``."""

from __future__ import annotations

import re

_LINEAR = re.compile(r"^linear\(\s*([^,]+),\s*([^,]+),\s*([^,]+)\)$")


def parse_schedule(spec: str | float):
    """Validate a schedule spec; returns a function ``step -> value``."""
    if isinstance(spec, (int, float)):
        value = float(spec)
        return lambda step: value
    spec = str(spec).strip()
    try:
        value = float(spec)
        return lambda step: value
    except ValueError:
        pass
    match = _LINEAR.match(spec)
    if not match:
        raise ValueError(
            f"bad schedule {spec!r}: expected a number or 'linear(init,final,duration)'"
        )
    init, final, duration = (float(g) for g in match.groups())
    if duration <= 0:
        raise ValueError(f"bad schedule {spec!r}: duration must be > 0")

    def linear(step: float) -> float:
        mix = min(max(step / duration, 0.0), 1.0)
        return (1.0 - mix) * init + mix * final

    return linear


def schedule(spec: str | float, step: float) -> float:
    """Value of ``spec`` at ``step``."""
    return parse_schedule(spec)(step)


def schedule_range(spec: str | float) -> tuple[float, float]:
    """``(min, max)`` a schedule takes over all steps (a linear one's ends)."""
    fn = parse_schedule(spec)
    ends = (fn(0), fn(float("inf")))
    return min(ends), max(ends)
