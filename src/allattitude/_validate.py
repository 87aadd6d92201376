"""Small input checks shared by the whole package (raise typed errors that name the argument)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import InputError, NonFiniteError, ShapeError, UnknownNameError


def as_float_array(x: Any, name: str, *, trailing: tuple[int, ...] | None = None) -> np.ndarray:
    """Convert ``x`` to a float64 array, check it is finite and (optionally) its trailing shape.

    Parameters
    ----------
    x : array_like
        The value to check.
    name : str
        Argument name used in error messages.
    trailing : tuple of int, optional
        Required trailing dimensions, e.g. ``(4,)`` for quaternions or ``(3, 3)`` for matrices.
    """
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name}: cannot be read as a float array ({exc})") from None
    if trailing is not None:
        k = len(trailing)
        if arr.ndim < k or tuple(arr.shape[arr.ndim - k :]) != tuple(trailing):
            raise ShapeError(f"{name}: expected shape (..., {', '.join(map(str, trailing))}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        where = tuple(int(i) for i in bad[0]) if bad.size else ()
        raise NonFiniteError(f"{name}: contains NaN or infinity (first at index {where})")
    return arr


def positive_float(x: Any, name: str, error: type = InputError) -> float:
    """Return ``x`` as a finite float > 0, else raise ``error`` (InputError; StepSizeError for steps).

    A non-finite value raises :class:`NonFiniteError` unless ``error`` is more specific.
    """
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise error(f"{name}: expected a positive number, got {x!r}") from None
    if not math.isfinite(v):
        raise (NonFiniteError if error is InputError else error)(f"{name}: must be finite, got {v}")
    if v <= 0.0:
        raise error(f"{name}: must be > 0, got {v}")
    return v


def choose(name: str, value: str, valid: "dict[str, Any] | list[str] | tuple[str, ...]", what: str) -> str:
    """Check that ``value`` is one of ``valid``; the error lists the valid names."""
    keys = list(valid)
    if not isinstance(value, str) or value not in keys:
        raise UnknownNameError(f"{name}: unknown {what} {value!r}; valid: {', '.join(sorted(keys))}")
    return value
