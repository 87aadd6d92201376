"""The one angle wrap of the package."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._typing import ArrayLike

from ..errors import InputError

__all__ = ["wrap_angle"]


def wrap_angle(a: ArrayLike) -> Any:
    """Wrap angles (rad) into (-pi, pi]; a float for a float, an array otherwise.

    Exact remainder arithmetic (``numpy.remainder``), then -pi is mapped to pi.
    """
    try:
        a = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"wrap_angle: expected angles in rad (numbers), got {type(a).__name__} {a!r:.40}") from None
    w = np.remainder(a + math.pi, 2.0 * math.pi) - math.pi
    w = np.where(w <= -math.pi, w + 2.0 * math.pi, w)
    return float(w) if np.ndim(w) == 0 else w
