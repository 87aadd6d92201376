"""euler formulation (thesis 2.16): derivation check against Newton's law, singularity handling."""

import numpy as np
import pytest

from allattitude.errors import SingularityError
from allattitude.flight.eom import euler
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate

RNG = np.random.default_rng(20261212)


def random_forces(rng, n):
    return np.column_stack([rng.uniform(0, 8e4, n), rng.uniform(0, 3e4, n), rng.uniform(-5e4, 2e5, n),
                            rng.uniform(-1e4, 1e4, n), rng.uniform(-0.3, 0.5, n), rng.uniform(-0.2, 0.2, n),
                            rng.uniform(0, 5, n), np.full(n, 9.80665)])


def test_rhs_reproduces_newton_acceleration_at_random_states():
    fun = implied_and_newton(euler.rhs, euler.velocity_ned, euler.dcm, 7)
    n = 200
    forces = random_forces(RNG, n)
    worst = 0.0
    for i in range(n):
        state = [RNG.uniform(-1e4, 1e4), RNG.uniform(-1e4, 1e4), RNG.uniform(0, 2e4), RNG.uniform(50, 600),
                 RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.4, 1.4), RNG.uniform(5e3, 3e4)]
        mu = RNG.uniform(-np.pi, np.pi)
        a_imp, a_new, f = evaluate(fun, state, mu, forces[i])
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
        assert f[6] == pytest.approx(-forces[i, 6])
    assert worst < 1e-12


def test_rhs_runs_on_arrays_like_on_floats():
    n = 5
    st = [np.zeros(n), np.zeros(n), np.full(n, 1000.0), np.linspace(100, 300, n), np.linspace(-1, 1, n),
          np.linspace(-1, 1, n), np.full(n, 1e4)]
    mu = np.linspace(-2, 2, n)
    fo = [np.full(n, 3e4), np.full(n, 1e4), np.full(n, 1e5), np.zeros(n), np.full(n, 0.1), np.zeros(n),
          np.zeros(n), np.full(n, 9.80665)]
    batch = np.array(euler.rhs(*st, mu, *fo))
    for k in range(n):
        single = np.array(euler.rhs(*[a[k] for a in st], mu[k], *[a[k] for a in fo]))
        np.testing.assert_allclose(batch[:, k], single, rtol=1e-15, atol=0)


def loop_schedule(t_end=40.0, cl=1.0):
    return StandInSchedule([0.0, t_end], [cl, cl], [1.0, 1.0], bank_rad=[0.0, 0.0], roll_rate_rps=[0.0, 0.0])


def test_stops_with_failure_event_at_the_vertical():
    tr = simulate("euler", StandInAircraft(), StandInInitial(), loop_schedule(), 40.0, 0.01)
    assert tr.status == "failed"
    assert tr.events[-1].kind == "singularity"
    assert "singularity" in tr.reason
    # located where cos(gamma) = tol (default 1e-3) to root-finding accuracy
    assert abs(np.cos(tr.flight_path_rad[-1]) - 1e-3) < 1e-9
    assert tr.t_end_s < 40.0


def test_singular_tolerance_is_an_option():
    tr = simulate("euler", StandInAircraft(), StandInInitial(), loop_schedule(), 40.0, 0.01, singular_cos_tol=0.1)
    assert tr.status == "failed"
    assert abs(np.cos(tr.flight_path_rad[-1]) - 0.1) < 1e-9


def test_start_at_vertical_raises():
    ini = StandInInitial(flight_path_rad=np.pi / 2)
    with pytest.raises(SingularityError):
        simulate("euler", StandInAircraft(), ini, loop_schedule(), 10.0, 0.01)
