"""regularized formulation (thesis 2.17-2.19): derivation check, asymptotic vertical, reflection."""

import numpy as np
import pytest

from allattitude.flight.eom import regularized
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate

RNG = np.random.default_rng(11)


def test_rhs_reproduces_newton_acceleration_per_unit_time():
    fun = implied_and_newton(regularized.rhs, regularized.velocity_ned, regularized.dcm, 8, time_rate_index=7,
                             mass_index=6)
    worst = 0.0
    for _ in range(200):
        st = [RNG.uniform(-1e4, 1e4), RNG.uniform(-1e4, 1e4), RNG.uniform(0, 2e4), RNG.uniform(50, 600),
              RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(5e3, 3e4), RNG.uniform(0, 100)]
        fo = [RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5), RNG.uniform(-1e4, 1e4),
              RNG.uniform(-0.3, 0.5), RNG.uniform(-0.2, 0.2), RNG.uniform(0, 5), 9.80665]
        a_imp, a_new, f = evaluate(fun, st, RNG.uniform(-np.pi, np.pi), fo)
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
        assert f[7] == pytest.approx(np.cos(st[5]))  # dt/dtau = cos(gamma), eq. 2.19
        assert f[6] == pytest.approx(-fo[6] * np.cos(st[5]))  # eq. 2.18
    assert worst < 1e-12


def test_rhs_is_finite_at_the_vertical():
    d = regularized.rhs(0, 0, 1000, 200, 0.3, np.pi / 2, 1e4, 0, 0.4, 3e4, 1e4, 1e5, 0, 0.1, 0, 0, 9.80665)
    assert np.all(np.isfinite(d))
    assert d[5] == pytest.approx(0.0, abs=1e-9) and d[7] == pytest.approx(0.0, abs=1e-12)


LOOP = StandInSchedule([0.0, 60.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0])


def test_without_reflection_time_stalls_and_the_run_fails():
    tr = simulate("regularized", StandInAircraft(), StandInInitial(), LOOP, 20.0, 0.02, cross_vertical=False,
                  cross_cos_tol=1e-4)
    assert tr.status == "failed" and tr.events[-1].kind == "singularity"
    assert np.cos(tr.flight_path_rad[-1]) == pytest.approx(1e-4, rel=1e-6)
    assert tr.t_end_s < 20.0


def test_tau_steps_lengthen_near_the_vertical():
    tr = simulate("regularized", StandInAircraft(), StandInInitial(), LOOP, 12.0, 0.02)
    near = np.abs(np.cos(tr.flight_path_rad)) < 1e-3
    # constant tau steps would need ~ ln(1e-3 / 1e-8) / (q_w h) ~ 1900 steps from cos(gamma) = 1e-3 to
    # the reflection at 1e-8 (q_w ~ 0.3 rad/s); the lengthened tau steps need a few dozen
    assert 0 < np.count_nonzero(near) < 200
    assert tr.status == "completed"


def test_with_reflection_flies_through_the_vertical():
    tr = simulate("regularized", StandInAircraft(), StandInInitial(), LOOP, 12.0, 0.02)
    assert tr.status == "completed" and tr.t_s[-1] == pytest.approx(12.0)
    kinds = [e.kind for e in tr.events]
    assert kinds.count("vertical_crossing") == 1
    # over the top: inverted, heading reversed
    assert abs(tr.heading_rad[-1]) == pytest.approx(np.pi, abs=1e-9)
    assert abs(tr.bank_rad[-1]) == pytest.approx(np.pi, abs=1e-9)
