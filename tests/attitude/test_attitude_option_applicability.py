"""Issue 13 item 8 (the library part): options that do not apply, options without effect, None inputs.

Before the fixes: an option of another rate profile or method was "unknown option" with the same
name listed as valid; ``startup`` with rk4 and ``k`` / ``renormalize`` / ``check_kh`` with the
geometric integrators were silently ignored; ``rates=None`` and ``quat_from_euler(None, ...)``
said "contains NaN".
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from allattitude import propagate, propagate_batch, rotation
from allattitude.errors import IgnoredOptionWarning, InputError, UnknownNameError

Q0 = np.array([[1.0, 0.0, 0.0, 0.0]])


@pytest.mark.parametrize("rates, key, owner", [
    ("shin2006", "cone_rate_rad_s", "'coning' profile"),
    ("coning", "omega_rad_s", "'shin2006' profile"),
    ((0.0, 0.0, 1.0), "amplitude_rad_s", "'shin2006' profile"),
])
def test_an_option_of_another_rate_profile_does_not_apply(rates, key, owner):
    for call in (lambda: propagate(rates, 1.0, 0.01, **{key: 1.0}),
                 lambda: propagate_batch(rates, 1.0, 0.01, Q0, **{key: 1.0})):
        with pytest.raises(UnknownNameError) as exc:
            call()
        msg = str(exc.value)
        assert f"option {key!r} does not apply to" in msg and owner in msg
        assert "unknown option" not in msg
        assert key not in msg.split("valid")[-1]  # not listed as valid here


def test_an_option_of_another_method_does_not_apply():
    with pytest.raises(UnknownNameError, match=r"'orthogonalize' does not apply to method 'quaternion' "
                                               r"\(it is an option of method 'dcm'\)"):
        propagate("shin2006", 1.0, 0.01, orthogonalize="polar")
    with pytest.raises(UnknownNameError, match="unknown option"):
        propagate("shin2006", 1.0, 0.01, bogus=1)


@pytest.mark.parametrize("integrator, opts, ignored", [
    ("rk4", {"startup": "euler"}, {"startup": "euler"}),
    ("rkmk4", {"k": 5.0}, {"k": 5.0}),
    ("buss2", {"renormalize": "every_step", "check_kh": False}, {"renormalize": "every_step", "check_kh": False}),
    ("magnus4", {"startup": "rk2", "k": 0.0}, {"startup": "rk2", "k": 0.0}),
])
def test_options_without_effect_warn_and_are_recorded(integrator, opts, ignored):
    with pytest.warns(IgnoredOptionWarning) as rec:
        tr = propagate("shin2006", 1.0, 0.01, integrator=integrator, **opts)
    assert len(rec) == len(ignored) and all(k in str(w.message) for k, w in zip(ignored, rec))
    assert tr.options["ignored"] == ignored
    with pytest.warns(IgnoredOptionWarning):
        b = propagate_batch("shin2006", 1.0, 0.01, Q0, integrator=integrator, **opts)
    assert b.options["ignored"] == ignored
    assert issubclass(IgnoredOptionWarning, UserWarning)


def test_options_that_take_effect_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", IgnoredOptionWarning)
        tr = propagate("shin2006", 1.0, 0.01, integrator="ab2", startup="euler", k=5.0)
        assert "ignored" not in tr.options and tr.options["startup"] == "euler"
        propagate("shin2006", 1.0, 0.01, integrator="rkmk4")


def test_none_is_named_not_called_nan():
    for call, name in ((lambda: propagate(None, 1.0, 0.01), "rates"),
                       (lambda: rotation.quat_from_euler(None, 0.0, 0.0), "yaw"),
                       (lambda: propagate([0.0, None, 1.0], 1.0, 0.01), "rates")):
        with pytest.raises(InputError) as exc:
            call()
        msg = str(exc.value)
        assert msg.startswith(name) and "None" in msg and "NaN" not in msg
    with pytest.raises(InputError, match=r"None at index \(1,\)"):
        propagate([0.0, None, 1.0], 1.0, 0.01)
    with pytest.raises(InputError, match="NaN"):  # a real NaN is still called one
        propagate([0.0, float("nan"), 1.0], 1.0, 0.01)
