"""Piecewise-cubic tables: one representation and one evaluator on NumPy, numba and CasADi."""

import numpy as np
import pytest
from numba import njit
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

from allattitude.errors import InputError
from allattitude.flight.aircraft import F4
from allattitude.flight.model import tables as T

RNG = np.random.default_rng(11)


@njit(cache=False)
def _nb1(x, data, o):
    return T.table_eval(x, data, o)


@njit(cache=False)
def _nb2(x, y, data, o):
    return T.table2_eval(x, y, data, o)


@njit(cache=False)
def _nb_slope(x, data, o):
    return T.table_slope(x, data, o)


def _f4():
    return F4()


def test_pchip_equals_scipy_inside_and_holds_edge_values_outside():
    f4 = _f4()
    x, y = f4.aero_mach, f4.table_cd0
    tab = T.pchip(x, y)
    ref = PchipInterpolator(x, y)
    m = RNG.uniform(x[0], x[-1], 3000)
    np.testing.assert_allclose(tab(m), ref(m), rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(tab(x), y, rtol=1e-15)  # every node reproduced
    assert tab(-1.0) == pytest.approx(y[0], rel=1e-15) and tab(5.0) == pytest.approx(y[-1], rel=1e-15)
    # C1 at the interior breaks: left and right slopes agree
    eps = 1e-7
    for b in x[1:-1]:
        left = (tab(b) - tab(b - eps)) / eps
        right = (tab(b + eps) - tab(b)) / eps
        assert left == pytest.approx(right, rel=1e-4, abs=1e-5)


def test_bicubic_equals_an_independent_tensor_product_evaluation():
    """Hermite in y at both x-nodes of the patch, then Hermite in x (SciPy's CubicHermiteSpline)."""
    f4 = _f4()
    xm, yh, z = f4.thrust_mach, f4.thrust_altitude_m, f4.table_thrust_n
    tab = T.bicubic_pchip(xm, yh, z)
    zx = PchipInterpolator(xm, z, axis=0).derivative()(xm)
    zy = PchipInterpolator(yh, z, axis=1).derivative()(yh)
    zxy = PchipInterpolator(yh, zx, axis=1).derivative()(yh)
    for _ in range(300):
        mq, hq = RNG.uniform(xm[0], xm[-1]), RNG.uniform(yh[0], yh[-1])
        vals = np.array([CubicHermiteSpline(yh, z[i], zy[i])(hq) for i in range(len(xm))])
        slopes = np.array([CubicHermiteSpline(yh, zx[i], zxy[i])(hq) for i in range(len(xm))])
        ref = CubicHermiteSpline(xm, vals, slopes)(mq)
        assert tab(mq, hq) == pytest.approx(ref, rel=1e-13, abs=1e-9)
    np.testing.assert_allclose(tab(*np.meshgrid(xm, yh, indexing="ij")), z, rtol=1e-14, atol=1e-9)


def _points(b):
    lo, hi = b[0], b[-1]
    pts = list(RNG.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), 150))
    pts += [float(v) for v in b] + [float(v) + d for v in b for d in (-1e-9, 1e-9)]
    return np.array(pts)


@pytest.mark.parametrize("which", ["cl_alpha", "cd0", "k_num", "thrust_max"])
def test_numpy_numba_and_casadi_evaluate_the_same_table(which):
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    tab = _f4().model_tables()[which]
    if which == "thrust_max":
        xs, ys = _points(tab.bx), _points(tab.by)
        n = min(len(xs), len(ys))
        xs, ys = RNG.permutation(xs)[:n], RNG.permutation(ys)[:n]
        ref = tab(xs, ys)
        nb = np.array([_nb2(a, b, tab.record(), 0) for a, b in zip(xs, ys)])
        for kind in (ca.SX, ca.MX):
            sx, sy = kind.sym("x"), kind.sym("y")
            f = ca.Function("f", [sx, sy], [kind(tab(sx, sy))])
            got = np.array([float(f(a, b)) for a, b in zip(xs, ys)])
            np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-9)
    else:
        xs = _points(tab.breaks)
        ref = tab(xs)
        nb = np.array([_nb1(a, tab.record(), 0) for a in xs])
        for kind in (ca.SX, ca.MX):
            s = kind.sym("x")
            f = ca.Function("f", [s], [kind(tab(s))])
            got = np.array([float(f(a)) for a in xs])
            np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(nb, ref, rtol=1e-12, atol=1e-12)
    assert np.all(np.isfinite(ref))


def test_symbolic_derivative_is_the_table_slope():
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    tab = _f4().model_tables()["cl_alpha"]
    s = ca.SX.sym("m")
    d = ca.Function("d", [s], [ca.jacobian(ca.SX(tab(s)), s)])
    rec = tab.record()
    for m in (0.1, 0.85, 0.95, 1.1, 1.7, 2.5):
        assert float(d(m)) == pytest.approx(T.table_slope(m, rec, 0), rel=1e-12, abs=1e-14)
        assert _nb_slope(m, rec, 0) == pytest.approx(T.table_slope(m, rec, 0), rel=1e-14, abs=1e-14)
    assert T.table_slope(2.5, rec, 0) == 0.0  # held beyond the table
    # slope of the numeric table = finite difference of its values
    h = 1e-6
    for m in (0.3, 0.95, 1.3):
        fd = (tab(m + h) - tab(m - h)) / (2 * h)
        assert T.table_slope(m, rec, 0) == pytest.approx(fd, rel=1e-6)


def test_records_pack_side_by_side():
    f4 = _f4()
    tabs = [f4.model_tables()[k] for k in ("cl_alpha", "thrust_max", "cd0")]
    data, offs = T.pack_records(tabs)
    assert T.table_eval(0.93, data, offs[0]) == tabs[0](0.93)
    assert T.table2_eval(1.1, 7000.0, data, offs[1]) == tabs[1](1.1, 7000.0)
    assert T.table_eval(1.5, data, offs[2]) == tabs[2](1.5)


def test_constant_linear_and_table2d_from_1d():
    c = T.constant(3.5)
    assert c(-1e9) == 3.5 and c(1e9) == 3.5
    lin = T.linear([0.0, 1.0, 3.0], [0.0, 2.0, 0.0])
    np.testing.assert_allclose(lin(np.array([-1.0, 0.5, 2.0, 5.0])), np.interp([-1.0, 0.5, 2.0, 5.0], [0, 1, 3],
                                                                                  [0, 2, 0]))
    two = T.table2d_from_1d(lin)
    np.testing.assert_allclose(two(np.array([0.5, 2.0]), np.array([-50.0, 1e5])), [1.0, 1.0])


@pytest.mark.parametrize("bad", [[0.0], [0.0, 0.0], [1.0, 0.0], [0.0, np.nan]])
def test_bad_nodes_raise(bad):
    with pytest.raises(InputError, match="strictly increasing"):
        T.pchip(bad, np.zeros(len(bad)))


def test_bad_values_raise():
    from allattitude.errors import NonFiniteError, ShapeError

    with pytest.raises(ShapeError, match="3 nodes need 3 values"):
        T.pchip([0.0, 1.0, 2.0], [1.0, 2.0])
    with pytest.raises(NonFiniteError, match="values must be finite"):
        T.linear([0.0, 1.0], [0.0, np.nan])
    with pytest.raises(ShapeError, match="slopes"):
        T.hermite([0.0, 1.0], [0.0, 1.0], [1.0])
