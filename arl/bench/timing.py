"""Repeat-and-take-the-median timing, shared by all benchmarks."""

from __future__ import annotations

import statistics
import time
from typing import Callable


def rate(fn: Callable[[], int]) -> float:
    t0 = time.perf_counter()
    n = fn()
    return n / (time.perf_counter() - t0)


def interleaved(fns: dict[str, Callable[[], int]], repeats: int = 5, warmup: int = 1) -> dict[str, list[float]]:
    """Items/s of each function, run in turn in every repeat.

    Interleaving matters on a shared machine: a slow spell then hits both sides of a
    comparison instead of one.
    """
    for _ in range(warmup):
        for fn in fns.values():
            fn()
    out: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            out[name].append(rate(fn))
    return out


def summary(rates: list[float]) -> dict:
    return {"median": statistics.median(rates), "min": min(rates), "max": max(rates), "repeats": len(rates)}
