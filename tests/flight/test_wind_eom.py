"""The wind terms of every formulation and equation set (issue 21): Newton's law, and one source on three runtimes.

At random states, for each wind model:

* the position rates gain W, and the formulation's own velocity coordinates change so that the air
  velocity's NED rate gains exactly -Wdot, with Wdot = dW/dt + grad(W) . v taken here by a central
  difference of W along the inertial path (independent of ``air.wind_rate`` and of the projections);
  the air velocity's rate is J . terms with J the Jacobian of the set's ``air_velocity`` (a central
  difference too);  regularized: everything times dt/dtau = cos(gamma);
* NumPy (floats), numba (``njit``) and CasADi (SX and MX functions) give the same terms to 1e-12;
* ``derivatives_in_wind`` is ``state_derivatives`` plus the terms, and ``state_derivatives`` itself
  when the parameter record carries no wind.
"""

import math

import numpy as np
import pytest

from allattitude.air import DiscreteGust, LogShear, PowerLawShear, TabulatedWind, UniformWind
from allattitude.flight.aircraft import get_aircraft
from allattitude.flight.eom import get_model
from allattitude.flight.eom.wind import derivatives_in_wind, wind_functions

WINDS = {
    "uniform": UniformWind(20.0, math.radians(100.0)),
    "power": PowerLawShear(15.0, math.radians(250.0), 10.0, 0.2),
    "log": LogShear(12.0, math.radians(200.0), 10.0, 0.1),
    "table": TabulatedWind((0.0, 400.0, 1200.0, 3000.0), (5.0, 25.0, 35.0, 10.0),
                           tuple(math.radians(a) for a in (270.0, 240.0, 300.0, 330.0))),
    "gust": DiscreteGust(1.0, 250.0, 15.0, 200.0, speed_mps=8.0, from_rad=math.radians(60.0),
                         up_rad=math.radians(30.0), shape="pulse"),
}
SETS = [("euler", 1), ("regularized", 1), ("inertial", 1), ("quaternion", 1), ("vertical_plane", 1),
        ("two_system", 1), ("two_system", 2), ("two_system_rpy", 1), ("two_system_rpy", 2)]
CHI0 = 0.7  # the vertical plane's heading (its wind here is tested along and across; the simulator refuses across)
T_S = 1.6  # inside the gust


def _state(name, set_index, rng):
    x, y, h = rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(50.0, 2500.0)
    V = rng.uniform(120.0, 300.0)
    a1, a2, a3 = rng.uniform(-3, 3), rng.uniform(-1.3, 1.3), rng.uniform(-3, 3)
    m = 18000.0
    if name == "inertial":
        return np.array([x, y, h, V * math.cos(a2) * math.cos(a1), V * math.cos(a2) * math.sin(a1),
                         V * math.sin(a2), m])
    if name == "quaternion":
        q = rng.normal(size=4)
        return np.r_[x, y, h, V, q / np.linalg.norm(q), m]
    if name == "vertical_plane":
        return np.array([x, y, h, V, rng.uniform(-3, 3), m])
    if name == "regularized":
        return np.array([x, y, h, V, a1, a2, m, T_S])
    if name == "two_system_rpy":
        return np.array([x, y, h, V, a1, a2, a3 if set_index == 2 else 0.0, m])
    return np.array([x, y, h, V, a1, a2, m])


def _time(name, x):
    return x[7] if name == "regularized" else T_S


def _wind_vec(model, x_m, y_m, h_m, t):
    return np.array([float(c) for c in model.evaluate(x_m, y_m, h_m, t)[0]])


def _jac(fn, x, chi0, d=1e-6):
    J = np.zeros((3, len(x)))
    for j in range(3, len(x)):
        e = np.zeros(len(x))
        e[j] = d * max(1.0, abs(x[j]))
        J[:, j] = (np.array(fn(x + e, chi0)) - np.array(fn(x - e, chi0))) / (2 * e[j])
    return J


