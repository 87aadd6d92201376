"""two_system / two_system_phi (thesis III.2, methods 2 and 4): derivation, conversions, switching."""

import numpy as np
import pytest

from allattitude.errors import InputError
from allattitude.flight.eom import two_system
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from allattitude.flight.eom.two_system import set1_from_set2 as p_set1, set2_from_set1 as p_set2
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate
from allattitude.rotation.vertical import set1_from_set2_ypr, set2_ypr_from_set1

RNG = np.random.default_rng(17)


def forces():
    return [RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5), RNG.uniform(-1e4, 1e4),
            RNG.uniform(-0.3, 0.5), RNG.uniform(-0.2, 0.2), RNG.uniform(0, 5), 9.80665]


def test_set2_rhs_reproduces_newton_acceleration():
    fun = implied_and_newton(two_system.rhs_set2, two_system.velocity_ned_set2, two_system.dcm_set2, 7)
    worst = 0.0
    for _ in range(200):
        st = [RNG.uniform(-1e4, 1e4), RNG.uniform(-1e4, 1e4), RNG.uniform(0, 2e4), RNG.uniform(50, 600),
              RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.4, 1.4), RNG.uniform(5e3, 3e4)]
        a_imp, a_new, _ = evaluate(fun, st, RNG.uniform(-np.pi, np.pi), forces())
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
    assert worst < 1e-12


def test_printed_conversions_3_28_to_3_34_agree_with_the_dcm():
    for _ in range(300):
        chi, gam, mu = RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(-np.pi, np.pi)
        psi = np.arctan2(np.cos(gam) * np.sin(chi), -np.sin(gam))  # (3.28)
        th = np.arcsin(np.cos(gam) * np.cos(chi))  # (3.29)
        phi = np.arctan2(-np.sin(mu) * np.sin(gam) * np.cos(chi) + np.cos(mu) * np.sin(chi),
                         -np.cos(mu) * np.sin(gam) * np.cos(chi) - np.sin(mu) * np.sin(chi))  # (3.30)
        ref = [float(a) for a in set2_ypr_from_set1(chi, gam, mu)]
        np.testing.assert_allclose([psi, th, phi], ref, atol=1e-9)
        np.testing.assert_allclose(p_set2(chi, gam, mu), ref, atol=1e-9)  # the backend-neutral form (the shooting graph's) too
        # (3.34): phi from mu, psi, theta
        assert float(two_system.phi_from_mu(mu, psi, th)) == pytest.approx(phi, abs=1e-9)
        back = [float(a) for a in set1_from_set2_ypr(psi, th, phi)]
        np.testing.assert_allclose(np.angle(np.exp(1j * (np.array(back) - [chi, gam, mu]))), 0, atol=1e-8)
        np.testing.assert_allclose(np.angle(np.exp(1j * (np.array(p_set1(psi, th, phi)) - [chi, gam, mu]))), 0,
                                   atol=1e-8)


LOOP = StandInSchedule([0.0, 60.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0])


def test_method2_switches_and_flips_at_the_vertical():
    tr = simulate("two_system", StandInAircraft(), StandInInitial(), LOOP, 12.0, 0.01)
    kinds = [e.kind for e in tr.events]
    assert tr.status == "completed"
    assert kinds.count("vertical_crossing") == 1 and kinds.count("set_switch") == 2
    cross = next(e for e in tr.events if e.kind == "vertical_crossing")
    assert "bank flipped" in cross.detail
    back = [e for e in tr.events if e.kind == "set_switch"][1]
    assert "|mu(set 2) - mu| = 0" in back.detail or "e-1" in back.detail  # consistent bank at the switch back
    assert set(np.unique(tr.extras["set_index"])) == {1.0, 2.0}


def test_method2_without_flip_sticks_to_the_vertical():
    # a huge tolerance on the miss disables nothing; instead drop the event by a tiny cross window:
    tr = simulate("two_system", StandInAircraft(), StandInInitial(), LOOP, 12.0, 0.01, cross_max_miss_deg=1e-9)
    assert [e.kind for e in tr.events].count("vertical_pass") >= 1
    late = tr.t_s > 7.0
    assert np.all(np.degrees(tr.flight_path_rad[late]) > 89.0)  # old mu: the path sticks at gamma = 90 deg


def test_method4_rolls_at_the_vertical_fourth_class():
    """Vertical climb, 90 deg roll at the vertical (phi control in set 2), pull-out: same as quaternion."""
    ac = StandInAircraft()
    ini = StandInInitial(speed_mps=250.0, flight_path_rad=np.pi / 2)
    t = [0, 1, 1.0001, 3, 3.0001, 8]
    cl = [0, 0, 0, 0, 0.6, 0.6]
    s = StandInSchedule(t, cl, [1] * 6, bank_rad=[0, 0, 0, np.pi / 2, np.pi / 2, np.pi / 2])
    rate = (np.pi / 2) / (3.0 - 1.00005)  # the same roll as a p_w history (p_w = phi' at the vertical)
    p = StandInSchedule(t, cl, [1] * 6, roll_rate_rps=[0, 0, rate, rate, 0, 0])
    tr = simulate("two_system_phi", ac, ini, s, 8.0, 0.01)
    q = simulate("quaternion", ac, ini, p, 8.0, 0.01)
    assert tr.status == q.status == "completed"
    assert tr.extras["set_index"][0] == 2.0  # started in set 2 at the vertical
    # the roll at the vertical turned the pull-out heading by 90 deg (impossible with mu control)
    assert tr.heading_rad[-1] == pytest.approx(np.pi / 2, abs=1e-6)
    for k in ("x_m", "y_m", "h_m"):
        assert getattr(tr, k)[-1] == pytest.approx(getattr(q, k)[-1], abs=0.1)
    assert tr.heading_rad[-1] == pytest.approx(q.heading_rad[-1], abs=1e-3)


def test_switch_option_validation():
    with pytest.raises(InputError):
        simulate("two_system", StandInAircraft(), StandInInitial(), LOOP, 1.0, 0.01, switch_to_set2_deg=30,
                 switch_to_set1_deg=40)
