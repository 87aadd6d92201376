"""Starts at and next to the vertical (issue 13, items 1-2): every method that can start there keeps
a zero-rate attitude exactly, and the reported Euler angles are an attitude equal to the state's.

Closed form: with zero body rates the attitude is constant, q(t) = q0.  Before the fix the
propagator's own Euler extraction split yaw and roll arbitrarily at +/-90 deg pitch: dual_euler
started from quat_from_euler(1.0, pi/2, 0.0) ended 0.2146 rad away from q0, and the quaternion
method reported euler[0] = (1.0427, pi/2, 0) for it.
"""

from __future__ import annotations

import numpy as np
import pytest

import allattitude as aa
from allattitude.rotation import quat_from_euler

METHODS = ("quaternion", "dcm", "dual_euler")
INTEGRATORS = ("rk4", "ab2")


def _angle(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle between unit quaternions (robust for tiny angles): 2 atan2(|v|, |w|) of q1* q2."""
    q1 = np.asarray(q1, float)
    q2 = np.asarray(q2, float)
    w = np.sum(q1 * q2, axis=-1)
    v = np.linalg.norm(q1[..., :1] * q2[..., 1:] - q2[..., :1] * q1[..., 1:]
                       - np.cross(q1[..., 1:], q2[..., 1:]), axis=-1)
    return 2.0 * np.arctan2(v, np.abs(w))


def _starts():
    out = []
    for sign in (1.0, -1.0):
        for off in (0.0, 1e-15, 1e-9, 1e-6):
            for yaw, roll in ((1.0, 0.0), (-0.1, -3.0), (2.5, 1.2)):
                out.append((yaw, sign * (np.pi / 2 - off), roll))
    return out


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_zero_rate_start_at_the_vertical_keeps_the_attitude(method, integrator):
    starts = _starts()
    q0 = np.array([quat_from_euler(*e) for e in starts])
    for i, q in enumerate(q0):
        tr = aa.propagate((0.0, 0.0, 0.0), 0.5, 0.01, method=method, integrator=integrator, q0=q)
        # no failure: the dcm's |a13| may exceed 1 by the rounding of its construction only, and the
        # study's failure test |a13| > 1 allows for that (it fired on every exact vertical start)
        assert not tr.failures, (starts[i], tr.failures)
        if method == "dcm":
            assert np.max(np.abs(tr.native_state[:, 2])) - 1.0 <= 4 * np.finfo(float).eps, starts[i]
        assert np.max(_angle(tr.quat, q)) < 1e-12, starts[i]
        # the reported angles describe the same attitude as the state.  From a quaternion they come
        # from the robust half-angle extraction (to rounding); a DCM is read through asin(-C13),
        # which keeps only half the digits of pitch within ~1e-8 rad of the vertical (sqrt(eps)).
        e = tr.euler[0]
        tol = 1e-12 if method == "quaternion" else 1e-7
        assert _angle(np.asarray(quat_from_euler(*e)), q) < tol, (starts[i], e)
    batch = aa.propagate_batch((0.0, 0.0, 0.0), 0.5, 0.01, q0, method=method, integrator=integrator)
    assert np.max(_angle(batch.quat, q0)) < 1e-12
