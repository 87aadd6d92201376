"""All-attitude propagation: the 2006 study's methods, Euler 3-2-1, geometric integrators.

Public entry points (also re-exported lazily from :mod:`allattitude`):
:func:`propagate` (single trajectory), :func:`propagate_batch` (many, in parallel),
:func:`available_pairs`, ``METHODS``, ``INTEGRATORS``.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .propagate import (
    GEOMETRIC_INTEGRATORS,
    INTEGRATORS,
    METHODS,
    FailureEvent,
    Trajectory,
    UnsupportedCombinationError,
    available_pairs,
    propagate,
)

__all__ = [
    "GEOMETRIC_INTEGRATORS",
    "INTEGRATORS",
    "METHODS",
    "FailureEvent",
    "Trajectory",
    "UnsupportedCombinationError",
    "available_pairs",
    "propagate",
    "propagate_batch",
    "reference_quat",
]

_LAZY = {
    "propagate_batch": ("allattitude.attitude.batch", "propagate_batch"),
    "reference_quat": ("allattitude.attitude.reference", "reference_quat"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        mod, attr = _LAZY[name]
        return getattr(import_module(mod), attr)
    raise AttributeError(f"module 'allattitude.attitude' has no attribute {name!r}")
