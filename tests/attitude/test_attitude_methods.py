"""Method-specific behaviour: quaternion constraint, DCM orthogonalisation and a13 failure,
dual-Euler switching, Euler 3-2-1 singularity stop, rate inputs, geometric norm."""

import numpy as np
import pytest
from numba import njit

import allattitude as aa
from allattitude.attitude import GEOMETRIC_INTEGRATORS, Trajectory
from allattitude.attitude.dual_euler import ordinary_to_reversed, reversed_to_ordinary
from allattitude.attitude.quaternion import ConstraintStabilityWarning
from allattitude.attitude.reference import reference_quat
from allattitude.rotation import attitude_error, quat_from_euler, quat_from_reversed_euler


# --- quaternion --------------------------------------------------------------------------

def test_constraint_term_damps_norm_error():
    free = aa.propagate("shin2006", 10.0, 0.01, integrator="ab2", k=0.0)
    damped = aa.propagate("shin2006", 10.0, 0.01, integrator="ab2", k=10.0)
    assert np.max(np.abs(damped.norm_error)) < 0.1 * np.max(np.abs(free.norm_error))
    # without the term AB2's norm error grows along the run, with it it stays bounded
    assert abs(free.norm_error[-1]) > 0.5 * np.max(np.abs(free.norm_error))


def test_renormalize_every_step():
    tr = aa.propagate("shin2006", 10.0, 0.05, integrator="ab2", k=0.0, renormalize="every_step")
    assert np.max(np.abs(tr.norm_error)) < 1e-15


def test_ab2_at_kh_half_warns():
    """AB2 damps the norm mode only for kh < 0.5; the study's k = 10, h = 0.05 sits on it."""
    with pytest.warns(ConstraintStabilityWarning, match="ab2"):
        aa.propagate("shin2006", 1.0, 0.05, integrator="ab2", k=10.0)


@pytest.mark.parametrize("integrator", GEOMETRIC_INTEGRATORS)
def test_geometric_norm_1e5_steps(integrator):
    tr = aa.propagate("shin2006", 1000.0, 0.01, integrator=integrator)
    assert tr.t.size == 100001
    assert np.max(np.abs(tr.norm_error)) < 1e-13


# --- dcm -------------------------------------------------------------------------------

def test_dcm_a13_failure_recorded_not_clamped_silently():
    """The study's failure: AB-2, h = 0.05, un-orthogonalised DCM, |a13| > 1 near t = 6 s."""
    tr = aa.propagate("shin2006", 10.0, 0.05, method="dcm", integrator="ab2", orthogonalize="none")
    assert tr.failures, "expected |a13| > 1 near t = 6 s"
    ev = tr.failures[0]
    assert 5.5 < ev.time_s < 6.5 and "a13" in ev.reason
    assert np.all(np.isfinite(tr.euler))


def test_dcm_a13_detection_on_synthetic_state():
    C = np.tile(np.eye(3).reshape(9), (5, 1))
    C[3, :3] = (0.0, 0.0, -1.01)  # pitch-up 90° with a 1 % overshoot in a13
    tr = Trajectory(t=np.arange(5) * 0.1, native_state=C, euler_set=np.zeros(5, np.int8), method="dcm",
                    integrator="rk4", step_s=0.1, options={})
    assert len(tr.failures) == 1 and tr.failures[0].time_s == pytest.approx(0.3)
    assert tr.euler[3, 1] == pytest.approx(np.pi / 2)  # clipped, and recorded


@pytest.mark.parametrize("mode", ["cofactor", "first_order", "polar", "gram_schmidt"])
def test_orthogonalization_keeps_matrix_orthogonal(mode):
    none = aa.propagate("shin2006", 10.0, 0.05, method="dcm", integrator="ab2", orthogonalize="none")
    tr = aa.propagate("shin2006", 10.0, 0.05, method="dcm", integrator="ab2", orthogonalize=mode)
    # one correction per step leaves O(ε²) of the step's O(ε) error: ~1e-6 here vs 8e-2
    assert np.max(tr.orthogonality_error) < 1e-4 * np.max(none.orthogonality_error)


