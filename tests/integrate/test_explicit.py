"""The one explicit RK step and the one Illinois locator: order, numba twin bit for bit, CasADi."""

import math

import numpy as np
import pytest
from numba import njit

from allattitude.integrate import TABLEAUS, get_tableau
from allattitude.integrate.explicit import (
    explicit_rk,
    illinois_point,
    illinois_update,
    rk_combine,
    rk_stage_input,
    rk_step,
)


def _f(s, y):
    """A nonlinear, non-autonomous test system (pendulum with forcing and damping)."""
    return np.array([y[1], -np.sin(y[0]) - 0.1 * y[1] + 0.3 * np.cos(1.3 * s), -0.5 * y[2] * y[0]])


_f_nb = njit(_f)
_Y0 = np.array([1.0, 0.2, 2.0])


@njit
def _twin_step(A, B, C, s, y, h):
    n, S = y.shape[0], B.shape[0]
    k = np.empty((S, n))
    yi = np.empty(n)
    out = np.empty(n)
    for i in range(S):
        rk_stage_input(A, i, h, y, k, n, yi)
        d = _f_nb(s + C[i] * h, yi)
        for j in range(n):
            k[i, j] = d[j]
    rk_combine(B, h, y, k, n, out)
    return out


def _solve(name, n, T=2.0):
    tab, y, s, h = get_tableau(name), _Y0.copy(), 0.0, T / n
    for _ in range(n):
        y = rk_step(_f, s, y, h, tab)
        s += h
    return y


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_generic_step_has_the_tableau_order(name):
    tab = get_tableau(name)
    ref = _solve("rk4", 4096)
    e1 = np.max(np.abs(_solve(name, 64) - ref))
    e2 = np.max(np.abs(_solve(name, 128) - ref))
    assert math.log2(e1 / e2) == pytest.approx(tab.order, abs=0.25)


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_numba_twin_is_bit_for_bit_the_generic_step(name):
    tab = get_tableau(name)
    A, B, C = (np.ascontiguousarray(a, dtype=float) for a in (tab.A, tab.b, tab.c))
    y, s = _Y0.copy(), 0.3
    for h in (0.1, 0.0137, 1.7):
        got = _twin_step(A, B, C, s, y, h)
        want = rk_step(lambda s_, y_: _f_nb(s_, y_), s, y, h, tab)
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_generic_step_on_casadi_symbols_matches_numpy(name):
    ca = pytest.importorskip("casadi")
    tab = get_tableau(name)
    x, s, h = ca.SX.sym("x", 3), ca.SX.sym("s"), ca.SX.sym("h")

    def f_sym(s_, y_):
        return ca.vertcat(y_[1], -ca.sin(y_[0]) - 0.1 * y_[1] + 0.3 * ca.cos(1.3 * s_), -0.5 * y_[2] * y_[0])

    fn = ca.Function("step", [s, x, h], [rk_step(f_sym, s, x, h, tab)])
    got = np.asarray(fn(0.3, _Y0, 0.1)).ravel()
    np.testing.assert_allclose(got, rk_step(_f, 0.3, _Y0, 0.1, tab), rtol=0, atol=1e-15)


def test_stage_callback_sees_the_nodes():
    seen = []
    explicit_rk(lambda i, ci, yi: seen.append((i, ci)) or yi, 1.0, 0.5, get_tableau("rk4"))
    assert seen == [(0, 0.0), (1, 0.5), (2, 0.5), (3, 1.0)]


def _locate(g, a, b, iters, runtime):
    fa, fb, side = g(a), g(b), 0.0
    for _ in range(iters):
        c = illinois_point(a, fa, b, fb)
        fc = g(c)
        a, fa, b, fb, side, _ = illinois_update(a, fa, b, fb, c, fc, side)
    return a, b


@njit
def _locate_nb(a, b, iters):
    fa, fb, side = np.cos(a) - 0.3, np.cos(b) - 0.3, 0.0
    for _ in range(iters):
        c = illinois_point(a, fa, b, fb)
        fc = np.cos(c) - 0.3
        a, fa, b, fb, side, _ = illinois_update(a, fa, b, fb, c, fc, side)
    return a, b


def test_illinois_converges_superlinearly_and_the_runtimes_agree():
    root = math.acos(0.3)
    a, b = _locate(lambda x: math.cos(x) - 0.3, 0.0, 2.0, 12, "python")
    assert a < root <= b and b - a < 1e-12
    assert _locate_nb(0.0, 2.0, 12) == (a, b)  # numba: bit for bit
    ca = pytest.importorskip("casadi")
    lo, hi = ca.SX.sym("lo"), ca.SX.sym("hi")
    sa, sb = _locate(lambda x: ca.cos(x) - 0.3, lo, hi, 12, "casadi")
    got = ca.Function("loc", [lo, hi], [sa, sb])(0.0, 2.0)
    assert float(got[0]) == pytest.approx(a, abs=1e-15) and float(got[1]) == pytest.approx(b, abs=1e-15)


def test_illinois_bisects_past_a_failed_evaluation():
    # a non-finite g(b) (a failed evaluation) makes the next trial the midpoint
    assert illinois_point(0.0, 1.0, 2.0, -math.inf) == 1.0
