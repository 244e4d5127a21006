"""Shared timing helpers for the benchmark scripts (run as `python benchmarks/bench_*.py`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best(fn: Callable[[], Any], repeat: int) -> float:
    """Best wall time in seconds of `repeat` calls (after one warm-up call)."""
    fn()
    t = float("inf")
    for _ in range(repeat):
        a = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - a)
    return t


def fmt_time(sec: float) -> str:
    """A duration in a fixed-width column: µs, ms or s."""
    if sec < 1e-3:
        return f"{sec * 1e6:8.2f} µs"
    if sec < 1.0:
        return f"{sec * 1e3:8.2f} ms"
    return f"{sec:8.3f} s "
