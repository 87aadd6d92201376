"""All-attitude propagation: the 2006 study's methods, Euler 3-2-1, geometric integrators.

Public entry points (also re-exported lazily from :mod:`allattitude`):
:func:`propagate` (single trajectory), :func:`propagate_batch` (many, in parallel),
:func:`available_pairs`, ``METHODS``, ``INTEGRATORS``, :func:`reference_quat`.

Decisions (details in each module):

* methods ``quaternion`` (eq. 2, k λ q, default k = 10), ``dcm`` (eq. 4, default
  orthogonalisation ``"cofactor"`` = determinant-normalised eq. 5 average), ``dual_euler``
  (eqs. 7/8, switch after a completed step at |θ| = π/4 both ways by default, exact
  conversion through the DCM, Adams–Bashforth history restarted), ``euler321`` (stops with
  a failure event 1° before the vertical);
* integrators ``euler``, ``rk2`` (midpoint), ``heun``, ``rk4``, ``ab2``–``ab5`` (start-up
  ``"rk4"`` by default) for every method; ``buss1``, ``buss2``, ``rkmk4``, ``magnus4``,
  ``local_linearization`` (midpoint-frozen rate, order 2) for the quaternion only;
* quaternion k·h > 1 is refused (StepSizeError); 2kh outside the integrator's real
  stability interval warns (ConstraintStabilityWarning);
* the duration must be an integer multiple of the step (1e-9 relative), else StepSizeError;
* failures (DCM |a13| > 1 or degenerate matrix, Euler singularity, non-finite state) are
  events in ``.failures``; outputs never contain NaN (single runs end at the last good
  sample; batch rows after a stop are NaN and marked in ``.valid``).

Layout: the kinematics per method (``quaternion``, ``dcm``, ``dual_euler``, ``euler321``) and the
rate profiles (``rates``); a call's checked arguments (``options``), its scheme tables and rate
inputs (``nodes``), its plan and the memo cache (``plan``), its result (``trajectory``); the
entry points ``propagate`` and ``batch``; the compiled drivers ``_kernels`` (additive methods)
and ``_lie_kernels`` (geometric quaternion steppers); ``reference`` (the SciPy reference).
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
