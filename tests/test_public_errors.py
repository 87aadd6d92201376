"""Bad input at the public entry points raises a typed error that says what and where (issue 18 item 5).

Each case feeds one representative bad value to a public function and checks the error is an
:class:`~allattitude.errors.AllAttitudeError` of the expected class (so never a bare ValueError,
TypeError, KeyError or AttributeError from deep inside) and that its message names the argument
and what was wrong. The cases marked "was ..." raised that bare error before the change.
"""

from __future__ import annotations

import numpy as np
import pytest

from allattitude import errors as E
from allattitude import propagate, propagate_batch
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.maneuvers.library import get_maneuver

LOOP = get_maneuver("loop")
AC, INI = LOOP.aircraft(), LOOP.initial
CTL = ControlSchedule([0.0, 5.0], [0.1, 0.1], [1.0, 1.0], bank_rad=[0.0, 0.0])


def _sim(**kw):
    args = {"formulation": "euler", "aircraft": AC, "initial": INI, "controls": CTL, "duration_s": 1.0,
            "step_s": 0.05}
    args.update(kw)
    return simulate(**args)


def _batch(**kw):
    args = {"formulation": "euler", "aircraft": AC, "initials": [INI], "controls": CTL, "duration_s": 1.0,
            "step_s": 0.05}
    args.update(kw)
    return simulate_batch(**args)


def _layout_index():
    from allattitude.flight.eom import get_model

    return get_model("euler").state.index("nope")


def _reference(**kw):
    from allattitude.attitude.reference import reference_solution

    return reference_solution("shin2006", 1.0, 0.01, **kw)


def _load(problem):
    from allattitude.optimize import load_problem

    return load_problem(problem)


def _solve(**kw):
    from allattitude.optimize import solve

    return solve("min-time-climb", **kw)


def _order(order):
    from allattitude.integrate import get_tableau
    from allattitude.integrate.tableaus import rk_order_conditions

    return rk_order_conditions(get_tableau("rk4"), order)


def _mx_lookup(form):
    from allattitude.flight.model.tables import mx_lookup

    with mx_lookup(form):
        pass


CASES = [
    # (id, call, error class, regex the message must match)
    ("propagate rates name", lambda: propagate("nope", 1.0, 0.01), E.UnknownNameError, r"nope.*shin2006"),
    ("propagate q0 shape", lambda: propagate("shin2006", 1.0, 0.01, q0=[1, 0, 0]), E.ShapeError,
     r"q0: expected shape \(\.\.\., 4\), got \(3,\)"),
    ("propagate option", lambda: propagate("shin2006", 1.0, 0.01, foo=1), E.UnknownNameError, r"'foo'"),
    ("propagate_batch q0", lambda: propagate_batch("shin2006", 1.0, 0.01, np.ones((2, 3))), E.ShapeError, r"4"),
    ("reference_solution option (was TypeError)", lambda: _reference(foo=1), E.UnknownNameError,
     r"reference_solution: unexpected keyword.*'foo'"),
    ("wrap_angle text (was ValueError)", lambda: __import__("allattitude.rotation", fromlist=["x"]).wrap_angle("x"),
     E.InputError, r"wrap_angle: expected angles in rad.*str 'x'"),
    ("simulate formulation", lambda: _sim(formulation="nope"), E.UnknownNameError, r"formulation.*'nope'.*euler"),
    ("simulate aircraft (was AttributeError)", lambda: _sim(aircraft="F4"), E.InputError,
     r"aircraft: expected an aircraft .*forces\(\).*got str 'F4'"),
    ("simulate initial (was AttributeError)", lambda: _sim(initial={"h_m": 1.0}), E.InputError,
     r"initial: expected an InitialState, got dict"),
    ("simulate events (was TypeError)", lambda: _sim(events=3), E.InputError, r"events: expected an event name.*int 3"),
    ("simulate event name", lambda: _sim(events=("nope",)), E.UnknownNameError, r"events.*'nope'.*ground"),
    ("simulate integrator", lambda: _sim(integrator="nope"), E.UnknownNameError, r"integrator.*'nope'.*rk4"),
    ("simulate option", lambda: _sim(foo=1), E.InputError, r"foo"),
    ("simulate_batch mass (was ValueError)", lambda: _batch(mass_kg="x"), E.ShapeError, r"mass_kg: cannot be read"),
    ("simulate_batch initials", lambda: _batch(initials=["x"]), E.InputError, r"initials: expected InitialState"),
    ("FlightBatch.final name (was ValueError)", lambda: _batch().final("nope"), E.UnknownNameError,
     r"name: unknown state entry 'nope'; valid: .*h_m"),
    ("Layout.index (was KeyError)", _layout_index, E.UnknownNameError, r"'nope' is not in this layout; entries: .*h_m"),
    ("rk_order_conditions order (was ValueError)", lambda: _order(5), E.InputError, r"order: .* up to 4, got 5"),
    ("mx_lookup form (was ValueError)", lambda: _mx_lookup("nope"), E.UnknownNameError,
     r"MX table form 'nope'; valid: bspline, gather"),
    ("get_maneuver", lambda: get_maneuver("nope"), E.UnknownNameError, r"nope.*loop"),
    ("load_problem name", lambda: _load("nope"), E.UnknownNameError, r"'nope'.*min-time-climb"),
    ("load_problem type (was TypeError)", lambda: _load(3), E.InputError,
     r"problem: expected a registered name, a TOML file path or a Problem, got int 3"),
    ("solve method", lambda: _solve(method="nope"), E.UnknownNameError, r"method.*'nope'.*collocation"),
    ("solve formulation", lambda: _solve(formulation="nope"), E.UnknownNameError, r"'nope'.*quaternion"),
    ("solve nodes", lambda: _solve(nodes="x"), E.ConfigError, r"nodes must be an integer.*'x'"),
]


@pytest.mark.parametrize("call, error, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_raises_a_typed_error_saying_what_and_where(call, error, message):
    with pytest.raises(E.AllAttitudeError) as info:
        call()
    assert type(info.value) is error or isinstance(info.value, error), f"{type(info.value).__name__}: {info.value}"
    assert isinstance(info.value, ValueError)  # input errors stay catchable as ValueError
    assert info.match(message)
