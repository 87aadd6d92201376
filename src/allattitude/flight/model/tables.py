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

Evaluation works on a *record*: the table flattened into a float64 array at an offset,
``[n, breaks..., coefs row-major...]`` (1-D) or ``[nx, ny, bx..., by..., coefs...]`` (2-D),
so that many tables live in one array (:class:`~allattitude.flight.model.forces.FlightParams`
holds all of an aircraft's in one) and compiled code reads them by index arithmetic, with no
array views.  :func:`table_eval`, :func:`table2_eval` and :func:`table_slope` are written
once and run unchanged

* on Python floats and NumPy arrays of any shape (element-wise),
* on CasADi ``SX``/``MX`` expressions (symbolic, differentiable; on SX the interval index is a
  sum of comparisons and the coefficient lookup a ``casadi.conditional``; on MX the evaluators
  hand the clamped argument to :func:`mx_table`, one ``casadi.bspline`` node holding the same
  cubic pieces -- a continuous piecewise cubic is exactly a cubic B-spline with triple interior
  knots --
  whose derivatives CasADi knows; inside ``with mx_lookup("gather")`` (and always for
  :func:`table_slope`) MX uses one ``casadi.low`` search and parametric-index gathers, which
  generate faster plain C),
* inside numba-compiled code (``register_jitable``: numba compiles the same source where a jitted
  function calls them; only the two leaf primitives are inlined -- inlining the evaluators too
  measured 15 % faster kernels for 5x the compile time).

Only the primitives :func:`locate` (which interval) and :func:`fetch` (one entry of a record
at that interval) know the runtime; the polynomial arithmetic is shared.  Constructors build
the coefficients from data: :func:`pchip` (monotone C1 Hermite, the Fritsch-Carlson slopes of
:class:`scipy.interpolate.PchipInterpolator`), :func:`hermite` (given slopes), :func:`linear`,
:func:`constant`, :func:`bicubic_hermite`, :func:`bicubic_pchip`.  The MX B-spline form
(:func:`mx_table`, :func:`mx_lookup`) lives in :mod:`allattitude.flight.model.table_mx`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba.extending import overload, register_jitable

from .table_mx import MX_LOOKUPS, _kind, is_mx, is_symbolic, mx_lookup, mx_table  # noqa: F401  (re-exported)

__all__ = [
    "Table1D",
    "Table2D",
    "table_eval",
    "table2_eval",
    "table_slope",
    "locate",
    "fetch",
    "pack_records",
    "pchip",
    "hermite",
    "linear",
    "constant",
    "bicubic_hermite",
    "bicubic_pchip",
    "table2d_from_1d",
    "is_symbolic",
    "mx_lookup",
    "MX_LOOKUPS",
]


class Table1D(NamedTuple):
    """A 1-D piecewise cubic: ``breaks`` (n+1,), ``coefs`` (n, 4) low order first."""

    breaks: np.ndarray
    coefs: np.ndarray

    def record(self) -> np.ndarray:
        """The flat record ``[n, breaks..., coefs...]`` read by :func:`table_eval`."""
        n = self.coefs.shape[0]
        return np.concatenate([[float(n)], np.asarray(self.breaks, dtype=float).ravel(),
                               np.asarray(self.coefs, dtype=float).ravel()])

    def __call__(self, x: Any) -> Any:
        return table_eval(_prepare(x), self.record(), 0)


class Table2D(NamedTuple):
    """A tensor-product piecewise bicubic: ``bx`` (nx+1,), ``by`` (ny+1,), ``coefs`` (nx, ny, 4, 4)."""

    bx: np.ndarray
    by: np.ndarray
    coefs: np.ndarray

    def record(self) -> np.ndarray:
        """The flat record ``[nx, ny, bx..., by..., coefs...]`` read by :func:`table2_eval`."""
        nx, ny = self.coefs.shape[:2]
        return np.concatenate([[float(nx), float(ny)], np.asarray(self.bx, dtype=float).ravel(),
                               np.asarray(self.by, dtype=float).ravel(), np.asarray(self.coefs, dtype=float).ravel()])

    def __call__(self, x: Any, y: Any) -> Any:
        return table2_eval(_prepare(x), _prepare(y), self.record(), 0)


def pack_records(tables: list) -> tuple[np.ndarray, list[int]]:
    """Records of several tables in one contiguous float64 array, and the offset of each."""
    recs, offs, o = [], [], 0
    for t in tables:
        r = t.record()
        recs.append(r)
        offs.append(o)
        o += r.size
    return np.ascontiguousarray(np.concatenate(recs), dtype=np.float64), offs


def _prepare(x: Any) -> Any:
    if is_symbolic(x):
        import casadi as ca

        ca.GlobalOptions.setNumpyMode(1)
    return x


# ----------------------------------------------------------------------------------------------
# The runtime primitives
# ----------------------------------------------------------------------------------------------

def locate(x: Any, data: np.ndarray, start: int, n: int) -> Any:
    """Interval index i in [0, n-1] of ``x`` among the n+1 breaks ``data[start : start+n+1]``.

    The largest i with ``breaks[i] <= x`` (interior breaks belong to the interval on their
    right), clipped to [0, n-1].  Numeric: an integer (array); CasADi: an integer-valued
    expression (a sum of comparisons).
    """
    if is_symbolic(x):
        if _kind(x).__name__ == "MX":  # one lookup node (CasADi's own interval search)
            import casadi as ca

            return ca.low(ca.DM(np.asarray(data[start:start + n + 1], dtype=float)), ca.MX(x))
        out = 0.0 * x
        for k in range(1, n):
            out = out + (x >= float(data[start + k]))
        return out
    i = np.searchsorted(data[start:start + n + 1], x, side="right") - 1
    return np.clip(i, 0, n - 1)


def fetch(data: np.ndarray, base: int, stride: int, count: int, i: Any) -> Any:
    """``data[base + stride * i]`` for a (numeric or symbolic) index i in [0, count-1]."""
    if is_symbolic(i):
        import casadi as ca

        kind = _kind(i)
        values = np.asarray(data[base:base + stride * (count - 1) + 1:stride], dtype=float)
        if kind is ca.MX:  # parametric indexing: one gather node instead of a chain of if-else
            return ca.MX(ca.DM(values))[ca.MX(i)]
        return ca.conditional(kind(i), [kind(float(v)) for v in values], kind(0.0))
    return data[base + stride * i]


@overload(locate, jit_options={"error_model": "numpy"})
def _locate_nb(x, data, start, n):
    def impl(x, data, start, n):
        lo, hi = 0, n - 1
        while lo < hi:  # binary search for the last break <= x
            mid = (lo + hi + 1) // 2
            if data[start + mid] <= x:
                lo = mid
            else:
                hi = mid - 1
        return lo
    return impl


@overload(fetch, jit_options={"error_model": "numpy"}, inline="always")
def _fetch_nb(data, base, stride, count, i):
    def impl(data, base, stride, count, i):
        return data[base + stride * i]
    return impl


@register_jitable(inline="always")
def _clamp(x: Any, lo: float, hi: float) -> Any:
    return np.minimum(np.maximum(x, lo), hi)


# ----------------------------------------------------------------------------------------------
# The evaluators (one source, three runtimes)
# ----------------------------------------------------------------------------------------------

@register_jitable
def table_eval(x: Any, data: np.ndarray, o: int) -> Any:
    """Value at ``x`` of the 1-D table whose record starts at ``data[o]`` (x clamped to its breaks).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX
    data : ndarray, float64
        Holds the record ``[n, breaks (n+1), coefs (n x 4, row-major)]`` at offset ``o``.
    o : int
    """
    n = int(data[o])
    xc = _clamp(x, data[o + 1], data[o + 1 + n])
    if is_mx(xc):  # CasADi MX: one B-spline node (the same cubic pieces); dead code elsewhere
        return mx_table((xc,), data, o)
    i = locate(xc, data, o + 1, n)
    t = xc - fetch(data, o + 1, 1, n, i)
    c = o + 2 + n
    return ((fetch(data, c + 3, 4, n, i) * t + fetch(data, c + 2, 4, n, i)) * t
            + fetch(data, c + 1, 4, n, i)) * t + fetch(data, c, 4, n, i)


@register_jitable
def table_slope(x: Any, data: np.ndarray, o: int) -> Any:
    """d/dx of the 1-D table at ``x``; 0 outside its breaks (the table holds its edge value)."""
    n = int(data[o])
    lo, hi = data[o + 1], data[o + 1 + n]
    xc = _clamp(x, lo, hi)
    i = locate(xc, data, o + 1, n)
    t = xc - fetch(data, o + 1, 1, n, i)
    c = o + 2 + n
    inside = (x >= lo) * (x <= hi)
    return inside * ((3.0 * fetch(data, c + 3, 4, n, i) * t + 2.0 * fetch(data, c + 2, 4, n, i)) * t
                     + fetch(data, c + 1, 4, n, i))


@register_jitable
def table2_eval(x: Any, y: Any, data: np.ndarray, o: int) -> Any:
    """Value at ``(x, y)`` of the 2-D table whose record starts at ``data[o]`` (each clamped).

    Record: ``[nx, ny, bx (nx+1), by (ny+1), coefs (nx x ny x 4 x 4, row-major)]``.
    """
    nx = int(data[o])
    ny = int(data[o + 1])
    obx = o + 2
    oby = obx + nx + 1
    oc = oby + ny + 1
    xc = _clamp(x, data[obx], data[obx + nx])
    yc = _clamp(y, data[oby], data[oby + ny])
    if is_mx(xc) or is_mx(yc):
        return mx_table((xc, yc), data, o)
    i = locate(xc, data, obx, nx)
    j = locate(yc, data, oby, ny)
    tx = xc - fetch(data, obx, 1, nx, i)
    ty = yc - fetch(data, oby, 1, ny, j)
    k = i * ny + j  # patch index
    npatch = nx * ny
    out = 0.0 * tx
    for a in range(3, -1, -1):
        r = oc + 4 * a
        row = ((fetch(data, r + 3, 16, npatch, k) * ty + fetch(data, r + 2, 16, npatch, k)) * ty
               + fetch(data, r + 1, 16, npatch, k)) * ty + fetch(data, r, 16, npatch, k)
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


def _check_values(x: np.ndarray, y: Any, name: str, what: str) -> np.ndarray:
    from ...errors import NonFiniteError, ShapeError

    y = np.asarray(y, dtype=float)
    if y.shape != x.shape:
        raise ShapeError(f"{name}: {x.size} nodes need {x.size} {what}, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise NonFiniteError(f"{name}: {what} must be finite")
    return y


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
    y = _check_values(x, y, name, "values")
    d = _check_values(x, dydx, name, "slopes")
    g = np.stack([y[:-1], y[1:], d[:-1], d[1:]], axis=1)
    return Table1D(x, np.einsum("nij,nj->ni", _hermite_matrix(np.diff(x)), g))


def pchip(x: Any, y: Any, name: str = "table") -> Table1D:
    """Monotone C1 cubic (PCHIP, Fritsch-Carlson slopes) through ``(x, y)``."""
    from scipy.interpolate import PchipInterpolator

    x = _check_nodes(x, name)
    y = _check_values(x, y, name, "values")
    return hermite(x, y, PchipInterpolator(x, y).derivative()(x), name)


def linear(x: Any, y: Any, name: str = "table") -> Table1D:
    """Piecewise linear through ``(x, y)`` (``numpy.interp`` with end hold)."""
    x = _check_nodes(x, name)
    y = _check_values(x, y, name, "values")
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
