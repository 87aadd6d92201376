"""Bad input raises typed errors naming the argument, the valid names or the time."""

import numpy as np
import pytest

import allattitude as aa
from allattitude.errors import (
    ConfigError,
    NonFiniteError,
    NotUnitQuaternionError,
    ShapeError,
    SingularityError,
    StepSizeError,
    UnknownNameError,
)
from allattitude.attitude import UnsupportedCombinationError


@pytest.mark.parametrize("step", [0.0, -0.01, np.nan, np.inf, "x"])
def test_bad_step(step):
    with pytest.raises(StepSizeError, match="step"):
        aa.propagate("shin2006", 1.0, step)


@pytest.mark.parametrize("duration", [0.0, -1.0, np.nan, np.inf])
def test_bad_duration(duration):
    with pytest.raises(StepSizeError, match="duration"):
        aa.propagate("shin2006", duration, 0.01)


def test_duration_not_multiple_of_step():
    with pytest.raises(StepSizeError, match="not an integer multiple"):
        aa.propagate("shin2006", 1.0, 0.03)
    # within 1e-9 relative it is accepted (floating-point representations of 0.1 etc.)
    tr = aa.propagate("shin2006", 0.3, 0.1)
    assert tr.t.shape == (4,) and tr.t[-1] == pytest.approx(0.3)


def test_unknown_method_and_integrator_list_valid_names():
    with pytest.raises(UnknownNameError, match="dual_euler"):
        aa.propagate("shin2006", 1.0, 0.01, method="rodrigues")
    with pytest.raises(UnknownNameError, match="magnus4"):
        aa.propagate("shin2006", 1.0, 0.01, integrator="rk45")


@pytest.mark.parametrize("method", ["dcm", "dual_euler", "euler321"])
def test_geometric_integrator_needs_quaternion(method):
    with pytest.raises(UnsupportedCombinationError, match="quaternion"):
        aa.propagate("shin2006", 1.0, 0.01, method=method, integrator="rkmk4")


def test_unknown_option_and_option_values():
    with pytest.raises(UnknownNameError, match="orthogonalize"):
        aa.propagate("shin2006", 1.0, 0.01, method="dcm", orthogonalise="polar")
    with pytest.raises(UnknownNameError, match="gram_schmidt"):
        aa.propagate("shin2006", 1.0, 0.01, method="dcm", orthogonalize="qr")
    with pytest.raises(UnknownNameError, match="every_step"):
        aa.propagate("shin2006", 1.0, 0.01, renormalize="sometimes")
    with pytest.raises(UnknownNameError, match="rk4"):
        aa.propagate("shin2006", 1.0, 0.01, integrator="ab3", startup="ab2")
    with pytest.raises(ConfigError, match="switch_to_ordinary_rad"):
        aa.propagate("shin2006", 1.0, 0.01, method="dual_euler", switch_to_ordinary_rad=1.0,
                     switch_to_reversed_rad=0.5)
    with pytest.raises(ConfigError, match="k"):
        aa.propagate("shin2006", 1.0, 0.01, k=-1.0)


def test_unknown_profile_lists_valid():
    with pytest.raises(UnknownNameError, match="shin2006"):
        aa.propagate("loop", 1.0, 0.01)


def test_rates_wrong_shape_names_time():
    with pytest.raises(ShapeError, match=r"rates\(0\.0\)"):
        aa.propagate(lambda t: (1.0, 2.0), 1.0, 0.01)
    with pytest.raises(ShapeError):
        aa.propagate(np.zeros(4), 1.0, 0.01)


def test_rates_non_finite_names_time():
    def bad(t):
        return (0.0, 1.0 / (t - 0.5) if t != 0.5 else np.nan, 0.0)

    with pytest.raises(NonFiniteError, match=r"rates\(0\.5\)"):
        aa.propagate(bad, 1.0, 0.01)


def test_bad_q0():
    with pytest.raises(NotUnitQuaternionError):
        aa.propagate("shin2006", 1.0, 0.01, q0=[1.0, 1.0, 0.0, 0.0])
    with pytest.raises(ShapeError):
        aa.propagate("shin2006", 1.0, 0.01, q0=[1.0, 0.0, 0.0])
    with pytest.raises(NonFiniteError):
        aa.propagate("shin2006", 1.0, 0.01, q0=[np.nan, 0.0, 0.0, 0.0])


def test_euler321_start_at_singularity():
    from allattitude.rotation import quat_from_euler

    with pytest.raises(SingularityError):
        aa.propagate("shin2006", 1.0, 0.01, method="euler321", q0=quat_from_euler(0.0, np.pi / 2, 0.0))


def test_kh_bound_refused():
    with pytest.raises(StepSizeError, match="kh <= 1"):
        aa.propagate("shin2006", 1.0, 0.2, k=10.0)
    # k = 0 and the explicit opt-out are allowed
    aa.propagate("shin2006", 1.0, 0.2, k=0.0)
    aa.propagate("shin2006", 1.0, 0.2, k=10.0, check_kh=False)


@pytest.mark.parametrize("integrator", ["rk4", "ab3", "magnus4", "rkmk4", "local_linearization"])
def test_callable_rates_not_sampled_beyond_horizon(integrator):
    """Rates defined only on [t0, t0 + duration] (e.g. an interpolated record that returns NaN
    outside) must work: no node of any step lies past the end, so none may be sampled."""
    T = 1.0
    seen = []

    def rates(t):
        seen.append(t)
        return (0.1, np.pi, -0.1) if t <= T + 1e-12 else (np.nan, np.nan, np.nan)

    tr = aa.propagate(rates, T, 0.01, integrator=integrator)
    assert tr.failures == [] and tr.t[-1] == pytest.approx(T)
    assert max(seen) <= T + 1e-12
    b = aa.propagate_batch(rates, T, 0.01, np.array([[1.0, 0.0, 0.0, 0.0]]), integrator=integrator)
    np.testing.assert_array_equal(b.quat[0], tr.quat[-1])


@pytest.mark.parametrize("k", [np.nan, np.inf, -1.0])
def test_bad_k_refused_for_geometric_integrators_too(k):
    """The geometric steppers have no constraint term, but a NaN/negative k is still bad
    input and must not be accepted silently."""
    with pytest.raises(ConfigError, match="k"):
        aa.propagate("shin2006", 1.0, 0.01, integrator="buss1", k=k)


def test_reference_q0_checked_like_propagate():
    """The reference used to normalise any q0 silently (|q| = 2 accepted) and passed a zero
    or mis-shaped q0 on as an untyped error from SciPy/NumPy."""
    from allattitude.attitude.reference import reference_quat

    t = np.array([0.0, 1.0])
    with pytest.raises(NotUnitQuaternionError, match="q0"):
        reference_quat(t, q0=[0.0, 0.0, 0.0, 0.0], duration=1.0)
    with pytest.raises(NotUnitQuaternionError, match="q0"):
        reference_quat(t, q0=[2.0, 0.0, 0.0, 0.0], duration=1.0)
    with pytest.raises(ShapeError, match="q0"):
        reference_quat(t, q0=np.full((2, 4), 0.5), duration=1.0)


@pytest.mark.parametrize("flag", ["no", "False", 0, None])
def test_check_kh_must_be_a_bool(flag):
    """check_kh='no' used to mean True (bool of a non-empty string) and so refused kh > 1."""
    with pytest.raises(ConfigError, match="check_kh"):
        aa.propagate("shin2006", 1.0, 0.2, k=10.0, check_kh=flag)
