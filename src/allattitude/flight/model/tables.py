"""Piecewise-cubic tables: one representation, one evaluator for NumPy, numba and CasADi.

Every table of the flight model (aerodynamic coefficients, maximum thrust, the standard
atmosphere, nodal-point control histories) is held in *piecewise power form*, the layout of
:class:`scipy.interpolate.PPoly` with the coefficient order reversed:

* 1-D: ``breaks`` (n+1,) strictly increasing, ``coefs`` (n, 4); on interval i
  (``breaks[i] <= x <= breaks[i+1]``), with ``t = x - breaks[i]``,
  ``f(x) = c[i,0] + c[i,1] t + c[i,2] t^2 + c[i,3] t^3``.
* 2-D (tensor product): ``bx`` (nx+1,), ``by`` (ny+1,), ``coefs`` (nx, ny, 4, 4);
  ``f(x, y) = sum_ab c[i,j,a,b] tx^a ty^b`` with ``tx = x - bx[i]``, ``ty = y - by[j]``.

Outside the break range the argument is clamped to the end break (the table holds its edge
value); this is the only behaviour beyond a table, on every path.  Callers that must know
(``beyond_table="raise"``, out-of-table flags) check the range themselves.

:func:`pp_eval` and :func:`pp2_eval` are written once.  They run unchanged

* on Python floats and NumPy arrays of any shape (element-wise),
* on CasADi ``SX``/``MX`` expressions (symbolic, differentiable; the interval index is a sum
  of comparisons and the coefficient lookup a ``casadi.conditional``),
* inside numba-compiled code (they are ``register_jitable``: numba compiles the same source
  where a jitted function calls them).

Only the two primitives :func:`interval_index` (which interval) and :func:`take` (one
coefficient of that interval) know the runtime; the polynomial arithmetic is shared.
Constructors build the coefficients from data: :func:`pchip` (monotone C1 Hermite, the
Fritsch-Carlson slopes of :class:`scipy.interpolate.PchipInterpolator`), :func:`hermite`
(given slopes), :func:`linear`, :func:`constant`, :func:`bicubic_hermite`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba.extending import overload, register_jitable

__all__ = [
    "Table1D",
    "Table2D",
    "pp_eval",
    "pp2_eval",
    "interval_index",
    "take",
    "pchip",
    "hermite",
    "linear",
    "constant",
    "bicubic_hermite",
    "bicubic_pchip",
    "table2d_from_1d",
    "is_symbolic",
]


class Table1D(NamedTuple):
    """A 1-D piecewise cubic: ``breaks`` (n+1,), ``coefs`` (n, 4) low order first."""

    breaks: np.ndarray
    coefs: np.ndarray

    def __call__(self, x: Any) -> Any:
        return pp_eval(x, self.breaks, self.coefs)


class Table2D(NamedTuple):
    """A tensor-product piecewise bicubic: ``bx`` (nx+1,), ``by`` (ny+1,), ``coefs`` (nx, ny, 4, 4)."""

    bx: np.ndarray
    by: np.ndarray
    coefs: np.ndarray

    def __call__(self, x: Any, y: Any) -> Any:
        return pp2_eval(x, y, self.bx, self.by, self.coefs)


# ----------------------------------------------------------------------------------------------
# The two runtime primitives
# ----------------------------------------------------------------------------------------------

def is_symbolic(x: Any) -> bool:
    """True for CasADi expressions (SX, MX, DM)."""
    return type(x).__module__.startswith("casadi")


def interval_index(x: Any, breaks: np.ndarray) -> Any:
    """Index i of the interval ``[breaks[i], breaks[i+1]]`` holding ``x`` (x already clamped).

    Interior breaks belong to the interval on their right; the last break to the last
    interval.  Numeric: an integer (array); CasADi: an integer-valued expression.
    """
    if is_symbolic(x):
        out = 0.0 * x
        for k in range(1, len(breaks) - 1):
            out = out + (x >= float(breaks[k]))
        return out
    i = np.searchsorted(breaks, x, side="right") - 1
    return np.clip(i, 0, len(breaks) - 2)


def take(c: np.ndarray, i: Any) -> Any:
    """``c[i]`` of a 1-D numeric array at a (numeric or symbolic) integer index."""
    if is_symbolic(i):
        import casadi as ca

        kind = ca.MX if "MX" in type(i).__name__ else ca.SX  # also NumPy mode's ArrayInterfaceMX/SX
        return ca.conditional(kind(i), [kind(float(v)) for v in c], kind(0.0))
    return c[i]


@overload(interval_index, jit_options={"error_model": "numpy"})
def _interval_index_nb(x, breaks):
    def impl(x, breaks):
        i = np.searchsorted(breaks, x, side="right") - 1
        n = breaks.shape[0] - 2
        return min(max(i, 0), n)
    return impl


@overload(take, jit_options={"error_model": "numpy"})
def _take_nb(c, i):
    def impl(c, i):
        return c[i]
    return impl


@register_jitable
def _clamp(x: Any, lo: float, hi: float) -> Any:
    return np.minimum(np.maximum(x, lo), hi)


# ----------------------------------------------------------------------------------------------
# The evaluators (one source, three runtimes)
# ----------------------------------------------------------------------------------------------

@register_jitable
def pp_eval(x: Any, breaks: np.ndarray, coefs: np.ndarray) -> Any:
    """Value of the 1-D table ``(breaks, coefs)`` at ``x`` (clamped to the break range).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX
    breaks : ndarray, shape (n+1,)
    coefs : ndarray, shape (n, 4)
        Local power-form coefficients, low order first.
    """
    xc = _clamp(x, breaks[0], breaks[-1])
    i = interval_index(xc, breaks)
    t = xc - take(breaks, i)
    return ((take(coefs[:, 3], i) * t + take(coefs[:, 2], i)) * t + take(coefs[:, 1], i)) * t \
        + take(coefs[:, 0], i)


@register_jitable
def pp_slope(x: Any, breaks: np.ndarray, coefs: np.ndarray) -> Any:
    """d/dx of the 1-D table at ``x``; 0 outside the break range (the table holds its edge value)."""
    xc = _clamp(x, breaks[0], breaks[-1])
    i = interval_index(xc, breaks)
    t = xc - take(breaks, i)
    inside = (x >= breaks[0]) * (x <= breaks[-1])
    return inside * ((3.0 * take(coefs[:, 3], i) * t + 2.0 * take(coefs[:, 2], i)) * t + take(coefs[:, 1], i))


@register_jitable
def pp2_eval(x: Any, y: Any, bx: np.ndarray, by: np.ndarray, coefs: np.ndarray) -> Any:
    """Value of the 2-D table ``(bx, by, coefs)`` at ``(x, y)`` (each clamped to its range).

    ``coefs`` has shape (nx, ny, 4, 4); the lookup uses the flat patch index ``i ny + j``.
    """
    ny = by.shape[0] - 1
    xc = _clamp(x, bx[0], bx[-1])
    yc = _clamp(y, by[0], by[-1])
    i = interval_index(xc, bx)
    j = interval_index(yc, by)
    tx = xc - take(bx, i)
    ty = yc - take(by, j)
    k = i * ny + j
    flat = coefs.reshape((-1, 16))
    out = 0.0 * tx
    for a in range(3, -1, -1):
        row = ((take(flat[:, 4 * a + 3], k) * ty + take(flat[:, 4 * a + 2], k)) * ty
               + take(flat[:, 4 * a + 1], k)) * ty + take(flat[:, 4 * a], k)
        out = out * tx + row
    return out


# ----------------------------------------------------------------------------------------------
# Constructors (numeric, at set-up time)
# ----------------------------------------------------------------------------------------------

def _check_nodes(x: Any, name: str) -> np.ndarray:
    from ...errors import InputError

    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)) or np.any(np.diff(x) <= 0.0):
        raise InputError(f"{name}: nodes must be a finite, strictly increasing 1-D array of >= 2 values")
    return x


def _hermite_matrix(h: np.ndarray) -> np.ndarray:
    """(n, 4, 4) maps (y0, y1, d0, d1) of each interval to its power coefficients (c0..c3)."""
    n = h.shape[0]
    m = np.zeros((n, 4, 4))
    m[:, 0, 0] = 1.0
    m[:, 1, 2] = 1.0
    m[:, 2, 0], m[:, 2, 1], m[:, 2, 2], m[:, 2, 3] = -3.0 / h**2, 3.0 / h**2, -2.0 / h, -1.0 / h
    m[:, 3, 0], m[:, 3, 1], m[:, 3, 2], m[:, 3, 3] = 2.0 / h**3, -2.0 / h**3, 1.0 / h**2, 1.0 / h**2
    return m


def hermite(x: Any, y: Any, dydx: Any, name: str = "table") -> Table1D:
    """Cubic Hermite through ``(x, y)`` with slopes ``dydx`` at the nodes (C1)."""
    x = _check_nodes(x, name)
    y = np.asarray(y, dtype=float)
    d = np.asarray(dydx, dtype=float)
    g = np.stack([y[:-1], y[1:], d[:-1], d[1:]], axis=1)
    return Table1D(x, np.einsum("nij,nj->ni", _hermite_matrix(np.diff(x)), g))


def pchip(x: Any, y: Any, name: str = "table") -> Table1D:
    """Monotone C1 cubic (PCHIP, Fritsch-Carlson slopes) through ``(x, y)``."""
    from scipy.interpolate import PchipInterpolator

    x = _check_nodes(x, name)
    y = np.asarray(y, dtype=float)
    return hermite(x, y, PchipInterpolator(x, y).derivative()(x), name)


def linear(x: Any, y: Any, name: str = "table") -> Table1D:
    """Piecewise linear through ``(x, y)`` (``numpy.interp`` with end hold)."""
    x = _check_nodes(x, name)
    y = np.asarray(y, dtype=float)
    c = np.zeros((x.size - 1, 4))
    c[:, 0] = y[:-1]
    c[:, 1] = np.diff(y) / np.diff(x)
    return Table1D(x, c)


def constant(value: float, lo: float = 0.0, hi: float = 1.0) -> Table1D:
    """A table that is ``value`` everywhere."""
    c = np.zeros((1, 4))
    c[0, 0] = float(value)
    return Table1D(np.array([float(lo), float(hi)]), c)


def bicubic_hermite(x: Any, y: Any, z: Any, zx: Any, zy: Any, zxy: Any, name: str = "table") -> Table2D:
    """Tensor-product bicubic Hermite from values and derivatives at the grid nodes (C1).

    ``z, zx, zy, zxy`` have shape (len(x), len(y)): value, d/dx, d/dy, d2/dxdy.
    """
    x = _check_nodes(x, f"{name} (x)")
    y = _check_nodes(y, f"{name} (y)")
    z, zx, zy, zxy = (np.asarray(a, dtype=float) for a in (z, zx, zy, zxy))
    mx = _hermite_matrix(np.diff(x))  # (nx, 4, 4)
    my = _hermite_matrix(np.diff(y))
    # geometry per patch: rows (value@x0, value@x1, slope@x0, slope@x1) x columns (same in y)
    g = np.empty((x.size - 1, y.size - 1, 4, 4))
    for a, (val, dval, di) in enumerate(((z, zy, 0), (z, zy, 1), (zx, zxy, 0), (zx, zxy, 1))):
        rows = slice(di, di + x.size - 1)  # node x_i (di = 0) or x_i+1 (di = 1) of each patch
        g[:, :, a, 0] = val[rows, :-1]
        g[:, :, a, 1] = val[rows, 1:]
        g[:, :, a, 2] = dval[rows, :-1]
        g[:, :, a, 3] = dval[rows, 1:]
    coefs = np.einsum("iak,ijkl,jbl->ijab", mx, g, my)
    return Table2D(x, y, coefs)


def bicubic_pchip(x: Any, y: Any, z: Any, name: str = "table") -> Table2D:
    """Bicubic Hermite whose node slopes are PCHIP slopes along each grid line.

    Cross derivative: the PCHIP slope along y of the x-slopes (C1 surface through every node).
    """
    from scipy.interpolate import PchipInterpolator

    x = _check_nodes(x, f"{name} (x)")
    y = _check_nodes(y, f"{name} (y)")
    z = np.asarray(z, dtype=float)
    zx = PchipInterpolator(x, z, axis=0).derivative()(x)
    zy = PchipInterpolator(y, z, axis=1).derivative()(y)
    zxy = PchipInterpolator(y, zx, axis=1).derivative()(y)
    return bicubic_hermite(x, y, z, zx, zy, zxy, name)


def table2d_from_1d(t: Table1D, y_lo: float = 0.0, y_hi: float = 1.0) -> Table2D:
    """A 2-D table ``f(x, y) = t(x)`` (constant in y)."""
    coefs = np.zeros((t.coefs.shape[0], 1, 4, 4))
    coefs[:, 0, :, 0] = t.coefs
    return Table2D(t.breaks, np.array([float(y_lo), float(y_hi)]), coefs)
