"""propagate's per-call fast path (issue 13 item 10): correctness only, no timing.

A call whose arguments are all plain values reuses the checked outcome of an earlier call with the
same arguments (a plan: options, kernel, its inputs); q0 is checked on every call.  These tests
check that the reuse changes nothing a user can see: the same results, fresh result objects, the
same typed errors and warnings, the work limits' environment variables, callables sampled anew.
And that the kernel's rate nodes are the table path's to the bit (the node at c = 1 carried over).
"""

import math
import warnings

import numpy as np
import pytest

import allattitude as aa
from allattitude.attitude.propagate import Trajectory
from allattitude.attitude.quaternion import ConstraintStabilityWarning
from allattitude.errors import (
    ConfigError,
    IgnoredOptionWarning,
    NotUnitQuaternionError,
    SingularityError,
    StepSizeError,
    UnknownNameError,
    WorkLimitError,
)

A, W, Q = math.pi / 4, math.pi, math.pi


def _shin_py(t):
    s = A * math.sin(W * t)
    return (s, Q, -s)


@pytest.mark.parametrize("method, integrator", [("quaternion", "rk4"), ("quaternion", "heun"), ("quaternion", "rk2"),
                                                ("quaternion", "ab3"), ("dual_euler", "rk4"), ("dcm", "rk4"),
                                                ("euler321", "heun")])
@pytest.mark.parametrize("k", [10.0, 0.0])
def test_named_profile_nodes_are_the_table_paths(method, integrator, k):
    """Nodes at t0 + (i + c) h, as the table of a callable: the same libm sin gives the same bits, and the
    node at c = 1 carried into the next step changes nothing (k = 0: the kinematics without the kλ term)."""
    opts = {"k": k} if method == "quaternion" else {}
    a = aa.propagate("shin2006", 3.0, 0.01, method=method, integrator=integrator, t0_s=0.37, **opts)
    b = aa.propagate(_shin_py, 3.0, 0.01, method=method, integrator=integrator, t0_s=0.37, **opts)
    np.testing.assert_array_equal(a.native_state, b.native_state)
    np.testing.assert_array_equal(a.t, b.t)


def test_k0_kernel_adds_no_constraint_term():
    """k = 0 runs the kinematics alone: one Euler step is x + h * quat_kinematics(x) exactly."""
    from allattitude.attitude.quaternion import quat_kinematics, quat_rate

    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.sqrt(np.sum(q0 * q0))
    tr = aa.propagate((0.3, -0.7, 1.1), 0.01, 0.01, integrator="euler", q0=q0, k=0.0)
    expected = q0 + 0.01 * np.array(quat_kinematics(*q0, 0.3, -0.7, 1.1))
    np.testing.assert_array_equal(tr.native_state[1], expected)
    np.testing.assert_array_equal(np.array(quat_rate(*q0, 0.3, -0.7, 1.1, 0.0)), np.array(quat_kinematics(*q0, 0.3, -0.7, 1.1)))


@pytest.mark.parametrize("method, integrator", [("quaternion", "rk4"), ("dcm", "ab2"), ("dual_euler", "rk4"),
                                                ("quaternion", "buss2")])
def test_repeated_calls_give_the_same_result_in_fresh_objects(method, integrator):
    a = aa.propagate("shin2006", 2.0, 0.01, method=method, integrator=integrator)
    a.native_state[:] = 0.0  # a caller scribbling on a result ...
    a.options["k"] = "scribbled"
    a.failures.append("x")
    b = aa.propagate("shin2006", 2.0, 0.01, method=method, integrator=integrator)
    c = aa.propagate("shin2006", np.float64(2.0), 0.01, method=method, integrator=integrator)  # not memoised
    assert b is not a and b.native_state is not a.native_state
    np.testing.assert_array_equal(b.native_state, c.native_state)  # ... changes nothing of the next call
    np.testing.assert_array_equal(b.t, c.t)
    np.testing.assert_array_equal(b.euler_set, c.euler_set)
    assert b.options == c.options and "scribbled" not in b.options.values()
    assert b.failures == c.failures == []


def test_make_builds_what_the_dataclass_builds():
    """Trajectory._make (the fast constructor) and Trajectory(...) give the same object, the dcm
    method's checks (__post_init__) included."""
    import dataclasses

    tr = aa.propagate("shin2006", 1.0, 0.01, method="dcm", orthogonalize="none")
    names = [f.name for f in dataclasses.fields(Trajectory)]
    kw = {n: getattr(tr, n) for n in names}
    kw["failures"] = []
    ref = Trajectory(**kw)
    fast = Trajectory._make(kw["t"], kw["native_state"], kw["euler_set"], kw["method"], kw["integrator"],
                            kw["step_s"], kw["options"], [], kw["n_switches"], kw["_velocity_body_mps"],
                            kw["_position0_m"])
    assert set(fast.__dict__) == set(names) == set(ref.__dict__)
    for n in names:
        a, b = getattr(fast, n), getattr(ref, n)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b, n


