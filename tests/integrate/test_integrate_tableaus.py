"""Tableau and Adams–Bashforth consistency, stability lengths, Lie-group formula checks."""

import numpy as np
import pytest

from allattitude.integrate import (
    ADAMS_BASHFORTH,
    LIE_SCHEMES,
    TABLEAUS,
    ab_order_conditions,
    get_tableau,
    real_stability_limit,
    rk_order_conditions,
)
from allattitude.integrate.lie import dexpinv_s, exp_quat_s, magnus4_sigma_s, buss2_sigma_s
from allattitude.errors import UnknownNameError


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_rk_tableau_consistency(name):
    tab = TABLEAUS[name]
    np.testing.assert_allclose(tab.A.sum(axis=1), tab.c, atol=1e-15)  # row sums = c
    assert np.all(np.triu(tab.A) == 0.0), "explicit: A strictly lower triangular"
    res = rk_order_conditions(tab, tab.order)
    assert all(abs(v) < 1e-14 for v in res.values()), res
    if tab.order < 4:  # the next order's conditions must fail (nominal order is exact)
        nxt = rk_order_conditions(tab, tab.order + 1)
        assert max(abs(v) for v in nxt.values()) > 1e-3


def test_rk2_is_midpoint():
    tab = get_tableau("rk2")
    np.testing.assert_array_equal(tab.b, [0.0, 1.0])
    np.testing.assert_array_equal(tab.c, [0.0, 0.5])


@pytest.mark.parametrize("name", sorted(ADAMS_BASHFORTH))
def test_ab_coefficients(name):
    ab = ADAMS_BASHFORTH[name]
    assert ab.steps == ab.order == int(name[2:])
    assert abs(ab.beta.sum() - 1.0) < 1e-14
    res = ab_order_conditions(ab, ab.order)
    assert max(abs(r) for r in res) < 1e-13, res
    # one more condition fails: the order is exactly m
    assert abs(ab_order_conditions(ab, ab.order + 1)[-1]) > 1e-3


@pytest.mark.parametrize(
    "name, expected",
    [("euler", 2.0), ("rk2", 2.0), ("rk4", 2.785), ("ab2", 1.0), ("ab3", 6 / 11), ("ab4", 0.3), ("ab5", 90 / 551)],
)
def test_real_stability_limit(name, expected):
    assert real_stability_limit(name) == pytest.approx(expected, rel=2e-3)


def test_unknown_tableau_lists_names():
    with pytest.raises(UnknownNameError, match="rk4"):
        get_tableau("rk5")


def test_lie_registry_orders():
    assert {k: v.order for k, v in LIE_SCHEMES.items()} == {
        "buss1": 1, "buss2": 2, "rkmk4": 4, "magnus4": 4, "local_linearization": 2}


def test_exp_quat_unit_and_series_continuity():
    for s in [0.0, 1e-9, 9.99e-5, 1.0001e-4, 0.3, 3.0]:
        v = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]) * s
        e = np.array(exp_quat_s(*v))
        assert abs(np.linalg.norm(e) - 1.0) < 2e-16
        np.testing.assert_allclose(e[1:], np.sin(s / 2) * v / s if s else 0 * v, atol=1e-17)


def test_dexpinv_series_matches_closed_form_and_inverts_dexp():
    w = np.array([0.7, -1.2, 0.4])
    u = np.array([0.2, 0.9, -0.4]) / np.linalg.norm([0.2, 0.9, -0.4])
    # dexp⁻¹ inverts the right Jacobian J_r(σ) = I − (1−cos s)/s² [σ×] + (s − sin s)/s³ [σ×]²
    # on both sides of the series threshold s = 0.1
    for s in [1e-3, 0.0999, 0.1001, 0.5, 2.0]:
        sig = u * s
        S = np.array([[0, -sig[2], sig[1]], [sig[2], 0, -sig[0]], [-sig[1], sig[0], 0]])
        J = np.eye(3) - (1 - np.cos(s)) / s**2 * S + (s - np.sin(s)) / s**3 * S @ S
        np.testing.assert_allclose(J @ np.array(dexpinv_s(*sig, *w)), w, atol=1e-14)


def test_commutator_signs_from_one_step_expansion():
    """σ(h) = hω + h²/2 ω' + h³/12 ω×ω' + O(h⁴) for linear ω(t) = w + d t (body frame).

    Integrate σ' = dexp⁻¹(σ, ω(t)) accurately and compare with Magnus-4 and Buss-2 (both must
    be O(h⁴) accurate for linear rates: this fixes the sign of their cross-product terms).
    """
    from scipy.integrate import solve_ivp

    w = np.array([0.8, -0.3, 0.5])
    d = np.array([-0.4, 0.9, 0.2])
    errs_m, errs_b = [], []
    hs = [0.2, 0.1]
    for h in hs:
        sol = solve_ivp(lambda t, s: np.array(dexpinv_s(*s, *(w + d * t))), (0, h), np.zeros(3),
                        rtol=1e-13, atol=1e-16, method="DOP853")
        exact = sol.y[:, -1]
        c1, c2 = 0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6
        m = np.array(magnus4_sigma_s(h, *(w + d * c1 * h), *(w + d * c2 * h)))
        b = np.array(buss2_sigma_s(h, *w, *(w + d * h)))
        errs_m.append(np.linalg.norm(m - exact))
        errs_b.append(np.linalg.norm(b - exact))
    # local error O(h^5) or better for both; a wrong sign would leave an O(h^3) term
    assert errs_m[0] / errs_m[1] > 2**4.5
    assert errs_b[0] / errs_b[1] > 2**3.5
    assert errs_b[1] < 1e-5 and errs_m[1] < 1e-6
