"""propagate_batch equals single-trajectory propagate; shapes and keep options."""

import numpy as np
import pytest

import allattitude as aa
from allattitude.attitude import available_pairs


def _q0(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


# One pair per method plus the Lie driver; the Adams–Bashforth path of the (shared) additive
# driver is covered by dcm/ab2.  Each pair compiles a parallel kernel (~10 s cold), so no more.
@pytest.mark.parametrize("method, integrator", [("quaternion", "rk4"), ("dcm", "ab2"),
                                                ("dual_euler", "rk4"), ("euler321", "rk4"),
                                                ("quaternion", "magnus4")])
def test_batch_equals_single(method, integrator):
    q0 = _q0(6)
    amp = np.linspace(0.2, 1.0, 6)
    b = aa.propagate_batch("shin2006", 2.0, 0.01, q0, method=method, integrator=integrator, keep="all",
                           amplitude_rad_s=amp)
    assert b.quat.shape == (6, 201, 4)
    for j in range(6):
        s = aa.propagate("shin2006", 2.0, 0.01, method=method, integrator=integrator, q0=q0[j],
                         amplitude_rad_s=amp[j])
        if s.failures:
            assert j in b.failures
            continue
        np.testing.assert_array_equal(b.native_state[j], s.native_state)


def test_keep_final_and_every_k():
    q0 = _q0(3)
    rates = np.array([[0.1, 0.2, 0.3], [0.0, 1.0, 0.0], [-0.5, 0.0, 0.5]])
    fin = aa.propagate_batch(rates, 1.0, 0.01, q0, keep="final")
    k10 = aa.propagate_batch(rates, 1.0, 0.01, q0, keep=10)
    assert fin.quat.shape == (3, 4) and k10.quat.shape == (3, 11, 4)
    np.testing.assert_array_equal(fin.quat, k10.quat[:, -1])
    for j in range(3):
        s = aa.propagate(rates[j], 1.0, 0.01, q0=q0[j])
        np.testing.assert_array_equal(k10.quat[j], s.quat[::10])


def test_batch_bad_input():
    from allattitude.errors import ConfigError, NotUnitQuaternionError, ShapeError

    with pytest.raises(ShapeError):
        aa.propagate_batch("shin2006", 1.0, 0.01, np.array([1.0, 0, 0, 0]))
    with pytest.raises(NotUnitQuaternionError, match=r"q0\[1\]"):
        aa.propagate_batch("shin2006", 1.0, 0.01, np.array([[1.0, 0, 0, 0], [2.0, 0, 0, 0]]))
    with pytest.raises(ConfigError, match="keep"):
        aa.propagate_batch("shin2006", 1.0, 0.01, _q0(2), keep="some")
    with pytest.raises(ShapeError, match="amplitude_rad_s"):
        aa.propagate_batch("shin2006", 1.0, 0.01, _q0(2), amplitude_rad_s=np.ones(3))


def test_available_pairs_cover_names():
    pairs = available_pairs()
    assert len(pairs) == len(set(pairs)) == 4 * 8 + 5


@pytest.mark.parametrize("keep", ["final", 7, "all"])
def test_batch_dcm_a13_failure_seen_between_kept_samples(keep):
    """The study's DCM failure (|a13| > 1 near t = 6 s, AB-2, h = 0.05, no orthogonalisation)
    is over by t = 10 s: a batch that keeps only some samples must still report it, at the
    time the single run reports."""
    kw = dict(method="dcm", integrator="ab2", orthogonalize="none")
    s = aa.propagate("shin2006", 10.0, 0.05, **kw)
    assert s.failures and abs(s.native_state[-1, 2]) < 1.0
    b = aa.propagate_batch("shin2006", 10.0, 0.05, np.array([[1.0, 0.0, 0.0, 0.0]]), keep=keep, **kw)
    assert 0 in b.failures and "a13" in b.failures[0][0].reason
    assert b.failures[0][0].time_s == pytest.approx(s.failures[0].time_s)


def test_batch_stopped_rows_are_flagged_not_silent():
    """A trajectory that stops (euler321 near the vertical) has NaN rows after the stop:
    exactly those rows are .valid == False, it is in .failures at the single run's stop
    time, and the other trajectories are untouched."""
    rates = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.3]])
    q0 = np.tile([1.0, 0.0, 0.0, 0.0], (2, 1))
    for keep in ("final", 10, "all"):
        b = aa.propagate_batch(rates, 3.0, 0.01, q0, method="euler321", keep=keep)
        s = aa.propagate(rates[0], 3.0, 0.01, method="euler321")
        assert list(b.failures) == [0]
        assert b.failures[0][0].time_s == pytest.approx(s.failures[0].time_s)
        assert b.valid[1].all() and not b.valid[0, -1]
        q = b.quat if keep != "final" else b.quat[:, None, :]
        valid = b.valid if keep != "final" else b.valid[:, -1:]
        assert np.all(np.isnan(q[~valid])) and np.all(np.isfinite(q[valid]))


def test_batch_flags_degenerate_dcm():
    """Eq. (5) read literally collapses C to 0; the batch then returned the identity
    quaternion with no failure at all.  It must say so, like the single run."""
    q0 = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    b = aa.propagate_batch("shin2006", 10.0, 0.01, q0, method="dcm", integrator="rk4",
                           orthogonalize="cofactor_literal")
    assert sorted(b.failures) == [0, 1]
    assert all(any("degenerate" in ev.reason for ev in evs) for evs in b.failures.values())
    ok = aa.propagate_batch("shin2006", 10.0, 0.01, q0, method="dcm", integrator="rk4")
    assert ok.failures == {}
