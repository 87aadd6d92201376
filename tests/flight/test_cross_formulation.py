"""Cross-formulation agreement: same forces and control history -> same trajectory.

Tolerances (stated, measured with RK4 at step 0.01 s against a 0.0025 s reference,
stand-in aircraft; numbers from the run that introduced this file):

* away from the vertical, bank formulations against each other: final position within
  1e-6 m (measured <= 2e-9 m), quaternion elements within 1e-9;
* the quaternion flying the p_w history converted from the bank history (nodes at the
  reference samples, linear interpolation): 1e-4 m (measured 7e-7 m);
* through the vertical (a loop, 20 s): two_system_phi, two_system_rpy, vertical_plane
  1e-6 m (measured 1e-10 m); the flips at the vertical move the velocity direction by
  2 x (distance to the vertical at the flip), so inertial (1e-7 rad) 2e-3 m (measured
  3e-4 m), two_system (1e-6) 2e-2 m (measured 3e-3 m), regularized (1e-8) 1e-3 m
  (measured 3e-5 m).
"""

import numpy as np
import pytest

from allattitude.flight.conversions import bank_schedule_from, roll_rate_schedule_from
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate
from allattitude.rotation.vertical import set2_ypr_from_set1

AC = StandInAircraft()


def final(tr):
    return np.array([tr.x_m[-1], tr.y_m[-1], tr.h_m[-1]]), tr.quat[-1]


def qdiff(a, b):
    return min(np.max(np.abs(a - b)), np.max(np.abs(a + b)))


def phi_schedule_from(ref):
    """Set-2 roll phi(t) equivalent to the reference's bank (for method 4)."""
    _, _, phi = set2_ypr_from_set1(ref.heading_rad, ref.flight_path_rad, ref.bank_rad)
    phi = np.unwrap(np.asarray(phi))
    t = ref.t_s
    return lambda tq: float(np.interp(tq, t, phi))


@pytest.fixture(scope="module")
def turn():
    ini = StandInInitial(bank_rad=0.5, speed_mps=220.0)
    sched = StandInSchedule([0.0, 20.0], [0.65, 0.65], [1.0, 1.0], bank_rad=[0.5, 1.4])
    ref = simulate("euler", AC, ini, sched, 20.0, 0.0025)
    assert ref.status == "completed" and np.degrees(ref.flight_path_rad.max()) > 65.0  # set 2 gets used
    return ini, sched, ref


@pytest.mark.parametrize("name", ["euler", "regularized", "inertial", "two_system"])
def test_bank_formulations_agree_away_from_the_vertical(turn, name):
    ini, sched, ref = turn
    tr = simulate(name, AC, ini, sched, 20.0, 0.01)
    assert tr.status == "completed" and tr.t_s[-1] == pytest.approx(20.0, abs=1e-9)
    r, q = final(tr)
    r0, q0 = final(ref)
    assert np.max(np.abs(r - r0)) < 1e-6
    assert qdiff(q, q0) < 1e-9
    if name == "two_system":
        assert "set_switch" in [e.kind for e in tr.events]


def test_two_system_phi_with_the_equivalent_phi_history(turn):
    ini, sched, ref = turn
    tr = simulate("two_system_phi", AC, ini, sched, 20.0, 0.01, phi_schedule=phi_schedule_from(ref))
    assert "set_switch" in [e.kind for e in tr.events]
    r, q = final(tr)
    r0, q0 = final(ref)
    assert np.max(np.abs(r - r0)) < 1e-2
    assert qdiff(q, q0) < 1e-5


def test_quaternion_with_the_converted_roll_rate(turn):
    ini, sched, ref = turn
    tr = simulate("quaternion", AC, ini, roll_rate_schedule_from(ref), 20.0, 0.01)
    r, q = final(tr)
    r0, q0 = final(ref)
    assert np.max(np.abs(r - r0)) < 1e-4
    assert qdiff(q, q0) < 1e-4


def test_zero_roll_rate_turn_flown_by_every_bank_formulation():
    """Lazy-Eight-like climbing turn with p_w = 0 (thesis Fig. 21): bank grows by itself."""
    ini = StandInInitial(bank_rad=0.3, speed_mps=220.0)
    ref = simulate("quaternion", AC, ini, StandInSchedule([0.0, 20.0], [0.75, 0.75], [1.0, 1.0],
                                                          roll_rate_rps=[0.0, 0.0]), 16.0, 0.005)
    assert ref.status == "completed"
    assert np.degrees(np.max(np.abs(ref.flight_path_rad))) > 62.0
    sched = bank_schedule_from(ref)
    r0, q0 = final(ref)
    for name in ("euler", "regularized", "inertial", "two_system", "two_system_rpy"):
        tr = simulate(name, AC, ini, sched, 16.0, 0.01)
        assert tr.status == "completed", (name, tr.reason)
        r, q = final(tr)
        assert np.max(np.abs(r - r0)) < 1e-2, name
        assert qdiff(q, q0) < 1e-5, name


LOOP = StandInSchedule([0.0, 60.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0], roll_rate_rps=[0.0, 0.0])
LOOP_TOL = {"quaternion": 1e-6, "two_system_phi": 1e-6, "two_system_rpy": 1e-6, "vertical_plane": 1e-6,
            "inertial": 2e-3, "two_system": 2e-2, "regularized": 1e-3}


@pytest.fixture(scope="module")
def loop_ref():
    return simulate("quaternion", AC, StandInInitial(), LOOP, 20.0, 0.0025)


@pytest.mark.parametrize("name", sorted(LOOP_TOL))
def test_loop_through_the_vertical(loop_ref, name):
    tr = simulate(name, AC, StandInInitial(), LOOP, 20.0, 0.01)
    assert tr.status == "completed", tr.reason
    r, q = final(tr)
    r0, q0 = final(loop_ref)
    assert np.max(np.abs(r - r0)) < LOOP_TOL[name]
    assert qdiff(q, q0) < 10 * LOOP_TOL[name] / 100.0 + 1e-9
    # the path went over the top: heading reversed at some point, then back
    assert np.max(np.abs(tr.heading_rad)) == pytest.approx(np.pi, abs=1e-6)


def test_euler_cannot_fly_the_loop():
    tr = simulate("euler", AC, StandInInitial(), LOOP, 20.0, 0.01)
    assert tr.status == "failed" and tr.events[-1].kind == "singularity"
