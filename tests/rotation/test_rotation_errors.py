"""Every bad input raises the typed error, and the message names the argument."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import allattitude.rotation as rot
from allattitude.errors import (
    InputError,
    NonFiniteError,
    NotRotationMatrixError,
    NotUnitQuaternionError,
    ShapeError,
)

GOOD_Q = np.array([1.0, 0.0, 0.0, 0.0])
GOOD_C = np.eye(3)

# (function, positional args, index of the argument under test, its name)
QUAT_UNIT_FUNCS = [
    (rot.dcm_from_quat, (GOOD_Q,), 0, "q"),
    (rot.euler_from_quat, (GOOD_Q,), 0, "q"),
    (rot.euler_singular, (GOOD_Q,), 0, "q"),
    (rot.reversed_euler_from_quat, (GOOD_Q,), 0, "q"),
    (rot.reversed_euler_singular, (GOOD_Q,), 0, "q"),
    (rot.rotate_ref_to_body, (GOOD_Q, np.ones(3)), 0, "q"),
    (rot.rotate_body_to_ref, (GOOD_Q, np.ones(3)), 0, "q"),
    (rot.quat_log, (GOOD_Q,), 0, "q"),
    (rot.axis_angle_from_quat, (GOOD_Q,), 0, "q"),
    (rot.quat_canonical, (GOOD_Q,), 0, "q"),
    (rot.to_scipy, (GOOD_Q,), 0, "q"),
    (rot.attitude_error, (GOOD_Q, GOOD_Q), 0, "qa"),
    (rot.attitude_error, (GOOD_Q, GOOD_Q), 1, "qb"),
    (rot.slerp, (GOOD_Q, GOOD_Q, 0.5), 0, "q0"),
    (rot.slerp, (GOOD_Q, GOOD_Q, 0.5), 1, "q1"),
    (rot.set2_ypr_from_quat, (GOOD_Q,), 0, "q"),
    (rot.set2_rpy_from_quat, (GOOD_Q,), 0, "q"),
    (rot.check_unit_quat, (GOOD_Q, "q_wind"), 0, "q_wind"),
]
QUAT_ANY_FUNCS = [
    (rot.quat_mul, (GOOD_Q, GOOD_Q), 0, "p"),
    (rot.quat_mul, (GOOD_Q, GOOD_Q), 1, "q"),
    (rot.quat_compose, (GOOD_Q, GOOD_Q), 0, "q_ab"),
    (rot.quat_compose, (GOOD_Q, GOOD_Q), 1, "q_bc"),
    (rot.quat_conj, (GOOD_Q,), 0, "q"),
    (rot.quat_norm, (GOOD_Q,), 0, "q"),
    (rot.quat_inv, (GOOD_Q,), 0, "q"),
    (rot.quat_normalize, (GOOD_Q,), 0, "q"),
]
MATRIX_FUNCS = [
    (rot.quat_from_dcm, (GOOD_C,), 0, "C"),
    (rot.euler_from_dcm, (GOOD_C,), 0, "C"),
    (rot.reversed_euler_from_dcm, (GOOD_C,), 0, "C"),
    (rot.check_rotation_matrix, (GOOD_C, "C_body_from_ref"), 0, "C_body_from_ref"),
]
VECTOR_FUNCS = [
    (rot.rotate_ref_to_body, (GOOD_Q, np.ones(3)), 1, "v_ref"),
    (rot.rotate_body_to_ref, (GOOD_Q, np.ones(3)), 1, "v_body"),
    (rot.quat_exp, (np.ones(3),), 0, "rotvec"),
    (rot.quat_from_rotvec, (np.ones(3),), 0, "rotvec"),
    (rot.quat_from_axis_angle, (np.ones(3), 0.1), 0, "axis"),
]
ANGLE_FUNCS = [
    (f, (0.1, 0.2, 0.3), i, n)
    for f, names in [
        (rot.quat_from_euler, ("yaw", "pitch", "roll")),
        (rot.dcm_from_euler, ("yaw", "pitch", "roll")),
        (rot.quat_from_reversed_euler, ("yaw_r", "pitch_r", "roll_r")),
        (rot.dcm_from_reversed_euler, ("yaw_r", "pitch_r", "roll_r")),
        (rot.set2_ypr_from_set1, ("chi", "gamma", "mu")),
        (rot.set2_rpy_from_set1, ("chi", "gamma", "mu")),
        (rot.set1_from_set2_ypr, ("psi", "theta", "phi")),
        (rot.set1_from_set2_rpy, ("psi", "theta", "phi")),
        (rot.quat_from_set2_ypr, ("psi", "theta", "phi")),
        (rot.quat_from_set2_rpy, ("psi", "theta", "phi")),
        (rot.set2_ypr_roll_from_set1_bank, ("mu", "psi", "theta")),
    ]
    for i, n in enumerate(names)
] + [
    (rot.slerp, (GOOD_Q, GOOD_Q, 0.5), 2, "s"),
    (rot.quat_from_axis_angle, (np.ones(3), 0.1), 1, "angle"),
]


def _with(args, i, value):
    a = list(args)
    a[i] = value
    return a


def _ids(cases):
    return [f"{f.__name__}-{n}" for f, _, _, n in cases]


def _check(exc_type, f, args, i, name, bad):
    with pytest.raises(exc_type) as info:
        f(*_with(args, i, bad))
    assert str(info.value).startswith(f"{name}:"), str(info.value)
    assert isinstance(info.value, InputError) and isinstance(info.value, ValueError)


@pytest.mark.parametrize("f,args,i,name", QUAT_UNIT_FUNCS + QUAT_ANY_FUNCS, ids=_ids(QUAT_UNIT_FUNCS + QUAT_ANY_FUNCS))
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_quaternion_non_finite(f, args, i, name, bad):
    q = np.tile(GOOD_Q, (3, 1))
    q[1, 2] = bad
    _check(NonFiniteError, f, args, i, name, q)


@pytest.mark.parametrize("f,args,i,name", QUAT_UNIT_FUNCS + QUAT_ANY_FUNCS, ids=_ids(QUAT_UNIT_FUNCS + QUAT_ANY_FUNCS))
@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((2, 5)), np.zeros((4, 3)), 1.0, "abc", [[1, 0, 0, 0], [1, 0]]])
def test_quaternion_wrong_shape(f, args, i, name, bad):
    _check(ShapeError, f, args, i, name, bad)


@pytest.mark.parametrize("f,args,i,name", QUAT_UNIT_FUNCS, ids=_ids(QUAT_UNIT_FUNCS))
@pytest.mark.parametrize("scale", [0.0, 1.0 + 2e-6, 1.0 - 2e-6, 2.0, 1e-300])
def test_not_unit_quaternion(f, args, i, name, scale):
    q = np.tile(GOOD_Q, (2, 1))
    q[1] *= scale
    _check(NotUnitQuaternionError, f, args, i, name, q)


@pytest.mark.parametrize("f,args,i,name", QUAT_UNIT_FUNCS, ids=_ids(QUAT_UNIT_FUNCS))
def test_unit_tolerance_accepts_small_drift(f, args, i, name):
    f(*_with(args, i, GOOD_Q * (1.0 + 5e-7)))


@pytest.mark.parametrize("f", [rot.quat_inv, rot.quat_normalize], ids=["inv", "normalize"])
def test_zero_quaternion_cannot_be_inverted_or_normalized(f):
    with pytest.raises(NotUnitQuaternionError, match=r"^q: zero quaternion at index \(1,\)"):
        f(np.array([GOOD_Q, np.zeros(4)]))


def test_normalize_accepts_any_nonzero():
    assert np.allclose(rot.quat_normalize([0.0, 0.0, 0.0, 1e-310]), [0, 0, 0, 1])
    assert np.allclose(rot.quat_normalize([2.0, 0.0, 0.0, 0.0]), GOOD_Q)


@pytest.mark.parametrize("f,args,i,name", MATRIX_FUNCS, ids=_ids(MATRIX_FUNCS))
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_matrix_non_finite(f, args, i, name, bad):
    c = np.tile(np.eye(3), (2, 1, 1))
    c[1, 0, 2] = bad
    _check(NonFiniteError, f, args, i, name, c)


@pytest.mark.parametrize("f,args,i,name", MATRIX_FUNCS, ids=_ids(MATRIX_FUNCS))
@pytest.mark.parametrize("bad", [np.eye(4), np.eye(3)[:2], np.ones(9), 3.0, np.zeros((3, 3, 2))])
def test_matrix_wrong_shape(f, args, i, name, bad):
    _check(ShapeError, f, args, i, name, bad)


@pytest.mark.parametrize("f,args,i,name", MATRIX_FUNCS, ids=_ids(MATRIX_FUNCS))
@pytest.mark.parametrize(
    "bad",
    [
        np.diag([1.0, 1.0, -1.0]),  # reflection
        -np.eye(3),  # reflection (det -1)
        np.eye(3) * (1 + 1e-5),  # scaled beyond tolerance
        np.zeros((3, 3)),
        np.array([[1.0, 1e-5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),  # sheared beyond tolerance
    ],
    ids=["reflection", "minus-identity", "scaled", "zero", "sheared"],
)
def test_not_rotation_matrix(f, args, i, name, bad):
    _check(NotRotationMatrixError, f, args, i, name, np.stack([np.eye(3), bad]))


def test_rotation_matrix_tolerance_documented():
    # within ROTATION_MATRIX_TOL: accepted, and the quaternion is unit anyway
    c = np.eye(3) * (1 + 0.4 * rot.ROTATION_MATRIX_TOL)
    assert np.isclose(np.linalg.norm(rot.quat_from_dcm(c)), 1.0)
    rot.check_rotation_matrix(np.eye(3) * (1 + 4e-4), "C", tol=1e-3)
    with pytest.raises(NotRotationMatrixError, match="^C: "):
        rot.check_rotation_matrix(np.eye(3) * (1 + 4e-4), "C")
    # tolerance can be loosened for quat_from_dcm explicitly
    rot.quat_from_dcm(np.eye(3) * (1 + 4e-4), tol=1e-3)


@pytest.mark.parametrize("f,args,i,name", VECTOR_FUNCS, ids=_ids(VECTOR_FUNCS))
@pytest.mark.parametrize("bad", [np.zeros(4), np.zeros((3, 2)), 1.0])
def test_vector_wrong_shape(f, args, i, name, bad):
    _check(ShapeError, f, args, i, name, bad)


@pytest.mark.parametrize("f,args,i,name", VECTOR_FUNCS, ids=_ids(VECTOR_FUNCS))
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_vector_non_finite(f, args, i, name, bad):
    _check(NonFiniteError, f, args, i, name, np.array([1.0, bad, 0.0]))


def test_zero_axis():
    with pytest.raises(InputError, match=r"^axis: zero vector"):
        rot.quat_from_axis_angle([0.0, 0.0, 0.0], 0.3)


@pytest.mark.parametrize("f,args,i,name", ANGLE_FUNCS, ids=_ids(ANGLE_FUNCS))
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_angle_non_finite(f, args, i, name, bad):
    _check(NonFiniteError, f, args, i, name, np.array([0.1, bad]))


@pytest.mark.parametrize("f,args,i,name", ANGLE_FUNCS, ids=_ids(ANGLE_FUNCS))
def test_angle_unreadable(f, args, i, name):
    _check(ShapeError, f, args, i, name, "ten degrees")


@pytest.mark.parametrize(
    "f,args,prefix",
    [
        (rot.quat_from_euler, (np.zeros(2), np.zeros(3), 0.0), "yaw, pitch, roll:"),
        (rot.dcm_from_reversed_euler, (np.zeros(2), np.zeros(3), 0.0), "yaw_r, pitch_r, roll_r:"),
        (rot.set2_ypr_from_set1, (np.zeros(2), np.zeros(3), 0.0), "chi, gamma, mu:"),
        (rot.quat_from_axis_angle, (np.ones((2, 3)), np.zeros(3)), "axis, angle:"),
        (rot.slerp, (GOOD_Q, GOOD_Q, np.zeros(3)), None),
        (rot.slerp, (np.tile(GOOD_Q, (2, 1)), GOOD_Q, np.zeros(3)), "q0, q1, s:"),
    ],
)
def test_shapes_must_broadcast(f, args, prefix):
    if prefix is None:  # broadcastable: fine
        assert f(*args).shape == (3, 4)
        return
    with pytest.raises(ShapeError) as info:
        f(*args)
    assert str(info.value).startswith(prefix)


@pytest.mark.parametrize(
    "f,args,prefix",
    [
        (rot.quat_mul, (np.zeros((2, 4)), np.zeros((3, 4))), "p, q:"),
        (rot.rotate_ref_to_body, (np.tile(GOOD_Q, (2, 1)), np.ones((3, 3))), "q, v_ref:"),
        (rot.attitude_error, (np.tile(GOOD_Q, (2, 1)), np.tile(GOOD_Q, (3, 1))), "qa, qb:"),
    ],
)
def test_batch_dims_must_broadcast(f, args, prefix):
    with pytest.raises(ShapeError) as info:
        f(*args)
    assert str(info.value).startswith(prefix)


def test_from_scipy_rejects_non_rotation():
    with pytest.raises(InputError, match="^rotation: expected a scipy"):
        rot.from_scipy(np.eye(3))
    assert np.allclose(rot.from_scipy(Rotation.identity()), GOOD_Q)


def test_error_message_names_index():
    q = np.tile(GOOD_Q, (2, 3, 1))
    q[1, 2, 3] = np.nan
    with pytest.raises(NonFiniteError, match=r"^q: contains NaN or infinity \(first at index \(1, 2, 3\)\)"):
        rot.dcm_from_quat(q)
    q = np.tile(GOOD_Q, (2, 3, 1))
    q[1, 1] *= 1.1
    with pytest.raises(NotUnitQuaternionError, match=r"^q: not a unit quaternion \(norm 1\.1 at index \(1, 1\)"):
        rot.euler_from_quat(q)


@pytest.mark.parametrize("tol", [np.nan, -1e-6, np.inf, "x"])
def test_bad_tolerance_refused(tol):
    """With tol = NaN every 'deviation > tol' test is False: 2·I and a norm-3 quaternion
    would pass as rotations.  A tolerance must be a finite number >= 0."""
    from allattitude.errors import ConfigError

    with pytest.raises(ConfigError, match="tol"):
        rot.quat_from_dcm(2.0 * np.eye(3), tol=tol)
    with pytest.raises(ConfigError, match="tol"):
        rot.check_unit_quat([3.0, 0.0, 0.0, 0.0], tol=tol)


@pytest.mark.parametrize("scale", [1e154, 1e200, 1e300])
def test_huge_rotation_vector_is_not_nan(scale):
    """|σ|² overflowed for |σ| > ~1e154 and Exp(σ) came back NaN; it must be a unit
    quaternion about the same axis (the angle itself is only known to an ulp of |σ|, so
    its phase is arbitrary)."""
    axis = np.array([0.6, -0.8, 0.0])
    q = rot.quat_from_rotvec(scale * axis)
    assert np.all(np.isfinite(q)) and abs(np.linalg.norm(q) - 1.0) < 1e-15
    np.testing.assert_allclose(np.cross(q[1:], axis), 0.0, atol=1e-15)


@pytest.mark.parametrize("bad_tol", [float("nan"), float("inf"), -1e-6, "small"])
def test_singularity_flags_reject_bad_tolerance(bad_tol):
    """A NaN tolerance used to make every singularity flag silently False."""
    from allattitude.errors import ConfigError
    from allattitude.rotation import (
        euler_from_dcm,
        euler_from_quat,
        euler_singular,
        reversed_euler_from_quat,
        reversed_euler_singular,
    )

    q = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])  # pitch exactly +90 deg
    calls = [
        lambda: euler_singular(q, tol=bad_tol),
        lambda: euler_from_quat(q, return_singular=True, tol=bad_tol),
        lambda: euler_from_dcm(np.eye(3), return_singular=True, tol=bad_tol),
        lambda: reversed_euler_singular(q, tol=bad_tol),
        lambda: reversed_euler_from_quat(q, return_singular=True, tol=bad_tol),
    ]
    for call in calls:
        with pytest.raises(ConfigError, match="tol"):
            call()
    assert bool(euler_singular(q))  # and the default still flags the vertical
