"""Each method reproduces the DOP853 reference on the study's profile at a tiny step."""

import numpy as np
import pytest

import allattitude as aa
from allattitude.attitude import METHODS, GEOMETRIC_INTEGRATORS
from allattitude.attitude.reference import reference_quat, reference_solution
from allattitude.rotation import attitude_error


@pytest.mark.parametrize("method", METHODS)
def test_method_reproduces_reference_shin2006(method):
    tr = aa.propagate("shin2006", 10.0, 1e-3, method=method, integrator="rk4")
    assert not tr.failures, tr.failures
    err = attitude_error(tr.quat, reference_quat(tr.t, "shin2006", duration=10.0))
    # euler321 passes within ~3° of the vertical (its rates grow like 1/cos θ there)
    tol = 1e-7 if method == "euler321" else 1e-10
    assert np.max(err) < tol, f"{method}: {np.max(err):.3e}"


@pytest.mark.parametrize("integrator", [g for g in GEOMETRIC_INTEGRATORS if g in ("rkmk4", "magnus4")])
def test_geometric_reproduces_reference_shin2006(integrator):
    tr = aa.propagate("shin2006", 10.0, 1e-3, integrator=integrator)
    err = attitude_error(tr.quat, reference_quat(tr.t, "shin2006", duration=10.0))
    assert np.max(err) < 1e-10


def test_reference_is_cached():
    a = reference_solution("shin2006", 10.0)
    b = reference_solution("shin2006", 10.0)
    assert a is b


def test_reference_passes_near_vertical():
    """The study's profile takes θ to ≈ −86.9° near t = 6 s (where the study's DCM fails)."""
    t = np.linspace(0, 10, 10001)
    from allattitude.attitude._convert import euler_from_quat

    pitch = euler_from_quat(reference_quat(t, "shin2006", duration=10.0))[:, 1]
    i = np.argmin(pitch)
    assert 5.8 < t[i] < 6.2
    assert -np.pi / 2 < pitch[i] < np.deg2rad(-85.0)