@pytest.mark.parametrize("wind", list(WINDS))
@pytest.mark.parametrize("name,set_index", SETS)
def test_wind_terms_give_newtons_law_in_moving_air(name, set_index, wind):
    model = WINDS[wind]
    rec = model.record()
    air_velocity, wind_terms, wind_terms_at = wind_functions(name, set_index)
    rng = np.random.default_rng(21 + set_index)
    for _ in range(5):
        x = _state(name, set_index, rng)
        t = _time(name, x)
        terms = np.array(wind_terms_at(x, t, rec, 0, CHI0), dtype=float)
        scale = math.cos(x[5]) if name == "regularized" else 1.0  # d/dtau = cos(gamma) d/dt
        v_air = np.array(air_velocity(x, CHI0), dtype=float)
        w = _wind_vec(model, x[0], x[1], x[2], t)
        v = v_air + w
        d = 1e-4  # dW/dt along the inertial path, by a central difference of W
        wdot = (_wind_vec(model, x[0] + v[0] * d, x[1] + v[1] * d, x[2] - v[2] * d, t + d)
                - _wind_vec(model, x[0] - v[0] * d, x[1] - v[1] * d, x[2] + v[2] * d, t - d)) / (2 * d)
        np.testing.assert_allclose(terms[:3], scale * np.array([w[0], w[1], -w[2]]), rtol=0, atol=1e-12)
        accel = _jac(air_velocity, x, CHI0) @ terms
        expected = -scale * wdot
        if name == "vertical_plane":  # only the part in the plane is flown (across it: refused by simulate)
            e_across = np.array([-math.sin(CHI0), math.cos(CHI0), 0.0])
            expected = expected - np.dot(expected, e_across) * e_across
        np.testing.assert_allclose(accel, expected, rtol=0, atol=2e-6 * max(1.0, np.max(np.abs(wdot))))
        if name == "regularized":
            assert terms[7] == 0.0
        if name == "quaternion":  # the attitude's rate keeps |q| (q' is orthogonal to q)
            assert abs(np.dot(terms[4:8], x[4:8])) < 1e-14


def test_no_wind_rate_no_turn_in_uniform_wind():
    rec = WINDS["uniform"].record()
    for name, set_index in SETS:
        x = _state(name, set_index, np.random.default_rng(3))
        terms = wind_functions(name, set_index)[2](x, _time(name, x), rec, 0, CHI0)
        n_pos = 3
        assert all(float(v) == 0.0 for v in terms[n_pos:]), name


@pytest.mark.parametrize("name,set_index", SETS)
def test_numpy_numba_casadi_agree(name, set_index):
    import casadi as ca
    from numba import njit

    ca.GlobalOptions.setNumpyMode(1)

    fn = wind_functions(name, set_index)[2]
    jit = njit(cache=False)(lambda x, t, rec, at, chi0: fn(x, t, rec, at, chi0))
    rng = np.random.default_rng(7)
    for wind, model in WINDS.items():
        rec = model.record()
        for sym in (ca.SX, ca.MX):
            xs = sym.sym("x", len(_state(name, set_index, rng)))
            ts = sym.sym("t")
            out = fn([xs[i] for i in range(xs.shape[0])], ts, rec, 0, CHI0)
            f = ca.Function("w", [xs, ts], [ca.vertcat(*[sym(o) if not isinstance(o, (int, float)) else sym(float(o))
                                                         for o in out])])
            for _ in range(3):
                x = _state(name, set_index, rng)
                t = _time(name, x)
                a = np.array(fn(x, t, rec, 0, CHI0), dtype=float)
                b = np.array(jit(x, float(t), rec, 0, CHI0), dtype=float)
                c = np.array(f(x, t)).ravel()
                np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12, err_msg=f"numba {wind}")
                np.testing.assert_allclose(c, a, rtol=1e-12, atol=1e-12, err_msg=f"casadi {sym.__name__} {wind}")


@pytest.mark.parametrize("name,set_index", SETS)
def test_derivatives_in_wind(name, set_index):
    ac = get_aircraft("f4")
    p0 = ac.params(plane_heading_rad=CHI0)
    model = WINDS["table"]
    pw = ac.params(plane_heading_rad=CHI0, wind=model)
    assert p0.wind_at == -1 and pw.wind_at == p0.data.size
    st, ct, sd = get_model("two_system_phi" if name == "two_system" else name).sets[set_index]
    x = _state(name, set_index, np.random.default_rng(5))
    u = np.array([0.3, 0.8, 0.2])
    f = derivatives_in_wind(name, set_index)
    t = _time(name, x)
    assert f(x, u, p0, t) == tuple(sd(x, u, p0))
    terms = wind_functions(name, set_index)[2](x, t, model.record(), 0, CHI0)
    np.testing.assert_array_equal(np.array(f(x, u, pw, t)), np.array(sd(x, u, pw)) + np.array(terms))