@pytest.mark.parametrize("bad, err", [
    ({"duration": True}, StepSizeError),  # True == 1 == 1.0 as a dict key: the type is part of the key
    ({"duration": 1}, None),  # an int duration is fine
    ({"step": -0.01}, StepSizeError),
    ({"duration": 1.005}, StepSizeError),
    ({"method": "quaternions"}, UnknownNameError),
    ({"k": -1.0}, ConfigError),
    ({"k": True}, ConfigError),
    ({"check_kh": 1}, ConfigError),
    ({"renormalize": "always"}, UnknownNameError),
    ({"q0": (1.0, 0.1, 0.0, 0.0)}, NotUnitQuaternionError),
    ({"orthogonalize": "cofactor"}, UnknownNameError),  # a dcm option with the quaternion method
])
def test_errors_after_a_memoised_call(bad, err):
    """The same typed errors whether or not an equal-looking call ran before."""
    args = {"duration": 1.0, "step": 0.01}
    aa.propagate("shin2006", **args)
    aa.propagate("shin2006", **args, k=10.0, check_kh=True, renormalize="none")  # memoised variants
    call = {**args, **bad}
    if err is None:
        aa.propagate("shin2006", **call)
        return
    for _ in range(2):
        with pytest.raises(err):
            aa.propagate("shin2006", **call)


def test_q0_checked_every_call():
    q = np.array([math.cos(0.3), 0.0, math.sin(0.3), 0.0])
    a = aa.propagate("shin2006", 1.0, 0.01, method="euler321", q0=q)
    b = aa.propagate("shin2006", 1.0, 0.01, method="euler321")
    assert not np.array_equal(a.native_state, b.native_state)
    vertical = np.array([math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0])
    for _ in range(2):
        with pytest.raises(SingularityError):
            aa.propagate("shin2006", 1.0, 0.01, method="euler321", q0=vertical)
    # dual_euler starting in the reversed set: a plan's set flag is not the default's
    d = aa.propagate("shin2006", 1.0, 0.01, method="dual_euler", q0=vertical)
    assert d.euler_set[0] == 1
    assert aa.propagate("shin2006", 1.0, 0.01, method="dual_euler").euler_set[0] == 0


def test_warnings_on_every_call():
    for _ in range(3):
        with pytest.warns(ConstraintStabilityWarning):
            aa.propagate("shin2006", 1.0, 0.01, integrator="ab2", k=50.0)
        with pytest.warns(IgnoredOptionWarning):
            aa.propagate("shin2006", 1.0, 0.01, integrator="buss1", k=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        aa.propagate("shin2006", 1.0, 0.01, integrator="ab2", k=10.0)


def test_work_limit_environment_read_for_large_runs(monkeypatch):
    """Runs above the always-allowed size are never memoised: the environment's limit applies to each call."""
    aa.propagate("shin2006", 2000.0, 0.01)  # 2e5 steps, default limit 1e7
    monkeypatch.setenv("ALLATTITUDE_MAX_STEPS", "150000")
    with pytest.raises(WorkLimitError):
        aa.propagate("shin2006", 2000.0, 0.01)


def test_callable_rates_sampled_on_every_call():
    state = {"w": 0.1}

    def rates(t):
        return (state["w"], 0.0, 0.0)

    a = aa.propagate(rates, 1.0, 0.01)
    state["w"] = 0.2
    b = aa.propagate(rates, 1.0, 0.01)
    assert not np.array_equal(a.native_state, b.native_state)


def test_plan_keys_tell_apart_what_the_checks_tell_apart():
    from allattitude.attitude.propagate import _plan_key, _value_key

    assert _value_key(0.0) != _value_key(-0.0)
    assert _value_key(1.0) != _value_key(1) != _value_key(True)
    assert _value_key((1.0, 0.0, 0.0)) != _value_key((1, 0, 0))
    assert _value_key([1.0, 0.0, 0.0]) is None and _value_key(np.float64(1.0)) is None
    assert _plan_key("shin2006", 1.0, 0.01, "quaternion", "rk4", None, {"velocity_body_mps": [1.0, 0.0, 0.0]}) is None
    assert _plan_key(_shin_py, 1.0, 0.01, "quaternion", "rk4", None, {}) is None
