"""Measured convergence order of every (method, integrator) pair (fitted log-log slope).

Smooth problem with a closed form: coning / torque-free axisymmetric motion (rates.coning),
from a tilted start, 2 s; the dual-Euler runs switch sets twice.  Error = max attitude
error angle over the run against the closed form.  Like diffrax's test_ode_order: the
slope of log(error) against log(step) must be within ±0.3 of the nominal order.
"""

import numpy as np
import pytest

import allattitude as aa
from allattitude.attitude import available_pairs
from allattitude.attitude.rates import coning
from allattitude.integrate import ADAMS_BASHFORTH, LIE_SCHEMES, TABLEAUS
from allattitude.rotation import attitude_error

PROFILE = coning(1.0, 2.0)
STEPS = np.array([0.1, 0.05, 0.025, 0.0125])


def nominal_order(integrator: str, startup: str = "rk4") -> int:
    if integrator in TABLEAUS:
        return TABLEAUS[integrator].order
    if integrator in LIE_SCHEMES:
        return LIE_SCHEMES[integrator].order
    return ADAMS_BASHFORTH[integrator].order


def measured_slope(method, integrator, q0, **opts):
    errs = []
    for h in STEPS:
        tr = aa.propagate(PROFILE, 2.0, h, method=method, integrator=integrator, q0=q0, **opts)
        assert not tr.failures
        errs.append(np.max(attitude_error(tr.quat, PROFILE.closed_form(tr.t, q0))))
    errs = np.array(errs)
    assert np.all(errs > 1e-13), f"errors at round-off level, slope meaningless: {errs}"
    return np.polyfit(np.log(STEPS), np.log(errs), 1)[0], errs


@pytest.mark.parametrize("method, integrator", available_pairs())
def test_convergence_order(method, integrator, q0_tilted):
    opts = {"k": 0.0} if method == "quaternion" and integrator not in LIE_SCHEMES else {}
    slope, errs = measured_slope(method, integrator, q0_tilted, **opts)
    p = nominal_order(integrator)
    assert abs(slope - p) <= 0.3, f"{method}/{integrator}: slope {slope:.3f}, nominal {p}, errors {errs}"


def test_quaternion_constraint_term_keeps_order(q0_tilted):
    """k = 10 (the study's value) must not change RK4's order on a smooth problem."""
    slope, _ = measured_slope("quaternion", "rk4", q0_tilted, k=10.0)
    assert abs(slope - 4) <= 0.3


def test_euler_startup_lowers_ab_order(q0_tilted):
    """The start-up rule matters: AB4 started with Euler steps is only 2nd order globally
    (3 Euler steps commit O(h²) each), with the default RK4 start it is 4th order."""
    slope_e, _ = measured_slope("dcm", "ab4", q0_tilted, startup="euler")
    slope_r, _ = measured_slope("dcm", "ab4", q0_tilted, startup="rk4")
    assert abs(slope_e - 2) <= 0.3
    assert abs(slope_r - 4) <= 0.3


def test_buss2_commutator_sign_through_the_kernel():
    """Buss-2's h³/12 term must be ω×ω' for body rates (DESIGN.md §5 prints ω'×ω, the
    spatial-rate sign).  For linear rates ω = w + d t the forward-difference ω' is exact and
    σ then equals the 4th-order Magnus σ, so the compiled buss2 converges at order 4; with the
    printed sign the h³ term is wrong and the order drops to 2 (measured 2.000 with a
    flipped-sign stepper).  The reference is DOP853 on the same callable."""
    from allattitude.attitude.reference import reference_quat

    w, d = np.array([0.8, -0.3, 0.5]), np.array([-0.4, 0.9, 0.2])

    def rates(t):
        return tuple(w + d * t)

    steps = np.array([0.1, 0.05, 0.025])
    errs = []
    for h in steps:
        tr = aa.propagate(rates, 2.0, h, integrator="buss2")
        errs.append(np.max(attitude_error(tr.quat, reference_quat(tr.t, rates, duration=2.0))))
    slope = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert abs(slope - 4.0) <= 0.3, (slope, errs)
