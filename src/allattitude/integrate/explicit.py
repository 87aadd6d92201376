"""One explicit Runge-Kutta step over a Butcher tableau, and one event locator (Illinois).

Both are written once, over values that support ``+`` and ``*`` by floats: NumPy arrays, floats,
CasADi ``SX``/``MX`` expressions.  Every fixed-step integration of the package takes its steps
here:

* :func:`explicit_rk` -- the step, with a *stage* callback ``stage(i, c_i, y_i) -> k_i`` so that a
  caller chooses what a stage sees (the time ``s + c_i h``, a control held or interpolated at
  ``c_i``, a precomputed first stage).  :func:`rk_step` is the common ``f(s, y)`` form.  Used by
  the Python flight driver (:mod:`allattitude.flight.sim.driver`), the inertial method's approach
  to the vertical, C code generation (:mod:`allattitude.flight.codegen`) and the shooting map
  (:mod:`allattitude.optimize.shooting`, :mod:`allattitude.optimize.hybrid`).
* :func:`illinois_point` (:func:`illinois_secant`) / :func:`illinois_update` -- one iteration of the Illinois regula falsi
  on a bracket ``[a, b]`` with ``g(a) > 0 >= g(b)``, written over :mod:`.select`'s ``where`` so
  that it runs on floats (the Python driver), inside numba (the compiled kernel) and on CasADi
  symbols (the hybrid shooting graph, a fixed number of iterations).  The loops around it differ
  only in how a trial state is made and when they stop.

**Numba twin.**  The compiled flight kernel (:mod:`allattitude.flight._kernel`) runs without
numba's reference counting and allocates nothing, so it cannot build the arrays
``y + (h a_ij) k_j`` of :func:`explicit_rk`.  :func:`rk_stage_input` and :func:`rk_combine` are the
same arithmetic, element by element into work arrays, in the same order (stage sums in tableau
order, then ``y + h * sum_i b_i k_i``); ``tests/integrate/test_explicit.py`` checks that a step
made of them is bit-for-bit the step of :func:`explicit_rk`.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numba.extending import register_jitable

from .select import both, where
from .tableaus import ButcherTableau

__all__ = ["explicit_rk", "rk_step", "rk_stage_input", "rk_combine", "illinois_secant", "illinois_point",
           "illinois_update"]


def explicit_rk(stage: Callable[[int, float, Any], Any], y: Any, h: Any, tab: ButcherTableau) -> Any:
    """``y(s + h)`` by one step of the explicit method ``tab``.

    Parameters
    ----------
    stage : callable
        ``stage(i, c_i, y_i) -> k_i``: the derivative at stage ``i`` (node ``c_i``, a float) and
        stage state ``y_i``, of the shape of ``y``.
    y : ndarray or float or CasADi expression
    h : float or CasADi expression
        Step length.
    tab : ButcherTableau
        Explicit (strictly lower-triangular ``A``).

    Notes
    -----
    ``y_i = y + sum_{j<i} (h a_ij) k_j`` (zero entries skipped), then
    ``y + h * (b_0 k_0 + sum_{i>0, b_i != 0} b_i k_i)``; the compiled kernel's twin
    (:func:`rk_stage_input`, :func:`rk_combine`) does the same operations in the same order.
    """
    A, b, c = tab.A, tab.b, tab.c
    k: list[Any] = []
    for i in range(b.shape[0]):
        yi = y
        for j in range(i):
            a = float(A[i, j])
            if a != 0.0:
                yi = yi + (h * a) * k[j]
        k.append(stage(i, float(c[i]), yi))
    incr = float(b[0]) * k[0]
    for i in range(1, b.shape[0]):
        if b[i] != 0.0:
            incr = incr + float(b[i]) * k[i]
    return y + h * incr


def rk_step(f: Callable[[Any, Any], Any], s: Any, y: Any, h: Any, tab: ButcherTableau) -> Any:
    """``y(s + h)`` by one step of the explicit method ``tab`` of ``y' = f(s, y)`` (:func:`explicit_rk`)."""
    return explicit_rk(lambda i, ci, yi: f(s + ci * h, yi), y, h, tab)


# -- the numba twin of explicit_rk (in place, no allocation; see the module) ---------------------
@register_jitable
def rk_stage_input(A: np.ndarray, i: int, h: float, y: np.ndarray, k: np.ndarray, n: int, yi: np.ndarray) -> None:
    """``yi[:n] = y + sum_{j<i} (h A[i, j]) k[j]`` in :func:`explicit_rk`'s order."""
    for j in range(n):
        yi[j] = y[j]
    for m in range(i):
        a = A[i, m]
        if a != 0.0:
            for j in range(n):
                yi[j] = yi[j] + (h * a) * k[m, j]


@register_jitable
def rk_combine(B: np.ndarray, h: float, y: np.ndarray, k: np.ndarray, n: int, out: np.ndarray) -> None:
    """``out[:n] = y + h * (B[0] k[0] + sum_{i>0, B[i] != 0} B[i] k[i])`` in :func:`explicit_rk`'s order."""
    S = B.shape[0]
    for j in range(n):
        incr = B[0] * k[0, j]
        for i in range(1, S):
            if B[i] != 0.0:
                incr = incr + B[i] * k[i, j]
        out[j] = y[j] + h * incr


# -- Illinois regula falsi (one iteration; floats, numba, CasADi) --------------------------------
@register_jitable
def illinois_secant(a: Any, fa: Any, b: Any, fb: Any) -> Any:
    """The secant root of the bracket ``[a, b]`` (``fa > 0 >= fb``, so ``fb - fa < 0``)."""
    return b - fb * (b - a) / (fb - fa)


@register_jitable
def illinois_point(a: Any, fa: Any, b: Any, fb: Any) -> Any:
    """The next trial point in ``[a, b]``: :func:`illinois_secant`, or the midpoint where the secant
    leaves ``(a, b)`` (rounding at convergence) or ``fb`` is not finite (a failed evaluation: the
    comparisons with NaN are false).

    The shooting graph takes :func:`illinois_secant` itself: its guards are finite, and a
    midpoint taken where the converged secant rounds onto an end would change the derivative of
    the located point (measured: 1e-7 relative in the Jacobian of the two-system maps)."""
    c = illinois_secant(a, fa, b, fb)
    return where(both(a < c, c < b), c, 0.5 * (a + b))


@register_jitable
def illinois_update(a: Any, fa: Any, b: Any, fb: Any, c: Any, fc: Any, side: Any) -> Any:
    """The bracket after the trial ``(c, fc)``: ``(a, fa, b, fb, side, moved_a)``.

    ``fc > 0`` moves ``a`` (``moved_a``), else ``b``; when the same end moves twice in a row the
    other end's value is halved (Illinois).  ``side`` records the end moved last (-1: ``a``,
    +1: ``b``, 0: none yet).
    """
    left = fc > 0.0
    fb_kept = where(side < 0.0, fb * 0.5, fb)   # a moves again: halve g(b)
    fa_kept = where(side > 0.0, fa * 0.5, fa)   # b moves again: halve g(a)
    a2 = where(left, c, a)
    fa2 = where(left, fc, fa_kept)
    b2 = where(left, b, c)
    fb2 = where(left, fb_kept, fc)
    return a2, fa2, b2, fb2, where(left, -1.0, 1.0), left
