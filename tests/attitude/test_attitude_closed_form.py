"""Every method against closed-form truths, and the reference against them too."""

import numpy as np
import pytest

import allattitude as aa
from allattitude.attitude import METHODS, GEOMETRIC_INTEGRATORS
from allattitude.attitude.rates import coning, constant
from allattitude.attitude.reference import reference_quat
from allattitude.rotation import attitude_error

CONST = constant(0.4, -0.9, 1.3)
CONE = coning(1.0, 2.0)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("profile", [CONST, CONE], ids=["constant", "coning"])
def test_method_matches_closed_form(method, profile, q0_tilted):
    tr = aa.propagate(profile, 2.0, 1e-3, method=method, integrator="rk4", q0=q0_tilted)
    assert not tr.failures
    err = attitude_error(tr.quat, profile.closed_form(tr.t, q0_tilted))
    assert np.max(err) < 1e-10, f"{method}: max attitude error {np.max(err):.3e} rad"


@pytest.mark.parametrize("integrator", GEOMETRIC_INTEGRATORS)
def test_geometric_exact_for_constant_rates(integrator, q0_tilted):
    """With constant ω every scheme reduces to q ⊗ Exp(hω): exact up to round-off."""
    tr = aa.propagate(CONST, 10.0, 0.05, integrator=integrator, q0=q0_tilted)
    err = attitude_error(tr.quat, CONST.closed_form(tr.t, q0_tilted))
    assert np.max(err) < 1e-12


@pytest.mark.parametrize("profile", [CONST, CONE], ids=["constant", "coning"])
def test_reference_matches_closed_form(profile, q0_tilted):
    t = np.linspace(0.0, 10.0, 2001)
    q = reference_quat(t, profile, q0=q0_tilted)
    err = attitude_error(q, profile.closed_form(t, q0_tilted))
    assert np.max(err) < 1e-11, np.max(err)


def test_position_from_constant_body_velocity():
    """Constant yaw rate r, level: a circle of radius V/r flown clockwise seen from above."""
    V, r = 100.0, 0.2
    tr = aa.propagate((0.0, 0.0, r), 10.0, 0.01, velocity_body_mps=(V, 0.0, 0.0))
    t = tr.t
    exact = np.stack([V / r * np.sin(r * t), V / r * (1 - np.cos(r * t)), 0 * t], axis=-1)
    assert np.max(np.abs(tr.position - exact)) < 1e-6
    assert tr.position.shape == (t.size, 3)