def test_polar_is_closest_rotation():
    from allattitude.attitude._kernels import _orth
    from allattitude.attitude._convert import project_to_rotation

    rng = np.random.default_rng(3)
    C = np.asarray(aa.rotation.dcm_from_quat(quat_from_euler(0.3, -0.5, 1.0))) + 1e-3 * rng.normal(size=(3, 3))
    x = C.reshape(9).copy()
    _orth(x, 3, np.empty(9))
    np.testing.assert_allclose(x.reshape(3, 3), project_to_rotation(C), atol=1e-14)


def test_literal_cofactor_reading_is_unstable():
    """Eq. (5) read literally (C ← cof C each step) doubles a norm error per step."""
    from allattitude.attitude._kernels import _orth

    x = (1.0 + 1e-8) * np.eye(3).reshape(9)
    errs = []
    for _ in range(5):
        _orth(x, 5, np.empty(9))
        errs.append(abs(x[0] - 1.0))
    assert errs[-1] > 10 * errs[0]
    y = (1.0 + 1e-8) * np.eye(3).reshape(9)
    _orth(y, 1, np.empty(9))  # the default, determinant-normalised average
    assert abs(y[0] - 1.0) < 1e-15


def test_literal_cofactor_run_is_flagged():
    """Integrated with the literal reading the matrix degenerates; the run says so."""
    tr = aa.propagate("shin2006", 10.0, 0.01, method="dcm", integrator="rk4", orthogonalize="cofactor_literal")
    assert any("degenerate" in ev.reason for ev in tr.failures)
    assert np.all(np.isfinite(tr.quat))
    ok = aa.propagate("shin2006", 10.0, 0.01, method="dcm", integrator="rk4")
    assert ok.failures == []


# --- dual Euler ----------------------------------------------------------------------------

def test_set_conversions_exact():
    rng = np.random.default_rng(0)
    for _ in range(50):
        yaw, pitch, roll = rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)
        yr, pr, rr = ordinary_to_reversed(yaw, pitch, roll)
        qa = quat_from_euler(yaw, pitch, roll)
        qb = quat_from_reversed_euler(yr, pr, rr)
        assert attitude_error(qa, qb) < 1e-14
        back = reversed_to_ordinary(yr, pr, rr)
        assert attitude_error(quat_from_euler(*back), qa) < 1e-14


def test_dual_euler_switches_and_stays_continuous():
    tr = aa.propagate("shin2006", 10.0, 0.01, method="dual_euler", integrator="rk4")
    assert tr.n_switches >= 4
    sw = np.flatnonzero(np.diff(tr.euler_set) != 0)
    ref = reference_quat(tr.t, "shin2006", duration=10.0)
    err = attitude_error(tr.quat, ref)
    for i in sw:
        # the error just after a switch equals the error before it (no jump from the conversion)
        assert abs(err[i + 1] - err[i]) < 1e-9
    # switching rule: ordinary samples have |θ| ≤ π/4, reversed ones |θ| ≥ π/4 (one-threshold default)
    pitch = tr.euler[:, 1]
    assert np.all(np.abs(pitch[tr.euler_set == 0]) <= np.pi / 4 + 1e-12)
    assert np.all(np.abs(pitch[tr.euler_set == 1]) >= np.pi / 4 - 1e-12)


def test_dual_euler_hysteresis_thresholds():
    tr = aa.propagate("shin2006", 10.0, 0.01, method="dual_euler", switch_to_reversed_rad=1.2,
                      switch_to_ordinary_rad=0.3)
    pitch = tr.euler[:, 1]
    assert np.all(np.abs(pitch[tr.euler_set == 0]) <= 1.2 + 1e-12)
    assert np.all(np.abs(pitch[tr.euler_set == 1]) >= 0.3 - 1e-12)
    ref = reference_quat(tr.t, "shin2006", duration=10.0)
    assert np.max(attitude_error(tr.quat, ref)) < 1e-5


def test_dual_euler_ab_restarts_after_switch():
    """AB history is discarded at a switch (else the first AB step mixes two sets' rates and
    the method would drop to first order); AB3 through ≥ 4 switches keeps its 3rd order."""
    errs = []
    for h in (0.01, 0.005):
        tr = aa.propagate("shin2006", 10.0, h, method="dual_euler", integrator="ab3")
        assert tr.n_switches >= 4
        errs.append(np.max(attitude_error(tr.quat, reference_quat(tr.t, "shin2006", duration=10.0))))
    assert errs[0] / errs[1] > 2**2.7


