"""Timing helpers shared by the benchmark scripts (imported as ``timing``: the scripts run from
``benchmarks/perf/``)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import torch


def sync(device) -> None:
    """Wait for queued GPU work (a no-op on the CPU)."""
    if torch.device(device).type == "cuda":
        torch.cuda.synchronize()


def time_ms(
    fn: Callable[[], object], repeats: int, warmup: int = 3, device="cpu"
) -> tuple[list[float], object]:
    """Milliseconds of ``repeats`` calls of ``fn`` after ``warmup`` untimed ones (caches,
    allocator, lazy init), each synced on ``device``; and the last call's result."""
    for _ in range(warmup):
        fn()
    times, out = [], None
    for _ in range(repeats):
        sync(device)
        t0 = time.perf_counter()
        out = fn()
        sync(device)
        times.append(1e3 * (time.perf_counter() - t0))
    return times, out


def fmt(times: list[float], digits: int = 1) -> str:
    """``median (min-max)``."""
    return (
        f"{statistics.median(times):.{digits}f} ({min(times):.{digits}f}-{max(times):.{digits}f})"
    )
