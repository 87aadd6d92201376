"""mu <-> p_w conversions (thesis eq. 2.15, first line)."""

import numpy as np
import pytest

from allattitude.errors import InputError, ShapeError
from allattitude.flight.conversions import (bank_schedule_from, bank_to_roll_rate, roll_rate_schedule_from,
                                            roll_rate_to_bank, unwrap_half_turns)
from allattitude.flight.eom._physics import quat_from_euler321
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate


def histories(t):
    chi = 0.3 + 0.4 * np.sin(0.7 * t)
    gam = 0.6 * np.sin(0.5 * t)
    mu = 0.2 + 1.1 * np.sin(0.9 * t) + 0.3 * t
    return chi, gam, mu


def test_formula_matches_the_body_rate_of_the_quaternion_history():
    """p_w = mu' - chi' sin(gamma) is the x component of omega = 2 q* (x) q' (derivation check)."""
    t = np.linspace(0.0, 10.0, 4001)
    chi, gam, mu = histories(t)
    q = np.array(quat_from_euler321(chi, gam, mu)).T
    qd = np.gradient(q, t, axis=0, edge_order=2)
    # omega_x = 2 (q0 dq1 - q1 dq0 - q2 dq3 + q3 dq2): x component of the vector part of 2 q* (x) dq
    wx = 2.0 * (q[:, 0] * qd[:, 1] - q[:, 1] * qd[:, 0] - q[:, 2] * qd[:, 3] + q[:, 3] * qd[:, 2])
    p = bank_to_roll_rate(t, mu, chi, gam)
    np.testing.assert_allclose(p[5:-5], wx[5:-5], atol=2e-5)
    # and against the analytic derivative
    p_exact = (1.1 * 0.9 * np.cos(0.9 * t) + 0.3) - 0.4 * 0.7 * np.cos(0.7 * t) * np.sin(gam)
    np.testing.assert_allclose(p, p_exact, atol=1e-4)


def test_round_trip_bank_roll_rate_bank():
    for n in (501, 2001):
        t = np.linspace(0.0, 10.0, n)
        chi, gam, mu = histories(t)
        back = roll_rate_to_bank(t, bank_to_roll_rate(t, mu, chi, gam), chi, gam, mu[0])
        err = np.max(np.abs(back - mu))
        if n == 501:
            err_coarse = err
    assert err < 1e-5
    assert err < err_coarse / 10  # second order: 4x denser sampling -> ~16x smaller error


def test_wrapped_angles_and_vertical_jumps_are_unwrapped():
    t = np.linspace(0.0, 4.0, 401)
    chi, gam, mu = histories(t)
    wrapped = np.angle(np.exp(1j * mu))
    np.testing.assert_allclose(bank_to_roll_rate(t, wrapped, chi, gam), bank_to_roll_rate(t, mu, chi, gam),
                               atol=1e-12)
    # a vertical crossing: chi and mu jump by 180 deg together; p_w must not see it
    jump = np.where(t > 2.0, np.pi, 0.0)
    np.testing.assert_allclose(bank_to_roll_rate(t, mu + jump, chi + jump, gam),
                               bank_to_roll_rate(t, mu, chi, gam), atol=1e-12)
    np.testing.assert_allclose(unwrap_half_turns([0.0, np.pi, np.pi + 0.1]), [0.0, 0.0, 0.1], atol=1e-15)


def test_input_errors():
    t = np.linspace(0, 1, 5)
    with pytest.raises(ShapeError):
        bank_to_roll_rate(t, np.zeros(4), np.zeros(5), np.zeros(5))
    with pytest.raises(InputError):
        bank_to_roll_rate(t[::-1], np.zeros(5), np.zeros(5), np.zeros(5))
    with pytest.raises(InputError):
        roll_rate_to_bank(t, np.zeros(5), np.zeros(5), np.zeros(5), np.nan)


def test_trajectory_round_trip_bank_to_roll_rate_to_bank():
    ac, ini = StandInAircraft(), StandInInitial(bank_rad=0.2)
    s = StandInSchedule([0.0, 15.0], [0.5, 0.5], [0.9, 0.9], bank_rad=[0.2, 1.0])
    e = simulate("euler", ac, ini, s, 15.0, 0.005)
    q = simulate("quaternion", ac, ini, roll_rate_schedule_from(e), 15.0, 0.005)
    # the quaternion run's bank equals the commanded bank
    np.testing.assert_allclose(q.bank_rad, e.bank_rad, atol=1e-6)
    # and converting back gives the original bank schedule
    sb = bank_schedule_from(q)
    np.testing.assert_allclose(sb.bank_rad(e.t_s), s.bank_rad(e.t_s), atol=1e-6)
    # recorded exact p_w agrees with the finite-difference conversion
    p_fd = bank_to_roll_rate(e.t_s, e.bank_rad, e.heading_rad, e.flight_path_rad)
    np.testing.assert_allclose(p_fd[2:-2], e.extras["implied_roll_rate_rps"][2:-2], atol=1e-5)


def test_loop_bank_schedule_is_the_continuous_dummy_control():
    s = StandInSchedule([0.0, 30.0], [1.2, 1.2], [1.0, 1.0], roll_rate_rps=[0.0, 0.0])
    q = simulate("quaternion", StandInAircraft(), StandInInitial(), s, 20.0, 0.01)
    assert np.max(np.abs(q.bank_rad)) == pytest.approx(np.pi, abs=1e-6)  # true bank jumps at the vertical
    sb = bank_schedule_from(q)
    assert np.max(np.abs(sb.bank_rad(q.t_s))) < 1e-6  # mu* stays 0 (thesis Fig. 12)


def test_set2_roll_schedule_lets_method4_follow_a_vertical_roll():
    from allattitude.flight.conversions import set2_roll_schedule_from

    ac = StandInAircraft()
    ini = StandInInitial(speed_mps=250.0, flight_path_rad=np.pi / 2)
    t = [0, 1, 3, 3.0001, 8]
    p = StandInSchedule(t, [0, 0, 0, 0.6, 0.6], [1] * 5, roll_rate_rps=[0.8, 0.8, 0.8, 0, 0])
    q = simulate("quaternion", ac, ini, p, 8.0, 0.005)
    dummy = StandInSchedule(t, [0, 0, 0, 0.6, 0.6], [1] * 5, bank_rad=[0] * 5)
    tr = simulate("two_system_phi", ac, ini, dummy, 8.0, 0.005, phi_schedule=set2_roll_schedule_from(q))
    assert tr.status == "completed"
    for k in ("x_m", "y_m", "h_m"):
        # measured 2e-4 m (second order in the step: 8e-4 m at 0.01 s, 5e-5 m at 0.0025 s)
        assert getattr(tr, k)[-1] == pytest.approx(getattr(q, k)[-1], abs=2e-3)
    assert abs(np.angle(np.exp(1j * (tr.heading_rad[-1] - q.heading_rad[-1])))) < 1e-5
