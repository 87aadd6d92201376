"""two_system_rpy (thesis App. A, method 3): derivation check, A.15-A.21 conversions, p_w = 0 in set 2."""

import numpy as np
import pytest

from allattitude.flight.eom import two_system_rpy as rpy
from allattitude.flight.eom._derivation import evaluate, implied_and_newton
from allattitude.flight.eom.two_system_rpy import set1_from_set2 as p_set1, set2_from_set1 as p_set2
from flight_standin import StandInAircraft, StandInInitial, StandInSchedule
from allattitude.flight.simulate import simulate
from allattitude.rotation.vertical import set1_from_set2_rpy, set2_rpy_from_set1

RNG = np.random.default_rng(23)


def test_set2_rhs_reproduces_newton_and_the_roll_rate():
    fun = implied_and_newton(rpy.rhs_set2, rpy.velocity_ned_set2, rpy.dcm_set2, 8)
    worst = 0.0
    for _ in range(200):
        st = [RNG.uniform(-1e4, 1e4), RNG.uniform(-1e4, 1e4), RNG.uniform(0, 2e4), RNG.uniform(50, 600),
              RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.4, 1.4), RNG.uniform(-np.pi, np.pi), RNG.uniform(5e3, 3e4)]
        fo = [RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5), RNG.uniform(-1e4, 1e4),
              RNG.uniform(-0.3, 0.5), RNG.uniform(-0.2, 0.2), RNG.uniform(0, 5), 9.80665]
        p_w = RNG.uniform(-2, 2)
        a_imp, a_new, f = evaluate(fun, st, p_w, fo)
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
        # (A.10): the roll rate implied by the angle rates is the control
        psi, th = st[4], st[5]
        assert f[6] * np.cos(psi) * np.cos(th) + f[5] * np.sin(psi) == pytest.approx(p_w, abs=1e-9)
    assert worst < 1e-12


def test_printed_conversions_a16_to_a21_agree_with_the_dcm():
    for _ in range(300):
        chi, gam, mu = RNG.uniform(-np.pi, np.pi), RNG.uniform(-1.5, 1.5), RNG.uniform(-np.pi, np.pi)
        psi = np.arctan2(-np.sin(mu) * np.cos(gam), -np.sin(gam))  # (A.16)
        th = np.arcsin(np.cos(mu) * np.cos(gam))  # (A.17)
        phi = np.arctan2(-np.cos(mu) * np.sin(gam) * np.sin(chi) + np.sin(mu) * np.cos(chi),
                         -np.cos(mu) * np.sin(gam) * np.cos(chi) - np.sin(mu) * np.sin(chi))  # (A.18)
        ref = [float(a) for a in set2_rpy_from_set1(chi, gam, mu)]
        np.testing.assert_allclose([psi, th, phi], ref, atol=1e-9)
        np.testing.assert_allclose(p_set2(chi, gam, mu), ref, atol=1e-9)
        chi2 = np.arctan2(np.cos(psi) * np.sin(th) * np.sin(phi) + np.sin(psi) * np.cos(phi),
                          np.cos(psi) * np.sin(th) * np.cos(phi) - np.sin(psi) * np.sin(phi))  # (A.19)
        gam2 = -np.arcsin(np.cos(psi) * np.cos(th))  # (A.20)
        mu2 = np.arctan2(-np.sin(psi) * np.cos(th), np.sin(th))  # (A.21)
        np.testing.assert_allclose(np.angle(np.exp(1j * (np.array([chi2, gam2, mu2]) - [chi, gam, mu]))), 0,
                                   atol=1e-8)
        back = [float(a) for a in set1_from_set2_rpy(psi, th, phi)]
        np.testing.assert_allclose(np.angle(np.exp(1j * (np.array(back) - [chi, gam, mu]))), 0, atol=1e-8)
        np.testing.assert_allclose(np.angle(np.exp(1j * (np.array(p_set1(psi, th, phi)) - [chi, gam, mu]))), 0,
                                   atol=1e-8)


def test_phi_constant_through_a_loop_and_equal_to_heading_mod_180():
    loop = StandInSchedule([0.0, 60.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0])
    ini = StandInInitial(heading_rad=np.radians(30.0))
    tr = simulate("two_system_rpy", StandInAircraft(), ini, loop, 12.0, 0.01)
    assert tr.status == "completed"
    in2 = tr.extras["set_index"] == 2.0
    phi = tr.states[in2, 6]
    assert np.ptp(phi) < 1e-9  # phi constant (thesis III.2.2, A.14 with psi = 0 or 180 deg)
    d = np.degrees(phi[0] - np.radians(30.0)) % 180.0
    assert min(d, 180.0 - d) < 1e-6  # phi = chi modulo 180 deg (docs/formulations.md, method 3)
    back = [e for e in tr.events if e.kind == "set_switch"][1]
    assert "offset 180 deg" in back.detail and "mismatch 0 deg" in back.detail


def test_bank_commands_are_ignored_in_set2():
    base = [0.0, 0.0, 0.0]
    s1 = StandInSchedule([0.0, 5.0, 7.0], [1.2, 1.2, 1.2], [1, 1, 1], bank_rad=base)
    s2 = StandInSchedule([0.0, 5.0, 7.0], [1.2, 1.2, 1.2], [1, 1, 1], bank_rad=[0.0, 0.0, 0.5])
    a = simulate("two_system_rpy", StandInAircraft(), StandInInitial(), s1, 7.0, 0.01)
    b = simulate("two_system_rpy", StandInAircraft(), StandInInitial(), s2, 7.0, 0.01)
    assert np.all(a.extras["set_index"][a.t_s > 5.0] == 2.0)
    np.testing.assert_allclose(a.states[-1], b.states[-1], atol=1e-12)


def test_set1_is_the_euler_rhs_on_the_8_slot_state():
    from allattitude.flight.eom import euler

    st7 = [1.0, 2.0, 3000.0, 200.0, 0.4, 0.3, 1.2e4]
    fo = [3e4, 1e4, 1e5, 100.0, 0.1, 0.05, 1.0, 9.80665]
    d8 = rpy.rhs_set1(*st7[:6], 0.0, st7[6], 0.7, *fo)
    d7 = euler.rhs(*st7, 0.7, *fo)
    np.testing.assert_allclose(np.array(d8)[[0, 1, 2, 3, 4, 5, 7]], d7, rtol=1e-15)
    assert d8[6] == 0.0
