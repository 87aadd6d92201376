"""inertial formulation (thesis III.1): derivation check, step reduction and flip, unmodified stall."""

import numpy as np
import pytest

from allattitude.errors import InputError
from allattitude.flight.eom import inertial
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate

RNG = np.random.default_rng(3)


def test_rhs_reproduces_newton_acceleration():
    fun = implied_and_newton(inertial.rhs, inertial.velocity_ned, inertial.dcm, 7)
    worst = 0.0
    for _ in range(200):
        V, chi, gam = RNG.uniform(50, 600), RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5)
        st = [RNG.uniform(-1e4, 1e4), RNG.uniform(-1e4, 1e4), RNG.uniform(0, 2e4), V * np.cos(gam) * np.cos(chi),
              V * np.cos(gam) * np.sin(chi), V * np.sin(gam), RNG.uniform(5e3, 3e4)]
        fo = [RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5), RNG.uniform(-1e4, 1e4),
              RNG.uniform(-0.3, 0.5), RNG.uniform(-0.2, 0.2), RNG.uniform(0, 5), 9.80665]
        a_imp, a_new, _ = evaluate(fun, st, RNG.uniform(-np.pi, np.pi), fo)
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
    assert worst < 1e-12


def test_rhs_matches_printed_3_6_without_sideslip():
    vx, vy, vh, m, mu, T, D, L, eps = 30.0, -40.0, 120.0, 1.2e4, 0.4, 3e4, 1e4, 9e4, 0.1
    V, vhor = np.sqrt(vx**2 + vy**2 + vh**2), np.hypot(vx, vy)
    d = inertial.rhs(0, 0, 0, vx, vy, vh, m, mu, T, D, L, 0.0, eps, 0.0, 0.0, 9.80665)
    x4 = ((T * np.cos(eps) - D) * vx / V - (T * np.sin(eps) + L) * (np.cos(mu) * vh / V * vx / vhor
                                                                      + np.sin(mu) * vy / vhor)) / m
    x5 = ((T * np.cos(eps) - D) * vy / V - (T * np.sin(eps) + L) * (np.cos(mu) * vh / V * vy / vhor
                                                                      - np.sin(mu) * vx / vhor)) / m
    x6 = ((T * np.cos(eps) - D) * vh / V + (T * np.sin(eps) + L) * np.cos(mu) * vhor / V) / m - 9.80665
    np.testing.assert_allclose(d[3:6], [x4, x5, x6], rtol=1e-14)


# Split-S started for simplicity in the chi = 0 direction (thesis Figs. 6-7)
SPLIT_S = StandInSchedule([0.0, 40.0], [1.0, 1.0], [0.3, 0.3], bank_rad=[np.pi, np.pi])
INV = StandInInitial(h_m=5000.0, speed_mps=150.0, bank_rad=np.pi)


def test_step_reduction_and_flip_complete_the_split_s():
    tr = simulate("inertial", StandInAircraft(), INV, SPLIT_S, 15.0, 0.05, events=("ground",))
    cross = [e for e in tr.events if e.kind == "vertical_crossing"]
    assert len(cross) == 1
    dt = np.diff(tr.t_s)
    assert np.min(dt[dt > 0]) < 1e-5  # steps were reduced toward the vertical
    assert tr.status == "completed"
    i = int(np.argmin(np.abs(tr.flight_path_rad[tr.t_s > cross[0].time_s + 1.0]))) + int(
        np.sum(tr.t_s <= cross[0].time_s + 1.0))
    assert abs(tr.heading_rad[i]) == pytest.approx(np.pi, abs=1e-6)  # heading reversed
    assert tr.bank_rad[i] == pytest.approx(0.0, abs=1e-9)  # upright: mu = mu* + 180 deg


def test_unmodified_method_stalls_at_the_vertical_fig6():
    tr = simulate("inertial", StandInAircraft(), INV, SPLIT_S, 15.0, 0.05, vertical_handling="none",
                  events=("ground",))
    assert not [e for e in tr.events if e.kind == "vertical_crossing"]
    late = tr.t_s > 8.0
    # gamma stays pinned near -90 deg instead of coming back up (thesis Fig. 6)
    assert np.all(np.degrees(tr.flight_path_rad[late]) < -89.0)


def test_option_validation():
    with pytest.raises(InputError):
        simulate("inertial", StandInAircraft(), INV, SPLIT_S, 1.0, 0.05, step_reduction_constant=1.5)
    with pytest.raises(InputError):
        simulate("inertial", StandInAircraft(), INV, SPLIT_S, 1.0, 0.05, vertical_handling="magic")


def test_keeping_the_velocity_signs_is_a_half_roll_at_the_vertical():
    tr = simulate("inertial", StandInAircraft(), INV, SPLIT_S, 15.0, 0.05, events=("ground",), flip_velocity=False)
    cross = [e for e in tr.events if e.kind == "vertical_crossing"]
    assert len(cross) == 1 and "half roll" in cross[0].detail
    after = tr.t_s > cross[0].time_s + 1.0
    # same heading as before the vertical (0 deg), the bank flipped from 180 deg to 0
    assert np.max(np.abs(tr.heading_rad[after])) < 1e-6
    assert np.max(np.abs(tr.bank_rad[after])) < 1e-9
