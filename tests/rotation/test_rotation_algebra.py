"""Quaternion algebra laws, double cover and the frame conventions of docs/conventions.md."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies_rotation import random_unit_quats, unit_quat, vector

from allattitude.rotation import (
    attitude_error,
    dcm_from_quat,
    euler_from_quat,
    quat_canonical,
    quat_compose,
    quat_conj,
    quat_exp,
    quat_identity,
    quat_inv,
    quat_mul,
    quat_norm,
    quat_normalize,
    rotate_body_to_ref,
    rotate_ref_to_body,
)

SETTINGS = settings(max_examples=60, deadline=None)
any_quat = st.lists(st.floats(-10.0, 10.0), min_size=4, max_size=4).map(np.array)


@SETTINGS
@given(any_quat, any_quat, any_quat)
def test_product_is_associative(p, q, r):
    lhs = quat_mul(quat_mul(p, q), r)
    rhs = quat_mul(p, quat_mul(q, r))
    scale = max(1.0, np.linalg.norm(p) * np.linalg.norm(q) * np.linalg.norm(r))
    assert np.allclose(lhs, rhs, rtol=0, atol=1e-13 * scale)


@SETTINGS
@given(any_quat, any_quat)
def test_norm_is_multiplicative(p, q):
    assert np.isclose(quat_norm(quat_mul(p, q)), quat_norm(p) * quat_norm(q), rtol=1e-13, atol=1e-300)


@SETTINGS
@given(any_quat)
def test_inverse(q):
    if np.linalg.norm(q) < 1e-6:
        return
    one = quat_identity()
    assert np.allclose(quat_mul(q, quat_inv(q)), one, atol=1e-14)
    assert np.allclose(quat_mul(quat_inv(q), q), one, atol=1e-14)
    assert np.allclose(quat_conj(quat_conj(q)), q, atol=0)


def test_basis_products_are_hamilton():
    i, j, k = np.eye(4)[1:]
    assert np.array_equal(quat_mul(i, j), k)
    assert np.array_equal(quat_mul(j, k), i)
    assert np.array_equal(quat_mul(k, i), j)
    assert np.array_equal(quat_mul(i, i), -np.eye(4)[0])
    assert np.array_equal(quat_mul(quat_mul(i, j), k), -np.eye(4)[0])  # ijk = -1


@SETTINGS
@given(unit_quat(), vector)
def test_rotation_preserves_length_and_matches_dcm(q, v):
    vb = rotate_ref_to_body(q, v)
    assert np.isclose(np.linalg.norm(vb), np.linalg.norm(v), rtol=1e-13, atol=1e-12)
    c = dcm_from_quat(q)
    assert np.allclose(vb, c @ v, atol=1e-12)
    assert np.allclose(rotate_body_to_ref(q, vb), v, atol=1e-11)
    # quaternion-sandwich definition: v_body = q* (0, v_ref) q
    sandwich = quat_mul(quat_mul(quat_conj(q), np.r_[0.0, v]), q)
    assert np.allclose(sandwich[1:], vb, atol=1e-11)


@SETTINGS
@given(unit_quat(), vector)
def test_double_cover(q, v):
    assert np.allclose(dcm_from_quat(q), dcm_from_quat(-q), atol=0)
    assert np.allclose(rotate_ref_to_body(q, v), rotate_ref_to_body(-q, v), atol=0)
    assert attitude_error(q, -q) <= 4e-16  # rounding of q* ⊗ (-q) only
    ya, pa, ra = euler_from_quat(q)
    yb, pb, rb = euler_from_quat(-q)
    assert (ya, pa, ra) == (yb, pb, rb)
    assert np.array_equal(quat_canonical(q), quat_canonical(-q))
    assert quat_canonical(q)[0] >= 0.0


@SETTINGS
@given(unit_quat(), unit_quat())
def test_composition_order(q_ab, q_bc):
    # C_c<-a = C(q_bc) C(q_ab) for q_ac = q_ab ⊗ q_bc
    q_ac = quat_compose(q_ab, q_bc)
    assert np.allclose(dcm_from_quat(q_ac), dcm_from_quat(q_bc) @ dcm_from_quat(q_ab), atol=1e-14)
    assert np.array_equal(q_ac, quat_mul(q_ab, q_bc))


def test_body_axes_example():
    # Yaw 90° (nose east): north in reference is -y (left) in body; body x is east.
    q = quat_exp([0.0, 0.0, np.pi / 2])
    assert np.allclose(rotate_ref_to_body(q, [1.0, 0.0, 0.0]), [0.0, -1.0, 0.0], atol=1e-15)
    assert np.allclose(rotate_body_to_ref(q, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    # Pitch up 30°: body x points up, i.e. negative down component in reference
    q = quat_exp([0.0, np.radians(30), 0.0])
    x_ref = rotate_body_to_ref(q, [1.0, 0.0, 0.0])
    assert np.allclose(x_ref, [np.cos(np.radians(30)), 0.0, -0.5], atol=1e-15)


def test_kinematics_convention_qdot_half_q_omega_body():
    # q(t+h) = q ⊗ Exp(h ω_body) must give dC/dt = -[ω×] C  (ω in body axes).
    q = random_unit_quats(1, seed=3)[0]
    omega = np.array([0.3, -0.7, 1.1])
    h = 1e-6
    c0 = dcm_from_quat(q)
    c1 = dcm_from_quat(quat_mul(q, quat_exp(h * omega)))
    wx = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
    assert np.allclose((c1 - c0) / h, -wx @ c0, atol=1e-5)
    # and the derivative of q itself: q̇ = ½ q ⊗ (0, ω)
    qdot = (quat_mul(q, quat_exp(h * omega)) - q) / h
    assert np.allclose(qdot, 0.5 * quat_mul(q, np.r_[0.0, omega]), atol=1e-5)


def test_broadcasting_shapes():
    q = random_unit_quats(6).reshape(2, 3, 4)
    p = random_unit_quats(3, seed=1)
    assert quat_mul(q, p).shape == (2, 3, 4)
    assert quat_mul(q[:, :1], p).shape == (2, 3, 4)
    assert np.shape(quat_norm(q)) == (2, 3)
    assert rotate_ref_to_body(q, np.ones(3)).shape == (2, 3, 3)
    assert dcm_from_quat(q).shape == (2, 3, 3, 3)
    assert quat_identity((5, 2)).shape == (5, 2, 4)
    assert quat_identity(4).shape == (4, 4)
    assert np.array_equal(quat_identity(), [1.0, 0.0, 0.0, 0.0])
    # batched product equals the loop
    for a in range(2):
        for b in range(3):
            assert np.array_equal(quat_mul(q, p)[a, b], quat_mul(q[a, b], p[b]))


def test_normalize_and_norm_extreme_scales():
    q = np.array([3.0, 0.0, 4.0, 0.0])
    assert np.isclose(quat_norm(q), 5.0)
    for s in (1e-200, 1e200):
        assert np.isclose(quat_norm(s * q), 5.0 * s, rtol=1e-15)
        assert np.allclose(quat_normalize(s * q), q / 5.0, atol=1e-16)
    assert np.allclose(quat_inv(2.0 * quat_exp([0.1, 0.2, 0.3])), 0.5 * quat_conj(quat_exp([0.1, 0.2, 0.3])))


def test_attitude_error_tiny_angles_and_symmetry():
    for a in (1e-14, 1e-10, 1e-6, 0.5, 3.0):
        qa = quat_exp([0.3, -0.2, 0.1])
        qb = quat_mul(qa, quat_exp(np.array([0.0, a, 0.0])))
        # the product qa ⊗ Exp rounds qb's components (~1e-16); relative to identity see test_rotvec_*
        assert np.isclose(attitude_error(qa, qb), a, rtol=1e-12, atol=4e-16)
        assert abs(attitude_error(qa, qb) - attitude_error(qb, qa)) <= 4e-16  # symmetric to rounding
        assert attitude_error(-qa, qb) == attitude_error(qa, qb)  # sign flips are exact