# --- euler 3-2-1 -----------------------------------------------------------------------------

def test_euler321_stops_before_singularity():
    tr = aa.propagate((0.0, 1.0, 0.0), 3.0, 0.01, method="euler321")
    assert len(tr.failures) == 1 and "singularity" in tr.failures[0].reason
    assert np.all(np.isfinite(tr.native_state)) and np.all(np.isfinite(tr.quat))
    assert tr.t[-1] == pytest.approx(tr.failures[0].time_s)
    assert np.pi / 2 - np.deg2rad(1.0) < tr.euler[-1, 1] < np.pi / 2
    assert tr.t.size < 301


# --- rate inputs -----------------------------------------------------------------------------

def test_python_and_numba_callables_match_named_profile():
    named = aa.propagate("shin2006", 2.0, 0.01, integrator="ab3")

    def py(t):
        p = np.pi / 4 * np.sin(np.pi * t)
        return (p, np.pi, -p)

    @njit
    def nb(t):
        p = np.pi / 4 * np.sin(np.pi * t)
        return (p, np.pi, -p)

    for f in (py, nb):
        for integ in ("ab3", "rk4", "magnus4", "buss2"):
            a = aa.propagate("shin2006", 2.0, 0.01, integrator=integ)
            b = aa.propagate(f, 2.0, 0.01, integrator=integ)
            np.testing.assert_allclose(a.quat, b.quat, atol=1e-14)
    assert named.quat.shape == (201, 4)


def test_trajectory_fields():
    tr = aa.propagate("shin2006", 1.0, 0.01, method="dual_euler", integrator="ab2")
    assert tr.t.shape == (101,) and tr.quat.shape == (101, 4) and tr.euler.shape == (101, 3)
    assert tr.position.shape == (101, 3) and tr.failures == []
    assert tr.method == "dual_euler" and tr.integrator == "ab2" and tr.step_s == 0.01
    assert tr.options["startup"] == "rk4"
    np.testing.assert_allclose(np.linalg.norm(tr.quat, axis=1), 1.0, atol=1e-15)


def test_kernel_set_switch_converts_exactly():
    """The compiled switch (_kernels._dual_switch, its own copy of the conversions) returns
    the right set by the documented rule and the same attitude to round-off, both ways."""
    from allattitude.attitude._kernels import _dual_switch

    rng = np.random.default_rng(11)
    sw, s_ord = np.pi / 4, np.sin(np.pi / 4)
    for _ in range(300):
        x = np.array([rng.uniform(-3, 3), rng.uniform(-1.55, 1.55), rng.uniform(-3, 3)])
        q_before = quat_from_euler(*x)
        expect = int(abs(x[1]) > sw)  # x[1] is the principal pitch here
        mode = _dual_switch(x, 0, sw, s_ord)
        assert mode == expect
        q_after = quat_from_reversed_euler(*x) if mode else quat_from_euler(*x)
        assert attitude_error(q_before, q_after) < 2e-15
        y = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1.55, 1.55)])
        q_before = quat_from_reversed_euler(*y)
        expect = 0 if abs(np.sin(y[1]) * np.cos(y[2])) < s_ord else 1
        mode = _dual_switch(y, 1, sw, s_ord)
        assert mode == expect
        q_after = quat_from_reversed_euler(*y) if mode else quat_from_euler(*y)
        assert attitude_error(q_before, q_after) < 2e-15


def test_kh_warning_points_at_the_callers_line():
    """The warning must name the user's call (stacklevel), not a line inside the library."""
    for fn in (lambda: aa.propagate("shin2006", 1.0, 0.05, integrator="ab2", k=10.0),
               lambda: aa.propagate_batch("shin2006", 1.0, 0.05, np.array([[1.0, 0, 0, 0]]), integrator="ab2",
                                          k=10.0)):
        with pytest.warns(ConstraintStabilityWarning) as rec:
            fn()
        assert rec[0].filename == __file__, rec[0].filename
