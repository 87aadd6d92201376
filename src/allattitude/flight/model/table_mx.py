"""CasADi MX forms of the piecewise-cubic tables: one B-spline node per table, or plain gathers.

A piecewise cubic that is continuous at its breaks is exactly a cubic B-spline with triple
interior knots; :func:`mx_table` builds that node from a power-form record of
:mod:`allattitude.flight.model.tables`, whose evaluators call it on MX arguments
(:func:`is_mx`; in numba-compiled code both are compiled away).  :func:`mx_lookup` switches to
``casadi.low`` searches and parametric-index gathers (faster generated C for a plain step).
Also :func:`is_symbolic`, the one test for CasADi expressions the tables use.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

import numpy as np
from numba.extending import overload

from ...errors import UnknownNameError

__all__ = ["MX_LOOKUPS", "is_mx", "is_symbolic", "mx_lookup", "mx_table"]


def is_symbolic(x: Any) -> bool:
    """True for CasADi expressions (SX, MX, DM)."""
    return type(x).__module__.startswith("casadi")


def _kind(x: Any) -> Any:
    import casadi as ca

    return ca.MX if "MX" in type(x).__name__ else ca.SX  # also NumPy mode's ArrayInterfaceMX/SX


#: How the evaluators build tables on MX: "bspline" (one B-spline node, the default: cheap
#: derivatives for optimizers) or "gather" (a ``casadi.low`` search and parametric-index gathers:
#: faster generated C for a plain step).  Set only through :func:`mx_lookup`.
MX_LOOKUPS = ("bspline", "gather")
_MX_LOOKUP = ["bspline"]


@contextmanager
def mx_lookup(form: str) -> Iterator[None]:
    """Build MX tables as ``form`` (:data:`MX_LOOKUPS`) inside the ``with`` block."""
    if form not in MX_LOOKUPS:
        raise UnknownNameError(f"unknown MX table form {form!r}; valid: {', '.join(MX_LOOKUPS)}")
    _MX_LOOKUP.append(form)
    try:
        yield
    finally:
        _MX_LOOKUP.pop()


def is_mx(x: Any) -> bool:
    """True for CasADi MX expressions while tables are built as B-splines (numba: always False,
    the branch is compiled away)."""
    return is_symbolic(x) and _kind(x).__name__ == "MX" and _MX_LOOKUP[-1] == "bspline"


@overload(is_mx, inline="always")
def _is_mx_nb(x):
    return lambda x: False


_BSPLINES: dict[tuple[int, int], tuple[np.ndarray, Any]] = {}


def _bernstein_matrix(h: float) -> np.ndarray:
    """Power-form coefficients (c0..c3) on [0, h] -> the four Bernstein control values."""
    from math import comb

    m = np.zeros((4, 4))
    for j in range(4):
        for k in range(j + 1):
            m[j, k] = comb(j, k) / comb(3, k) * h ** k
    return m


def _spline_index(n: int) -> list[tuple[int, int]]:
    """B-spline coefficient k -> (piece, Bernstein index) for a C0 cubic with triple interior knots."""
    out = [(i, a) for i in range(n) for a in range(3)]
    out.append((n - 1, 3))
    return out


def _knots(b: np.ndarray) -> list[float]:
    return [float(b[0])] * 4 + [float(v) for v in b[1:-1] for _ in range(3)] + [float(b[-1])] * 4


def _bspline_of_record(data: np.ndarray, o: int, dims: int) -> tuple[list, np.ndarray]:
    """(knots per dimension, coefficients in column-major order) of a 1-D or 2-D record.

    A piecewise cubic that is continuous at its breaks (every table here is: linear tables have
    kinks) is exactly a cubic B-spline with every interior break a triple knot; its coefficients
    are the Bernstein control values of the pieces, each junction value once.  Cached per
    (array, offset).
    """
    key = (id(data), o)
    hit = _BSPLINES.get(key)
    if hit is not None and hit[0] is data:
        return hit[1]
    if dims == 1:
        n = int(data[o])
        b = np.asarray(data[o + 1:o + 2 + n])
        c = np.asarray(data[o + 2 + n:o + 2 + 5 * n]).reshape(n, 4)
        bern = [_bernstein_matrix(b[i + 1] - b[i]) @ c[i] for i in range(n)]
        coef = np.array([bern[i][a] for i, a in _spline_index(n)])
        out = ([_knots(b)], coef)
    else:
        nx, ny = int(data[o]), int(data[o + 1])
        bx = np.asarray(data[o + 2:o + 3 + nx])
        by = np.asarray(data[o + 3 + nx:o + 4 + nx + ny])
        c2 = np.asarray(data[o + 4 + nx + ny:o + 4 + nx + ny + 16 * nx * ny]).reshape(nx, ny, 4, 4)
        bern2 = np.empty_like(c2)
        for i in range(nx):
            mx = _bernstein_matrix(bx[i + 1] - bx[i])
            for j in range(ny):
                bern2[i, j] = mx @ c2[i, j] @ _bernstein_matrix(by[j + 1] - by[j]).T
        grid = np.array([[bern2[i, j, a, b_] for (j, b_) in _spline_index(ny)] for (i, a) in _spline_index(nx)])
        out = ([_knots(bx), _knots(by)], grid.ravel(order="F"))
    _BSPLINES[key] = (data, out)
    return out


def mx_table(xs: tuple, data: np.ndarray, o: int) -> Any:
    """The table at (already clamped) MX arguments as one CasADi B-spline node.

    The same piecewise cubic as the power-form record (re-expressed exactly; values agree to
    rounding, ~1e-15 relative), but one node with its own derivatives instead of an interval
    search, a gather and Horner arithmetic: the optimizer's Jacobians and Hessians of the
    tables cost a fraction (measured in ``docs/optimization.md``).
    """
    import casadi as ca

    knots, coef = _bspline_of_record(data, o, len(xs))
    arg = ca.vertcat(*[ca.MX(x) for x in xs])
    return ca.bspline(arg, ca.DM(coef).T, knots, [3] * len(xs), 1, {})


@overload(mx_table)
def _mx_table_nb(xs, data, o):
    return lambda xs, data, o: 0.0
