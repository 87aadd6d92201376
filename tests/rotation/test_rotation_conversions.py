"""Round trips quaternion <-> DCM <-> Euler 3-2-1 <-> reversed 3-1-2 <-> rotation vector.

Attitudes are compared with ``attitude_error`` (angles are not unique at the
singularities); angles are compared directly only where they are unique.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies_rotation import HALF_PI, angle, pitch, random_unit_quats, unit_quat, wrap

from allattitude.rotation import (
    attitude_error,
    axis_angle_from_quat,
    dcm_from_euler,
    dcm_from_quat,
    dcm_from_reversed_euler,
    euler_from_dcm,
    euler_from_quat,
    euler_singular,
    quat_exp,
    quat_from_axis_angle,
    quat_from_dcm,
    quat_from_euler,
    quat_from_reversed_euler,
    quat_from_rotvec,
    quat_log,
    quat_mul,
    reversed_euler_from_dcm,
    reversed_euler_from_quat,
    reversed_euler_singular,
    rotvec_from_quat,
    slerp,
)

SETTINGS = settings(max_examples=80, deadline=None)
ATT_TOL = 1e-14  # attitude round-trip tolerance (rad); measured worst ≈ 3e-15


def _qx(a):
    return np.array([np.cos(a / 2), np.sin(a / 2), 0.0, 0.0])


def _qy(a):
    return np.array([np.cos(a / 2), 0.0, np.sin(a / 2), 0.0])


def _qz(a):
    return np.array([np.cos(a / 2), 0.0, 0.0, np.sin(a / 2)])


def _r1(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def _r2(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def _r3(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def _thesis_426(q):
    """Eq. (4.26) typed in independently, element by element."""
    q0, q1, q2, q3 = q
    return np.array(
        [
            [q0**2 + q1**2 - q2**2 - q3**2, 2 * (q0 * q3 + q1 * q2), 2 * (q1 * q3 - q0 * q2)],
            [2 * (q1 * q2 - q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q0 * q1 + q2 * q3)],
            [2 * (q0 * q2 + q1 * q3), 2 * (q2 * q3 - q0 * q1), q0**2 - q1**2 - q2**2 + q3**2],
        ]
    )


# ---------------------------------------------------------------- definitions


@SETTINGS
@given(angle, pitch, angle)
def test_euler_definitions_agree(y, p, r):
    """4.39 = qz ⊗ qy ⊗ qx; its 4.26 matrix = R1(roll) R2(pitch) R3(yaw) = eq. 2.4."""
    q = quat_from_euler(y, p, r)
    assert np.allclose(q, quat_mul(quat_mul(_qz(y), _qy(p)), _qx(r)), atol=1e-15)
    c_seq = _r1(r) @ _r2(p) @ _r3(y)
    assert np.allclose(_thesis_426(q), c_seq, atol=2e-15)
    assert np.allclose(dcm_from_quat(q), c_seq, atol=2e-15)
    assert np.allclose(dcm_from_euler(y, p, r), c_seq, atol=2e-15)
    # pitch = asin(-C13) and v_body = C v_ref: the body x axis in reference axes is row 0
    assert np.isclose(np.sin(p), -c_seq[0, 2], atol=1e-15)


@SETTINGS
@given(angle, angle, angle)
def test_reversed_definition(yr, pr, rr):
    q = quat_from_reversed_euler(yr, pr, rr)
    assert np.allclose(q, quat_mul(quat_mul(_qz(yr), _qx(rr)), _qy(pr)), atol=1e-15)
    c_seq = _r2(pr) @ _r1(rr) @ _r3(yr)
    assert np.allclose(dcm_from_quat(q), c_seq, atol=2e-15)
    assert np.allclose(dcm_from_reversed_euler(yr, pr, rr), c_seq, atol=2e-15)


# ---------------------------------------------------------------- round trips


@SETTINGS
@given(unit_quat())
def test_quat_dcm_round_trip(q):
    c = dcm_from_quat(q)
    assert np.allclose(c.T @ c, np.eye(3), atol=1e-15 * 8)
    assert np.isclose(np.linalg.det(c), 1.0, atol=1e-14)
    q2 = quat_from_dcm(c)
    assert attitude_error(q, q2) <= ATT_TOL
    assert q2[0] >= 0.0
    assert np.isclose(np.linalg.norm(q2), 1.0, atol=1e-15)
    assert np.allclose(dcm_from_quat(q2), c, atol=1e-15 * 8)


@SETTINGS
@given(unit_quat())
def test_quat_euler_round_trip(q):
    y, p, r = euler_from_quat(q)
    assert np.all(np.isfinite([y, p, r]))
    assert -HALF_PI <= p <= HALF_PI and -np.pi < y <= np.pi and -np.pi < r <= np.pi
    assert attitude_error(q, quat_from_euler(y, p, r)) <= ATT_TOL
    # DCM route gives the same attitude
    y2, p2, r2 = euler_from_dcm(dcm_from_quat(q))
    assert attitude_error(q, quat_from_euler(y2, p2, r2)) <= ATT_TOL
    assert abs(p2 - p) <= 1e-14


@SETTINGS
@given(angle, st.floats(-HALF_PI + 1e-3, HALF_PI - 1e-3), angle)
def test_euler_angles_unique_away_from_singularity(y, p, r):
    y2, p2, r2 = euler_from_quat(quat_from_euler(y, p, r))
    # error bound ~ eps / cos(pitch) ≤ 2.2e-13 here
    assert abs(wrap(y2 - y)) <= 1e-12 and abs(p2 - p) <= 1e-14 and abs(wrap(r2 - r)) <= 1e-12
    y3, p3, r3 = euler_from_dcm(dcm_from_euler(y, p, r))
    assert abs(wrap(y3 - y)) <= 1e-12 and abs(p3 - p) <= 1e-14 and abs(wrap(r3 - r)) <= 1e-12


@SETTINGS
@given(unit_quat())
def test_quat_reversed_round_trip(q):
    yr, pr, rr = reversed_euler_from_quat(q)
    assert np.all(np.isfinite([yr, pr, rr]))
    assert -HALF_PI <= rr <= HALF_PI
    assert attitude_error(q, quat_from_reversed_euler(yr, pr, rr)) <= ATT_TOL
    yr2, pr2, rr2 = reversed_euler_from_dcm(dcm_from_quat(q))
    assert attitude_error(q, quat_from_reversed_euler(yr2, pr2, rr2)) <= ATT_TOL
    # ordinary <-> reversed through the quaternion: same attitude
    y, p, r = euler_from_quat(quat_from_reversed_euler(yr, pr, rr))
    assert attitude_error(q, quat_from_euler(y, p, r)) <= 2 * ATT_TOL


@SETTINGS
@given(unit_quat())
def test_quat_rotvec_round_trip(q):
    sigma = quat_log(q)
    assert np.linalg.norm(sigma) <= np.pi + 1e-15
    assert attitude_error(q, quat_exp(sigma)) <= ATT_TOL
    axis, ang = axis_angle_from_quat(q)
    assert np.isclose(np.linalg.norm(axis), 1.0, atol=1e-15)
    assert attitude_error(q, quat_from_axis_angle(axis, ang)) <= ATT_TOL
    assert np.isclose(ang, attitude_error(q, [1.0, 0.0, 0.0, 0.0]), rtol=1e-14, atol=1e-15)
    # through every representation and back
    c = dcm_from_quat(quat_exp(sigma))
    y, p, r = euler_from_dcm(c)
    yr, pr, rr = reversed_euler_from_quat(quat_from_euler(y, p, r))
    q_back = quat_exp(rotvec_from_quat(quat_from_reversed_euler(yr, pr, rr)))
    assert attitude_error(q, q_back) <= 4 * ATT_TOL


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array), st.floats(-30.0, 1.0))
def test_rotvec_tiny_and_large_angles(direction, log_scale):
    n = np.linalg.norm(direction)
    if n < 1e-3:
        return
    angle_ = min(10.0**log_scale, 3.0)
    sigma = direction / n * angle_
    q = quat_from_rotvec(sigma)
    assert np.isclose(np.linalg.norm(q), 1.0, atol=1e-15)
    # relative accuracy survives for tiny angles
    assert np.allclose(quat_log(q), sigma, rtol=1e-14, atol=1e-300)
    assert np.isclose(attitude_error([1.0, 0, 0, 0], q), angle_, rtol=1e-14, atol=0)


def test_rotvec_zero_and_half_turn():
    assert np.array_equal(quat_exp(np.zeros(3)), [1.0, 0.0, 0.0, 0.0])
    assert np.array_equal(quat_log([1.0, 0.0, 0.0, 0.0]), np.zeros(3))
    assert np.allclose(quat_log([-1.0, 0.0, 0.0, 0.0]), np.zeros(3))
    assert np.allclose(quat_log([0.0, 0.0, 1.0, 0.0]), [0.0, np.pi, 0.0], atol=1e-15)
    axis, ang = axis_angle_from_quat([1.0, 0.0, 0.0, 0.0])
    assert ang == 0.0 and np.array_equal(axis, [1.0, 0.0, 0.0])
    # |σ| > π wraps: 2π about z is the identity attitude (q = -1)
    assert attitude_error(quat_exp([0.0, 0.0, 2 * np.pi]), [1.0, 0, 0, 0]) <= 1e-15


# ---------------------------------------------------------------- singularity


@settings(max_examples=80, deadline=None)
@given(angle, st.sampled_from([-1.0, 1.0]), st.floats(0.0, 1e-9), angle)
def test_near_vertical_never_nan_and_attitude_exact(y, sgn, d, r):
    p = sgn * (HALF_PI - d)
    q = quat_from_euler(y, p, r)
    y2, p2, r2, sing = euler_from_quat(q, return_singular=True)
    assert np.all(np.isfinite([y2, p2, r2]))
    assert bool(sing)
    assert abs(p2 - p) <= 1e-15 * 4
    assert attitude_error(q, quat_from_euler(y2, p2, r2)) <= ATT_TOL
    # the well-determined combination is right: ψ - φ at +90°, ψ + φ at -90°
    comb = (y - r) if sgn > 0 else (y + r)
    comb2 = (y2 - r2) if sgn > 0 else (y2 + r2)
    assert abs(wrap(comb2 - comb)) <= 1e-13
    c = dcm_from_quat(q)
    y3, p3, r3 = euler_from_dcm(c)
    assert attitude_error(q, quat_from_euler(y3, p3, r3)) <= ATT_TOL


def test_documented_choice_at_exact_singularity():
    for sgn in (1.0, -1.0):
        for y, r in [(0.3, 0.1), (-2.0, 2.5), (3.0, -3.0), (0.0, 0.0)]:
            q = quat_from_euler(y, sgn * HALF_PI, r)
            y2, p2, r2 = euler_from_quat(q)
            assert p2 == sgn * HALF_PI
            assert r2 == 0.0  # documented: roll = 0 ...
            comb = y - r if sgn > 0 else y + r  # ... and the combination in yaw
            assert abs(wrap(y2 - comb)) <= 1e-15 * 8
            assert attitude_error(q, quat_from_euler(y2, p2, r2)) <= ATT_TOL
            y3, p3, r3 = euler_from_dcm(dcm_from_euler(y, sgn * HALF_PI, r))
            assert r3 == 0.0 and abs(wrap(y3 - comb)) <= 1e-14
    # exactly vertical DCMs with zeros in them
    for c in ([[0, 0, -1], [0, 1, 0], [1, 0, 0]], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]):
        y, p, r, sing = euler_from_dcm(np.array(c, float), return_singular=True)
        assert np.isfinite(y) and r == 0.0 and abs(abs(p) - HALF_PI) == 0.0 and sing


def test_singular_flag_tolerance():
    ps = HALF_PI - np.array([0.0, 1e-12, 1e-7, 2e-6, 1e-3])
    q = quat_from_euler(0.4, ps, -0.2)
    assert euler_singular(q).tolist() == [True, True, True, False, False]
    assert euler_singular(q, tol=1e-2).all()
    assert euler_singular(quat_from_euler(0.4, -ps, -0.2), tol=1e-10).tolist() == [True, True, False, False, False]
    assert euler_from_quat(q, return_singular=True)[3].tolist() == euler_singular(q).tolist()
    # reversed set: singular at roll_r = ±90°, i.e. ordinary pitch 0
    qr = quat_from_reversed_euler(0.3, 0.2, HALF_PI - np.array([0.0, 1e-9, 1e-3]))
    assert reversed_euler_singular(qr).tolist() == [True, True, False]
    assert reversed_euler_from_quat(qr, return_singular=True)[3].tolist() == [True, True, False]
    _, p, _ = euler_from_quat(qr[0])
    assert abs(p) <= 1e-15


def test_reversed_documented_choice():
    for sgn in (1.0, -1.0):
        q = quat_from_reversed_euler(0.7, 0.2, sgn * HALF_PI)
        yr, pr, rr = reversed_euler_from_quat(q)
        assert pr == 0.0 and rr == sgn * HALF_PI
        assert attitude_error(q, quat_from_reversed_euler(yr, pr, rr)) <= ATT_TOL


# ---------------------------------------------------------------- batches, slerp


def test_batched_conversions_equal_single():
    q = random_unit_quats(24, seed=5).reshape(2, 3, 4, 4)
    y, p, r = euler_from_quat(q)
    assert y.shape == (2, 3, 4)
    c = dcm_from_quat(q)
    assert quat_from_dcm(c).shape == (2, 3, 4, 4)
    for idx in np.ndindex(2, 3, 4):
        assert euler_from_quat(q[idx]) == (y[idx], p[idx], r[idx])
    assert quat_from_euler(y, p, 0.0).shape == (2, 3, 4, 4)  # scalars broadcast
    assert quat_from_euler(0.1, 0.2, 0.3).shape == (4,)
    assert isinstance(euler_from_quat(q[0, 0, 0])[0], np.floating)


@settings(max_examples=50, deadline=None)
@given(unit_quat(), unit_quat(), st.floats(0.0, 1.0))
def test_slerp_properties(q0, q1, s):
    total = attitude_error(q0, q1)
    qs = slerp(q0, q1, s)
    assert np.isclose(np.linalg.norm(qs), 1.0, atol=1e-14)
    assert attitude_error(slerp(q0, q1, 0.0), q0) <= ATT_TOL
    assert attitude_error(slerp(q0, q1, 1.0), q1) <= 4 * ATT_TOL
    if total < np.pi - 1e-6:  # unique shortest arc: constant speed along it
        assert np.isclose(attitude_error(q0, qs), s * total, atol=1e-12)
        assert np.isclose(attitude_error(qs, q1), (1 - s) * total, atol=1e-12)


def test_slerp_shortest_path_and_broadcast():
    q0 = np.array([1.0, 0, 0, 0])
    q1 = -quat_exp([0.0, 0.0, 0.5])  # same attitude as +Exp, opposite hemisphere
    mid = slerp(q0, q1, 0.5)
    assert np.isclose(attitude_error(mid, q0), 0.25, atol=1e-15)
    out = slerp(q0, q1, np.linspace(0, 1, 7))
    assert out.shape == (7, 4)
    assert np.allclose(np.diff([attitude_error(q0, o) for o in out]), 0.5 / 6, atol=1e-14)


def test_axis_angle_broadcast():
    q = quat_from_axis_angle([0.0, 0.0, 2.0], np.array([0.0, np.pi / 2, np.pi]))
    assert q.shape == (3, 4)
    assert np.allclose(q[1], [np.sqrt(0.5), 0, 0, np.sqrt(0.5)])
    q = quat_from_axis_angle(np.eye(3), 0.5)
    assert q.shape == (3, 4) and np.allclose(q[:, 0], np.cos(0.25))
