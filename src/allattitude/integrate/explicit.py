"""One explicit Runge-Kutta step from a Butcher tableau, for NumPy right-hand sides.

The compiled flight kernels (:mod:`allattitude.flight._kernel`) run the same arithmetic in
the same order (stage sums in tableau order, then ``y + h * sum_i b_i k_i``), so the Python
and compiled drivers differ only by the rounding of the functions they call.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .tableaus import ButcherTableau

__all__ = ["rk_step"]


def rk_step(f: Callable[[float, np.ndarray], np.ndarray], s: float, y: np.ndarray, h: float,
            tab: ButcherTableau) -> np.ndarray:
    """``y(s + h)`` by one step of the explicit method ``tab`` of ``y' = f(s, y)``.

    Parameters
    ----------
    f : callable
        ``f(s, y) -> dy/ds`` (array of the shape of ``y``).
    s, h : float
        Start of the step and its length.
    y : ndarray
    tab : ButcherTableau
        Explicit (strictly lower-triangular ``A``).
    """
    A, b, c = tab.A, tab.b, tab.c
    k: list[np.ndarray] = []
    for i in range(b.shape[0]):
        yi = y
        for j in range(i):
            if A[i, j] != 0.0:
                yi = yi + (h * A[i, j]) * k[j]
        k.append(f(s + c[i] * h, yi))
    incr = b[0] * k[0]
    for i in range(1, b.shape[0]):
        if b[i] != 0.0:
            incr = incr + b[i] * k[i]
    return y + h * incr
