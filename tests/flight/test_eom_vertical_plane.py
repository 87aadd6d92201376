"""vertical_plane formulation (thesis 3.35-3.36)."""

import numpy as np
import pytest

from allattitude.errors import SingularityError
from allattitude.flight.eom import vertical_plane
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate

RNG = np.random.default_rng(5)


def test_rhs_reproduces_newton_in_the_plane_for_any_gamma():
    fun = implied_and_newton(vertical_plane.rhs, vertical_plane.velocity_ned, vertical_plane.dcm, 6, n_control=2)
    for _ in range(200):
        st = [RNG.uniform(-1e4, 1e4), 0.0, RNG.uniform(0, 2e4), RNG.uniform(50, 600), RNG.uniform(-np.pi, np.pi),
              RNG.uniform(5e3, 3e4)]
        mu = RNG.choice([0.0, np.pi])
        fo = [RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5), 0.0, RNG.uniform(-0.3, 0.5), 0.0,
              RNG.uniform(0, 5), 9.80665]
        a_imp, a_new, _ = evaluate(fun, st, [mu, 0.0], fo)
        np.testing.assert_allclose(a_imp, a_new, atol=1e-10 * (1 + np.max(np.abs(a_new))))


def test_set1_angles_eq_3_36():
    chi, gam, mu = vertical_plane.set1_angles(0.0, np.radians(120.0), 0.0)
    assert np.degrees(gam) == pytest.approx(60.0)
    assert abs(np.degrees(chi)) == pytest.approx(180.0) and abs(np.degrees(mu)) == pytest.approx(180.0)
    chi, gam, mu = vertical_plane.set1_angles(0.0, np.radians(-150.0), np.pi)
    assert np.degrees(gam) == pytest.approx(-30.0) and np.degrees(mu) == pytest.approx(0.0, abs=1e-12)


def test_loop_and_split_s_in_the_plane():
    ac = StandInAircraft()
    tr = simulate("vertical_plane", ac, StandInInitial(), StandInSchedule([0, 20], [1.2, 1.2], [1, 1],
                                                                          bank_rad=[0, 0]), 12.0, 0.01)
    assert tr.status == "completed"
    assert np.max(np.abs(tr.states[:, 4])) > np.pi / 2  # gamma* went past 90 deg
    assert abs(tr.heading_rad[-1]) == pytest.approx(np.pi) and abs(tr.flight_path_rad[-1]) < np.pi / 2
    # Split-S: start inverted, pull through: heading reversed, upright
    s = StandInSchedule([0, 30], [1.0, 1.0], [0.5, 0.5], bank_rad=[np.pi, np.pi])
    tr2 = simulate("vertical_plane", ac, StandInInitial(bank_rad=np.pi), s, 30.0, 0.01, events=("ground",))
    i = int(np.argmin(np.abs(tr2.states[:, 4] + np.pi)))  # gamma* = -180 deg: level, reversed, upright
    assert abs(tr2.heading_rad[i]) == pytest.approx(np.pi) and tr2.bank_rad[i] == pytest.approx(0.0, abs=1e-12)


def test_out_of_plane_bank_is_rejected():
    s = StandInSchedule([0, 10], [0.5, 0.5], [1, 1], bank_rad=[0.0, 0.5])
    tr = simulate("vertical_plane", StandInAircraft(), StandInInitial(), s, 10.0, 0.01)
    assert tr.status == "failed" and tr.events[-1].kind == "out_of_plane"
    # located where |sin(mu)| crosses the tolerance: the reason says so (it used to read "bank 5.72958e-05 deg
    # is neither 0 nor 180 deg", as if that tiny bank were the problem)
    assert "|sin(mu)| passed 1e-06" in tr.reason and "leaves 0/180 deg" in tr.reason
    with pytest.raises(SingularityError):
        simulate("vertical_plane", StandInAircraft(), StandInInitial(),
                 StandInSchedule([0, 1], [0.5, 0.5], [1, 1], bank_rad=[0.3, 0.3]), 1.0, 0.01)
