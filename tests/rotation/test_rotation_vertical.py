"""Thesis set 1 <-> set 2 conversions: DCM relation, printed formulas, round trips."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies_rotation import HALF_PI, angle, pitch, wrap

from allattitude.rotation import (
    DCM_V_FROM_H,
    Q_H_TO_V,
    Q_V_TO_H,
    attitude_error,
    dcm_from_quat,
    quat_from_euler,
    quat_from_set2_rpy,
    quat_from_set2_ypr,
    quat_mul,
    set1_from_set2_rpy,
    set1_from_set2_ypr,
    set2_rpy_from_quat,
    set2_rpy_from_set1,
    set2_ypr_from_quat,
    set2_ypr_from_set1,
    set2_ypr_roll_from_set1_bank,
)

SETTINGS = settings(max_examples=80, deadline=None)
ATT_TOL = 2e-14
S, C = np.sin, np.cos


def _r1(a):
    return np.array([[1, 0, 0], [0, C(a), S(a)], [0, -S(a), C(a)]])


def _r2(a):
    return np.array([[C(a), 0, -S(a)], [0, 1, 0], [S(a), 0, C(a)]])


def _r3(a):
    return np.array([[C(a), S(a), 0], [-S(a), C(a), 0], [0, 0, 1]])


# The thesis's printed formulas, typed in as printed (signs not cancelled, ATAN2).
def printed_3_28_to_3_30(chi, gamma, mu):
    psi = np.arctan2(C(gamma) * S(chi), -S(gamma))
    theta = np.arcsin(C(gamma) * C(chi))
    phi = np.arctan2(-S(mu) * S(gamma) * C(chi) + C(mu) * S(chi), -C(mu) * S(gamma) * C(chi) - S(mu) * S(chi))
    return psi, theta, phi


def printed_3_31_to_3_33(psi, theta, phi):
    chi = np.arctan2(S(psi) * C(theta), S(theta))
    gamma = -np.arcsin(C(psi) * C(theta))
    mu = np.arctan2(S(phi) * S(theta) * C(psi) - C(phi) * S(psi), C(phi) * S(theta) * C(psi) + S(phi) * S(psi))
    return chi, gamma, mu


def printed_a16_to_a18(chi, gamma, mu):
    psi = np.arctan2(-S(mu) * C(gamma), -S(gamma))
    theta = np.arcsin(C(mu) * C(gamma))
    phi = np.arctan2(-C(mu) * S(gamma) * S(chi) + S(mu) * C(chi), -C(mu) * S(gamma) * C(chi) - S(mu) * S(chi))
    return psi, theta, phi


def printed_a19_to_a21(psi, theta, phi):
    chi = np.arctan2(C(psi) * S(theta) * S(phi) + S(psi) * C(phi), C(psi) * S(theta) * C(phi) - S(psi) * S(phi))
    gamma = -np.arcsin(C(psi) * C(theta))
    mu = np.arctan2(-S(psi) * C(theta), S(theta))
    return chi, gamma, mu


def printed_3_34(mu, psi, theta):
    return np.arctan2(S(mu) * C(psi) * S(theta) + C(mu) * S(psi), C(mu) * C(psi) * S(theta) - S(mu) * S(psi))


def test_vertical_frame_definition():
    # i_h = -k_v, j_h = j_v, k_h = i_v, written as components in v
    i_h, j_h, k_h = np.eye(3)
    assert np.array_equal(DCM_V_FROM_H @ i_h, [0, 0, -1])
    assert np.array_equal(DCM_V_FROM_H @ j_h, [0, 1, 0])
    assert np.array_equal(DCM_V_FROM_H @ k_h, [1, 0, 0])
    assert np.allclose(dcm_from_quat(Q_H_TO_V), DCM_V_FROM_H, atol=1e-15)
    assert np.allclose(dcm_from_quat(Q_V_TO_H), DCM_V_FROM_H.T, atol=1e-15)
    assert np.allclose(DCM_V_FROM_H, _r2(-HALF_PI), atol=1e-16)


@SETTINGS
@given(angle, pitch, angle)
def test_set2_ypr_is_the_same_attitude(chi, gamma, mu):
    psi, theta, phi = set2_ypr_from_set1(chi, gamma, mu)
    c_wh = _r1(mu) @ _r2(gamma) @ _r3(chi)
    c_wv = _r1(phi) @ _r2(theta) @ _r3(psi)
    assert np.allclose(c_wv, c_wh @ DCM_V_FROM_H.T, atol=1e-14)
    q1 = quat_from_euler(chi, gamma, mu)
    assert attitude_error(q1, quat_from_set2_ypr(psi, theta, phi)) <= ATT_TOL
    # the set-2 quaternion relative to v is Q_V_TO_H ⊗ q_hw
    assert attitude_error(quat_mul(Q_V_TO_H, q1), quat_from_euler(psi, theta, phi)) <= ATT_TOL
    # back to set 1: same attitude (angles are not unique at γ = ±90°)
    chi2, gamma2, mu2 = set1_from_set2_ypr(psi, theta, phi)
    assert attitude_error(q1, quat_from_euler(chi2, gamma2, mu2)) <= ATT_TOL
    *again, sing = set2_ypr_from_quat(q1, return_singular=True, tol=1e-3)
    if not sing:  # angles unique: same numbers both ways
        assert np.allclose(wrap(np.subtract((psi, theta, phi), again)), 0.0, atol=1e-11)


@SETTINGS
@given(angle, pitch, angle)
def test_set2_rpy_is_the_same_attitude(chi, gamma, mu):
    psi, theta, phi = set2_rpy_from_set1(chi, gamma, mu)
    c_wh = _r1(mu) @ _r2(gamma) @ _r3(chi)
    c_wv = _r3(psi) @ _r2(theta) @ _r1(phi)  # thesis A.1-A.4
    assert np.allclose(c_wv, c_wh @ DCM_V_FROM_H.T, atol=1e-14)
    q1 = quat_from_euler(chi, gamma, mu)
    assert attitude_error(q1, quat_from_set2_rpy(psi, theta, phi)) <= ATT_TOL
    chi2, gamma2, mu2 = set1_from_set2_rpy(psi, theta, phi)
    assert attitude_error(q1, quat_from_euler(chi2, gamma2, mu2)) <= ATT_TOL
    *again, sing = set2_rpy_from_quat(q1, return_singular=True, tol=1e-3)
    if not sing:  # angles unique: same numbers both ways
        assert np.allclose(wrap(np.subtract((psi, theta, phi), again)), 0.0, atol=1e-11)


def test_a4_printed_matrix():
    rng = np.random.default_rng(4)
    for psi, theta, phi in rng.uniform(-3, 3, size=(20, 3)):
        a4 = np.array(
            [
                [C(psi) * C(theta), C(psi) * S(theta) * S(phi) + S(psi) * C(phi), -C(psi) * S(theta) * C(phi) + S(psi) * S(phi)],
                [-S(psi) * C(theta), -S(psi) * S(theta) * S(phi) + C(psi) * C(phi), S(psi) * S(theta) * C(phi) + C(psi) * S(phi)],
                [S(theta), -C(theta) * S(phi), C(theta) * C(phi)],
            ]
        )
        assert np.allclose(a4, _r3(psi) @ _r2(theta) @ _r1(phi), atol=1e-15)
        assert np.allclose(dcm_from_quat(quat_mul(Q_V_TO_H, quat_from_set2_rpy(psi, theta, phi))), a4, atol=1e-15)


@SETTINGS
@given(angle, st.floats(-HALF_PI + 0.01, HALF_PI - 0.01), angle)
def test_angles_round_trip_where_unique(chi, gamma, mu):
    psi, theta, phi, sing = set2_ypr_from_set1(chi, gamma, mu, return_singular=True)
    if abs(theta) < HALF_PI - 0.01:  # set 2 regular too
        assert not sing
        back = set1_from_set2_ypr(psi, theta, phi)
        assert np.allclose(wrap(np.subtract(back, (chi, gamma, mu))), 0.0, atol=1e-11)
    psi, theta, phi = set2_rpy_from_set1(chi, gamma, mu)
    if abs(theta) < HALF_PI - 0.01:
        back = set1_from_set2_rpy(psi, theta, phi)
        assert np.allclose(wrap(np.subtract(back, (chi, gamma, mu))), 0.0, atol=1e-11)


@SETTINGS
@given(angle, st.floats(-HALF_PI + 1e-3, HALF_PI - 1e-3), angle)
def test_printed_set1_to_set2_formulas_agree(chi, gamma, mu):
    """(3.28)-(3.30) and (A.16)-(A.18) as printed agree with the DCM derivation."""
    lib = set2_ypr_from_set1(chi, gamma, mu)
    printed = printed_3_28_to_3_30(chi, gamma, mu)
    if abs(lib[1]) < HALF_PI - 1e-3:  # away from set 2's singularity (asin and atan2 ill-conditioned)
        assert np.allclose(wrap(np.subtract(lib, printed)), 0.0, atol=1e-11)
    lib = set2_rpy_from_set1(chi, gamma, mu)
    printed = printed_a16_to_a18(chi, gamma, mu)
    if abs(lib[1]) < HALF_PI - 1e-3:
        assert np.allclose(wrap(np.subtract(lib, printed)), 0.0, atol=1e-11)


@SETTINGS
@given(angle, st.floats(-HALF_PI + 1e-3, HALF_PI - 1e-3), angle)
def test_printed_set2_to_set1_formulas_agree(psi, theta, phi):
    """(3.31)-(3.33) and (A.19)-(A.21) as printed agree with the DCM derivation."""
    lib = set1_from_set2_ypr(psi, theta, phi)
    if abs(lib[1]) < HALF_PI - 1e-3:
        assert np.allclose(wrap(np.subtract(lib, printed_3_31_to_3_33(psi, theta, phi))), 0.0, atol=1e-11)
    lib = set1_from_set2_rpy(psi, theta, phi)
    if abs(lib[1]) < HALF_PI - 1e-3:
        assert np.allclose(wrap(np.subtract(lib, printed_a19_to_a21(psi, theta, phi))), 0.0, atol=1e-11)


@SETTINGS
@given(angle, st.floats(-HALF_PI + 1e-3, HALF_PI - 1e-3), angle)
def test_printed_identities_3_16_to_3_24_and_a15(chi, gamma, mu):
    sg, cg, sc, cc, sm, cm = S(gamma), C(gamma), S(chi), C(chi), S(mu), C(mu)
    psi, theta, phi = set2_ypr_from_set1(chi, gamma, mu)
    st_, ct, sp, cp, sf, cf = S(theta), C(theta), S(psi), C(psi), S(phi), C(phi)
    ypr = [
        (ct * cp, -sg),
        (ct * sp, cg * sc),
        (st_, cg * cc),
        (sf * st_ * cp - cf * sp, sm * cg),
        (sf * st_ * sp + cf * cp, sm * sg * sc + cm * cc),
        (sf * ct, -sm * sg * cc + cm * sc),
        (cf * st_ * cp + sf * sp, cm * cg),
        (cf * st_ * sp - sf * cp, cm * sg * sc - sm * cc),
        (cf * ct, -cm * sg * cc - sm * sc),
    ]
    for lhs, rhs in ypr:
        assert abs(lhs - rhs) <= 1e-14
    psi, theta, phi = set2_rpy_from_set1(chi, gamma, mu)
    st_, ct, sp, cp, sf, cf = S(theta), C(theta), S(psi), C(psi), S(phi), C(phi)
    a15 = [
        (cp * ct, -sg),
        (cp * st_ * sf + sp * cf, cg * sc),
        (cp * st_ * cf - sp * sf, cg * cc),
        (-sp * ct, sm * cg),
        (cp * cf - sp * st_ * sf, sm * sg * sc + cm * cc),
        (sp * st_ * cf + cp * sf, cm * sc - sm * sg * cc),
        (st_, cm * cg),
        (-ct * sf, cm * sg * sc - sm * cc),
        (-ct * cf, cm * sg * cc + sm * sc),
    ]
    for lhs, rhs in a15:
        assert abs(lhs - rhs) <= 1e-14


@SETTINGS
@given(angle, st.floats(-HALF_PI + 1e-2, HALF_PI - 1e-2), angle)
def test_eq_3_34_roll_from_bank(chi, gamma, mu):
    psi, theta, phi = set2_ypr_from_set1(chi, gamma, mu)
    if abs(theta) > HALF_PI - 1e-2:
        return
    assert abs(wrap(set2_ypr_roll_from_set1_bank(mu, psi, theta) - phi)) <= 1e-11
    assert abs(wrap(printed_3_34(mu, psi, theta) - phi)) <= 1e-11


def test_set2_regular_through_the_vertical():
    # a vertical climb/dive in set 1 is far from both set-2 singularities
    for g in (HALF_PI, -HALF_PI, HALF_PI - 1e-12):
        *_, sing1 = set2_ypr_from_set1(0.3, g, 0.4, return_singular=True)
        *_, sing2 = set2_rpy_from_set1(0.3, g, 0.4, return_singular=True)
        *_, sing_back = set1_from_set2_ypr(*set2_ypr_from_set1(0.3, g, 0.4), return_singular=True)
        assert not sing1 and not sing2 and sing_back
    # level flight heading north: set 2 (ypr) singular, as the thesis says (χ = 0, γ = 0)
    assert set2_ypr_from_set1(0.0, 0.0, 0.3, return_singular=True)[3]
    assert set2_ypr_from_set1(np.pi, 0.0, 0.3, return_singular=True)[3]  # χ = 180°, γ = 0 (docs/formulations.md)
    assert not set2_ypr_from_set1(np.pi, np.pi / 4, 0.3, return_singular=True)[3]


def test_rpy_roll_constant_through_a_loop():
    """Thesis §III.2.2: for a loop / Split-S the roll-pitch-yaw set-2 φ stays constant,
    equal to the heading χ modulo 180° (docs/formulations.md)."""
    chi0 = 0.7
    alpha = np.linspace(0.0, 2 * np.pi, 721)
    # pull up through a full loop: rotate the level attitude about body y
    q = quat_mul(quat_from_euler(chi0, 0.0, 0.0), np.stack([C(alpha / 2), 0 * alpha, S(alpha / 2), 0 * alpha], -1))
    psi, theta, phi, sing = set2_rpy_from_quat(q, return_singular=True, tol=1e-3)
    ok = ~sing  # wings-level horizontal points are singular for this set
    assert ok.sum() >= 715

    def dist_mod_pi(a):
        r = np.remainder(a, np.pi)
        return np.minimum(r, np.pi - r)

    assert np.max(dist_mod_pi(phi[ok] - chi0)) <= 1e-12  # φ ≡ χ (mod 180°) all the way round
    assert np.max(dist_mod_pi(psi[ok])) <= 1e-12  # no yaw out of the vertical plane
    # set 1 is singular at the top and bottom of the vertical; the attitude stays exact
    assert np.max(attitude_error(q, quat_from_set2_rpy(psi, theta, phi))) <= ATT_TOL


def test_documented_choice_at_each_sets_singularity():
    # set 2 roll-pitch-yaw singular at wings-level horizontal flight: φ := 0, ψ carries it
    psi, theta, phi, sing = set2_rpy_from_set1(0.4, 0.0, 0.0, return_singular=True)
    assert sing and phi == 0.0 and abs(abs(theta) - HALF_PI) <= 1e-15
    assert attitude_error(quat_from_euler(0.4, 0.0, 0.0), quat_from_set2_rpy(psi, theta, phi)) <= ATT_TOL
    # set 2 yaw-pitch-roll singular at level flight heading north: φ := 0
    psi, theta, phi, sing = set2_ypr_from_set1(0.0, 0.0, 0.7, return_singular=True)
    assert sing and phi == 0.0
    assert attitude_error(quat_from_euler(0.0, 0.0, 0.7), quat_from_set2_ypr(psi, theta, phi)) <= ATT_TOL
    # set 1 singular in vertical flight: μ := 0, χ carries it
    for g in (HALF_PI, -HALF_PI):
        chi, gamma, mu, sing = set1_from_set2_ypr(*set2_ypr_from_set1(0.3, g, 0.4), return_singular=True)
        assert sing and mu == 0.0 and gamma == g
        assert attitude_error(quat_from_euler(0.3, g, 0.4), quat_from_euler(chi, gamma, mu)) <= ATT_TOL
