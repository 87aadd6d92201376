"""The propagator's boundary conversions agree with allattitude.rotation and SciPy."""

import numpy as np
from scipy.spatial.transform import Rotation

from allattitude import rotation as rot
from allattitude.attitude import _convert as cv


def _angles(n=200, seed=1):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-np.pi, np.pi, n)


def test_dcm_from_quat_matches_rotation_and_scipy():
    yaw, pitch, roll = _angles()
    q = cv.quat_from_euler321(yaw, pitch, roll)
    C = cv.dcm_from_quat(q)
    np.testing.assert_allclose(C, rot.dcm_from_quat(q), atol=1e-15)
    # SciPy: from_euler('ZYX', [ψ, θ, φ]) is body→reference, i.e. Cᵀ
    R = Rotation.from_euler("ZYX", np.stack([yaw, pitch, roll], axis=-1)).as_matrix()
    np.testing.assert_allclose(C, np.swapaxes(R, -1, -2), atol=1e-14)


def test_euler_round_trips_and_matches_rotation():
    yaw, pitch, roll = _angles()
    q = cv.quat_from_euler321(yaw, pitch, roll)
    np.testing.assert_allclose(rot.attitude_error(q, rot.quat_from_euler(yaw, pitch, roll)), 0, atol=1e-13)
    e = cv.euler_from_quat(q)
    np.testing.assert_allclose(e, np.stack([yaw, pitch, roll], axis=-1), atol=1e-12)
    np.testing.assert_allclose(cv.euler_from_dcm(cv.dcm_from_quat(q)), e, atol=1e-12)


def test_reversed_set_matches_rotation():
    yaw, pitch, roll = _angles()
    q = cv.quat_from_euler312r(yaw, pitch, roll)
    assert np.max(rot.attitude_error(q, rot.quat_from_reversed_euler(yaw, pitch, roll))) < 1e-13
    # C = R_y(θr) R_x(φr) R_z(ψr) (frame rotations) — SciPy intrinsic 'ZXY' gives its transpose
    R = Rotation.from_euler("ZXY", np.stack([yaw, roll, pitch], axis=-1)).as_matrix()
    np.testing.assert_allclose(cv.dcm_from_quat(q), np.swapaxes(R, -1, -2), atol=1e-14)


def test_quat_from_dcm_inverts_and_projection():
    yaw, pitch, roll = _angles()
    q = cv.quat_from_euler321(yaw, pitch, roll)
    q2 = cv.quat_from_dcm(cv.dcm_from_quat(q))
    assert np.max(rot.attitude_error(q, q2)) < 1e-13
    np.testing.assert_allclose(np.abs(np.sum(q * q2, axis=-1)), 1.0, atol=1e-14)
    C = cv.dcm_from_quat(q) * 1.01  # scaled: the projection removes the scale
    np.testing.assert_allclose(cv.project_to_rotation(C), cv.dcm_from_quat(q), atol=1e-14)
