"""The branch primitive of the backend-neutral rules: ``where``, ``both``, ``either``, ``negate``.

The package's hybrid rules (event guards, jumps, step rules: :mod:`allattitude.flight.eom`) and
the event locator (:mod:`allattitude.integrate.explicit`) are written once, over values that may
be Python/NumPy floats, NumPy arrays, CasADi ``SX``/``MX`` symbols or numba scalars.  They never
branch with ``if`` on a value; they call these functions, which each runtime binds:

========================  ==============================  ===============================
runtime                   ``where(c, a, b)``              ``both(c1, c2)``
========================  ==============================  ===============================
Python/NumPy scalars      ``a if c else b``               ``c1 and c2``
NumPy arrays              ``numpy.where(c, a, b)``        ``c1 & c2``
CasADi symbols            ``casadi.if_else(c, a, b)``     ``casadi.logic_and(c1, c2)``
numba (compiled code)     ``a if c else b``               ``c1 and c2``
========================  ==============================  ===============================

On scalars the selection is exact (no arithmetic blend), so a rule gives bit-identical
results in the Python driver and the compiled kernel.  ``casadi.if_else`` is not
short-circuiting here: both branches are built, and the derivative of the untaken one is
multiplied by zero (keep both branches finite where the rule is evaluated).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import overload

__all__ = ["where", "both", "either", "negate", "is_symbolic"]


def is_symbolic(*values: Any) -> bool:
    """True if any value is a CasADi expression (``SX``, ``MX``, ``DM``)."""
    return any(type(v).__module__.startswith("casadi") for v in values)


def _scalar(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_)) or (isinstance(v, np.ndarray) and v.ndim == 0)


def where(cond: Any, a: Any, b: Any) -> Any:
    """``a`` where ``cond`` holds, else ``b`` (see the module for each runtime's binding)."""
    if _scalar(cond):
        return a if cond else b
    if is_symbolic(cond, a, b):
        import casadi as ca

        return ca.if_else(cond, a, b)
    return np.where(cond, a, b)


def both(c1: Any, c2: Any) -> Any:
    """Logical and of two conditions."""
    if _scalar(c1) and _scalar(c2):
        return bool(c1) and bool(c2)
    if is_symbolic(c1, c2):
        import casadi as ca

        return ca.logic_and(c1, c2)
    return np.logical_and(c1, c2)


def either(c1: Any, c2: Any) -> Any:
    """Logical or of two conditions."""
    if _scalar(c1) and _scalar(c2):
        return bool(c1) or bool(c2)
    if is_symbolic(c1, c2):
        import casadi as ca

        return ca.logic_or(c1, c2)
    return np.logical_or(c1, c2)


def negate(c: Any) -> Any:
    """Logical not of a condition."""
    if _scalar(c):
        return not c
    if is_symbolic(c):
        import casadi as ca

        return ca.logic_not(c)
    return np.logical_not(c)


# -- numba bindings: plain branches on scalars (unannotated: numba compares the typing and the
# implementation signatures, annotations included) ------------------------------------------------
@overload(where)
def _where_nb(cond, a, b):
    def impl(cond, a, b):  # pragma: no cover - compiled
        return a if cond else b
    return impl


@overload(both)
def _both_nb(c1, c2):
    def impl(c1, c2):  # pragma: no cover - compiled
        return c1 and c2
    return impl


@overload(either)
def _either_nb(c1, c2):
    def impl(c1, c2):  # pragma: no cover - compiled
        return c1 or c2
    return impl


@overload(negate)
def _negate_nb(c):
    def impl(c):  # pragma: no cover - compiled
        return not c
    return impl
