"""Small numeric helpers shared by the study's modules."""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _wrap(x: np.ndarray) -> np.ndarray:
    """Wrap angles [rad] to (−π, π] (the package's one wrap)."""
    from ...rotation.angles import wrap_angle

    return np.asarray(wrap_angle(x))


def _f(x: Any) -> float | None:
    """Finite float, or None (for JSON; NaN/inf are never written)."""
    if x is None:
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _unit(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _attitude_error(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Attitude error angle [rad] between quaternion arrays (normalized first: the norm error
    of the quaternion method is reported separately, not mixed into the attitude error)."""
    from ...rotation import attitude_error

    return np.asarray(attitude_error(_unit(qa), _unit(qb)), dtype=np.float64)
