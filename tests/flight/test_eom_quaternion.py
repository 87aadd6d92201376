"""quaternion formulation (thesis 4.53): derivation checks, normalization, epsilon indicator."""

import numpy as np
import pytest

from allattitude.flight.eom import quaternion
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from allattitude.flight.eom._physics import dcm_wind_from_ref_quat, euler321_from_quat, quat_from_euler321
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate

RNG = np.random.default_rng(7)


def random_forces(rng):
    return np.array([rng.uniform(0, 8e4), rng.uniform(0, 3e4), rng.uniform(-5e4, 2e5), rng.uniform(-1e4, 1e4),
                     rng.uniform(-0.3, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(0, 5), 9.80665])


def random_state(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return np.array([rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(0, 2e4), rng.uniform(50, 600),
                     *q, rng.uniform(5e3, 3e4)])


def quat_mul(a, b):
    a0, av = a[0], np.asarray(a[1:])
    b0, bv = b[0], np.asarray(b[1:])
    return np.concatenate([[a0 * b0 - av @ bv], a0 * bv + b0 * av + np.cross(av, bv)])


def test_rhs_reproduces_newton_acceleration_at_random_states():
    fun = implied_and_newton(quaternion.rhs, quaternion.velocity_ned, quaternion.dcm, 9)
    worst = 0.0
    for _ in range(200):
        st, fo, p = random_state(RNG), random_forces(RNG), RNG.uniform(-3, 3)
        a_imp, a_new, _ = evaluate(fun, st, p, fo)
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
    assert worst < 1e-12


def test_quaternion_rate_is_half_q_times_body_rates_with_control_roll_rate():
    for _ in range(50):
        st, fo, p = random_state(RNG), random_forces(RNG), RNG.uniform(-3, 3)
        f = np.array(quaternion.rhs(*st, p, *fo))
        q = st[4:8]
        omega = 2.0 * quat_mul(q * np.array([1, -1, -1, -1]), f[4:8])  # 2 q* (x) q'
        q_w, r_w = quaternion.body_rates(st[3], *q, st[8], fo[0], fo[2], fo[3], fo[4], fo[5], fo[7])
        np.testing.assert_allclose(omega, [0.0, p, q_w, r_w], atol=1e-12)
        # C' = -[w x] C : the DCM kinematics that (4.35) must reproduce
        c = np.array(dcm_wind_from_ref_quat(*q)).reshape(3, 3)
        h = 1e-7
        cdot = (np.array(dcm_wind_from_ref_quat(*(q + h * f[4:8]))).reshape(3, 3)
                - np.array(dcm_wind_from_ref_quat(*(q - h * f[4:8]))).reshape(3, 3)) / (2 * h)
        w = omega[1:]
        wx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        np.testing.assert_allclose(cdot, -wx @ c, atol=1e-6)


def test_euler_quaternion_conversion_round_trip():
    for _ in range(100):
        a = (RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(-np.pi, np.pi))
        np.testing.assert_allclose(euler321_from_quat(*quat_from_euler321(*a)), a, atol=1e-12)


def roll_run(step, normalize, positive=False, rate=2 * np.pi, t_end=1.0):
    sch = StandInSchedule([0, t_end], [0.1, 0.1], [0.5, 0.5], roll_rate_rps=[rate, rate])
    return simulate("quaternion", StandInAircraft(), StandInInitial(), sch, t_end, step, normalize=normalize,
                    positive_quaternion=positive, events=())


def test_horizontal_roll_ends_at_negative_quaternion_fig18():
    tr = roll_run(0.001, True)
    assert tr.quat[0, 0] == pytest.approx(1.0)
    # one full roll -> (nearly) -q: the double cover. Gravity pitches the path a little during the
    # second (unbalanced lift), so q2 is not exactly zero as in the thesis's idealized figure.
    assert tr.quat[-1, 0] < -0.99
    assert abs(tr.quat[-1, 1]) < 0.01
    assert np.all(np.abs(np.diff(tr.quat, axis=0)) < 0.01)  # continuous history


def test_positive_quaternion_restriction_fig17():
    tr = roll_run(0.001, True, positive=True)
    assert np.all(tr.quat[:, 0] >= 0.0)
    jumps = np.max(np.abs(np.diff(tr.quat[:, 1])))
    assert jumps > 1.5  # q1 jumps from ~+1 to ~-1 at the half roll


def test_normalization_and_epsilon_indicator():
    raw = roll_run(0.02, False)
    norm = roll_run(0.02, True)
    n_raw = np.sum(raw.states[:, 4:8] ** 2, axis=1) - 1.0
    # without normalization epsilon is exactly |q|^2 - 1 of the carried state and accumulates
    np.testing.assert_allclose(raw.epsilon, n_raw, atol=1e-15)
    assert abs(raw.epsilon[-1]) > 10 * np.max(np.abs(norm.epsilon[1:]))
    # with normalization the carried q is unit (1/|q| factor) and epsilon is the per-step error
    n_norm = np.sum(norm.states[:, 4:8] ** 2, axis=1) - 1.0
    assert np.max(np.abs(n_norm)) < 1e-15 * 10
    assert np.max(np.abs(norm.epsilon[1:])) > 0.0


def test_epsilon_grows_with_attitude_change_per_step():
    small = np.max(np.abs(roll_run(0.005, True).epsilon))
    large = np.max(np.abs(roll_run(0.04, True).epsilon))
    assert large > 100 * small


def test_rhs_with_casadi_and_numpy_agree():
    import casadi as ca
    ca.GlobalOptions.setNumpyMode(1)
    xs = ca.SX.sym("x", 9)
    us = ca.SX.sym("u", 9)
    expr = ca.vertcat(*quaternion.rhs(*[xs[i] for i in range(9)], *[us[i] for i in range(9)]))
    fun = ca.Function("f", [xs, us], [expr])
    st, fo, p = random_state(RNG), random_forces(RNG), 0.3
    np.testing.assert_allclose(np.array(fun(st, np.r_[p, fo])).ravel(), quaternion.rhs(*st, p, *fo), rtol=1e-14)
