"""Agreement with scipy.spatial.transform.Rotation on 2000 random attitudes (to 1e-12)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from strategies_rotation import random_unit_quats, wrap

from allattitude.rotation import (
    attitude_error,
    dcm_from_euler,
    dcm_from_quat,
    euler_from_dcm,
    euler_from_quat,
    from_scipy,
    quat_exp,
    quat_from_dcm,
    quat_from_euler,
    quat_from_reversed_euler,
    quat_log,
    quat_mul,
    reversed_euler_from_quat,
    rotate_body_to_ref,
    rotate_ref_to_body,
    slerp,
    to_scipy,
)

N = 2000
TOL = 1e-12


@pytest.fixture(scope="module")
def q():
    return random_unit_quats(N, seed=2026)


def test_matrix_and_quaternion_order(q):
    r = to_scipy(q)
    assert len(r) == N
    assert np.max(np.abs(r.as_matrix() - np.swapaxes(dcm_from_quat(q), -1, -2))) <= TOL
    assert np.max(np.abs(r.as_quat(scalar_first=True) - q)) <= 1e-15  # same Hamilton quaternion
    assert np.max(np.abs(from_scipy(r) - q)) <= 1e-15
    assert np.max(attitude_error(quat_from_dcm(r.as_matrix().swapaxes(-1, -2)), q)) <= TOL


def test_euler_zyx(q):
    r = to_scipy(q)
    ypr = r.as_euler("ZYX")
    y, p, ro = euler_from_quat(q)
    assert np.max(np.abs(wrap(ypr[:, 0] - y))) <= TOL
    assert np.max(np.abs(ypr[:, 1] - p)) <= TOL
    assert np.max(np.abs(wrap(ypr[:, 2] - ro))) <= TOL
    yd, pd, rd = euler_from_dcm(dcm_from_quat(q))
    assert np.max(np.abs(wrap(ypr[:, 0] - yd))) <= TOL and np.max(np.abs(wrap(ypr[:, 2] - rd))) <= TOL
    # forward direction
    r2 = Rotation.from_euler("ZYX", ypr)
    assert np.max(attitude_error(from_scipy(r2), quat_from_euler(ypr[:, 0], ypr[:, 1], ypr[:, 2]))) <= TOL
    assert np.max(np.abs(r2.as_matrix() - np.swapaxes(dcm_from_euler(*ypr.T), -1, -2))) <= TOL


def test_reversed_set_is_intrinsic_zxy(q):
    # C^T = Rz(ψr) Rx(φr) Ry(θr) (active) -> SciPy intrinsic 'ZXY' = (ψr, φr, θr)
    zxy = to_scipy(q).as_euler("ZXY")
    yr, pr, rr = reversed_euler_from_quat(q)
    assert np.max(np.abs(wrap(zxy[:, 0] - yr))) <= TOL
    assert np.max(np.abs(zxy[:, 1] - rr)) <= TOL
    assert np.max(np.abs(wrap(zxy[:, 2] - pr))) <= TOL
    qr = from_scipy(Rotation.from_euler("ZXY", zxy))
    assert np.max(attitude_error(qr, quat_from_reversed_euler(zxy[:, 0], zxy[:, 2], zxy[:, 1]))) <= TOL


def test_rotvec_vectors_and_products(q):
    r = to_scipy(q)
    assert np.max(np.abs(r.as_rotvec() - quat_log(q))) <= TOL
    assert np.max(attitude_error(from_scipy(Rotation.from_rotvec(quat_log(q))), quat_exp(quat_log(q)))) <= TOL
    v = np.random.default_rng(1).normal(size=(N, 3))
    assert np.max(np.abs(r.apply(v) - rotate_body_to_ref(q, v))) <= TOL
    assert np.max(np.abs(r.apply(v, inverse=True) - rotate_ref_to_body(q, v))) <= TOL
    p = q[::-1]
    # SciPy composition r_p * r_q is the Hamilton product p ⊗ q
    assert np.max(attitude_error(from_scipy(to_scipy(p) * r), quat_mul(p, q))) <= TOL
    s = np.linspace(0.0, 1.0, N)
    # SciPy's Slerp between two rotations at many times
    from scipy.spatial.transform import Slerp

    key = np.stack([q[0], q[1]])
    ref = Slerp([0.0, 1.0], to_scipy(key))(s)
    assert np.max(attitude_error(from_scipy(ref), slerp(q[0], q[1], s))) <= TOL


def test_batched_nd_round_trip():
    q = random_unit_quats(12, seed=9).reshape(3, 4, 4)
    r = to_scipy(q)
    assert r.as_matrix().shape == (3, 4, 3, 3)
    assert np.allclose(from_scipy(r), q, atol=1e-15)
    assert from_scipy(to_scipy(q[0, 0])).shape == (4,)
