"""Wall-clock timing helpers shared by the studies and the benchmarks.

Timings on a shared machine are noisy; every figure is the minimum (and the median) of
several repeats, each long enough (``min_seconds``) to swamp the timer's resolution.
The minimum estimates the cost without interference; the median shows how noisy it was.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["Timing", "time_call"]


@dataclass(frozen=True)
class Timing:
    """Result of :func:`time_call`: seconds per call over the repeats."""

    min_s: float
    median_s: float
    repeats: int
    calls_per_repeat: int

    def as_dict(self) -> dict[str, float | int]:
        """JSON-ready mapping."""
        return {"min_s": self.min_s, "median_s": self.median_s, "repeats": self.repeats,
                "calls_per_repeat": self.calls_per_repeat}


def time_call(fn: Callable[[], object], *, repeats: int = 5, min_seconds: float = 0.02,
              warmup: bool = True) -> Timing:
    """Time ``fn()`` (seconds per call), ``repeats`` times, each repeat at least ``min_seconds`` long.

    Parameters
    ----------
    fn : callable
        Called with no arguments; its result is discarded.
    repeats : int
        Number of timed repeats (>= 1).
    min_seconds : float
        Each repeat loops ``fn`` until this much time has passed (the loop count is fixed after
        the first repeat, so every repeat does the same work).
    warmup : bool
        Call ``fn`` once untimed first (numba compilation, cache loading, first-touch allocation).
    """
    if warmup:
        fn()
    repeats = max(1, int(repeats))
    # choose the number of calls per repeat from one timed call
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-9)
    calls = max(1, int(min_seconds / one + 0.999))
    per_call = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        per_call.append((time.perf_counter() - t0) / calls)
    return Timing(min(per_call), statistics.median(per_call), repeats, calls)
