"""One source of physics (DESIGN §4): the same right-hand sides run on scalars (and inside
the numba kernels), on NumPy arrays and on CasADi symbols, with identical numbers."""

import numpy as np
import pytest

from allattitude.attitude.dcm import dcm_rate
from allattitude.attitude.dual_euler import euler312r_rate
from allattitude.attitude.euler321 import euler321_rate
from allattitude.attitude.quaternion import quat_rate

RHS = [
    ("quat_rate", quat_rate, 4, (10.0,)),
    ("dcm_rate", dcm_rate, 9, ()),
    ("euler321_rate", euler321_rate, 3, ()),
    ("euler312r_rate", euler312r_rate, 3, ()),
]


@pytest.mark.parametrize("name, f, n, extra", RHS, ids=[r[0] for r in RHS])
def test_numpy_arrays_match_scalars(name, f, n, extra):
    rng = np.random.default_rng(5)
    X = rng.uniform(-1, 1, size=(n, 50))
    W = rng.uniform(-2, 2, size=(3, 50))
    vec = np.array(f(*X, *W, *extra))
    for j in range(50):
        sca = np.array(f(*[float(v) for v in X[:, j]], *[float(v) for v in W[:, j]], *extra))
        np.testing.assert_array_equal(vec[:, j], sca)


@pytest.mark.parametrize("name, f, n, extra", RHS, ids=[r[0] for r in RHS])
def test_casadi_symbols_match_numpy(name, f, n, extra):
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    x = ca.SX.sym("x", n)
    w = ca.SX.sym("w", 3)
    expr = f(*[x[i] for i in range(n)], *[w[i] for i in range(3)], *extra)
    fun = ca.Function(name, [x, w], [ca.vertcat(*expr)])
    rng = np.random.default_rng(6)
    xv, wv = rng.uniform(-1, 1, n), rng.uniform(-2, 2, 3)
    np.testing.assert_allclose(np.array(fun(xv, wv)).ravel(), np.array(f(*xv, *wv, *extra)), rtol=1e-14, atol=1e-15)


def test_kernel_uses_the_same_quat_rate():
    """One Euler step of the compiled kernel equals x + h·quat_rate(x) exactly."""
    import allattitude as aa

    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.sqrt(np.sum(q0 * q0))
    tr = aa.propagate((0.3, -0.7, 1.1), 0.01, 0.01, integrator="euler", q0=q0, k=10.0)
    expected = q0 + 0.01 * np.array(quat_rate(*q0, 0.3, -0.7, 1.1, 10.0))
    np.testing.assert_array_equal(tr.native_state[1], expected)
