"""Compile the study's kernels ahead of it, from the other end, in another process.

The study's first run takes most of its time compiling its 42 numba kernels (one per method x
integrator variant, each cached on disk), one core.  :func:`warm_kernels`, called in a second
process while the study runs, compiles the same kernels in the reverse of the order the study
first asks for them; the study then loads those from numba's on-disk cache instead of compiling
them, so the two processes meet in the middle.  The kernels are the very same (the same factory,
the same cache entry), so every number and timing of the study is unchanged.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

from ...errors import AllAttitudeError
from .runs import _propagate, _specs

__all__ = ["LOADED_CPU_S", "warm_kernels"]


#: a kernel whose first call here takes less CPU than this was loaded from numba's disk cache:
#: the study has compiled it already, so the two processes have met
LOADED_CPU_S = 0.3


def warm_kernels(stop: Callable[[], bool] = lambda: False, quick: bool = False) -> int:
    """Compile the study's kernels, the last it asks for first, until ``stop()`` or until one of
    them comes from the disk cache (the study got there first); returns how many it compiled."""
    import time

    seen: set[tuple] = set()
    n = 0
    for s in reversed(_specs(quick)):
        # the configurations that share a kernel (steps, dcm corrections, k != 0) are run once
        kernel = (s.method, s.integrator, s.options.get("startup"), s.method == "quaternion" and s.options.get("k") == 0)
        if kernel in seen:
            continue
        seen.add(kernel)
        if stop():
            break
        c0 = time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                _propagate(2 * s.step_s, s.step_s, s.method, s.integrator, s.options)
            except AllAttitudeError:  # a refused configuration compiles nothing
                continue
        if time.process_time() - c0 < LOADED_CPU_S:
            break
        n += 1
    return n
