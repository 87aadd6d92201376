"""The compiled fixed-step driver equals the Python one on every library maneuver (to rounding)."""

import numpy as np
import pytest

from allattitude.errors import InputError, UnknownNameError
from allattitude.flight.aircraft import F4
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.flight.state import InitialState
from allattitude.maneuvers.library import get_maneuver, list_maneuvers
from allattitude.maneuvers.matrix import controls_for

KERNEL_FORMS = ("quaternion", "euler", "vertical_plane", "regularized", "inertial", "two_system_rpy", "two_system",
                "two_system_phi")


def _both(formulation, aircraft, initial, controls, duration, step, **kw):
    py = simulate(formulation, aircraft, initial, controls, duration, step, backend="python", **kw)
    cc = simulate(formulation, aircraft, initial, controls, duration, step, **kw)
    return py, cc


def assert_same_run(py, cc, rtol=1e-12):
    assert py.settings["backend"] == "python"
    assert cc.settings["backend"] == "compiled"
    assert (cc.status, cc.reason) == (py.status, py.reason)
    assert [(e.kind, e.detail) for e in cc.events] == [(e.kind, e.detail) for e in py.events]
    assert len(cc) == len(py)
    np.testing.assert_allclose(cc.t_s, py.t_s, rtol=1e-15, atol=1e-12)
    scale = lambda a: 1.0 + np.max(np.abs(a), initial=0.0)  # relative to the size over the run  # noqa: E731
    for name in ("x_m", "y_m", "h_m", "speed_mps", "mass_kg"):
        a, b = getattr(py, name), getattr(cc, name)
        assert np.max(np.abs(a - b) / scale(a)) < rtol, name
    assert np.max(np.abs(np.abs(np.einsum("ij,ij->i", py.quat, cc.quat)) - 1.0)) < 1e-12
    # angles: compare away from the vertical (heading and bank are not defined there)
    ok = np.abs(np.cos(py.flight_path_rad)) > 1e-6
    for name in ("heading_rad", "flight_path_rad", "bank_rad"):
        d = np.angle(np.exp(1j * (getattr(py, name)[ok] - getattr(cc, name)[ok])))
        assert np.max(np.abs(d), initial=0.0) < 1e-9, name
    for k, a in py.extras.items():
        b = cc.extras[k]
        fin = np.isfinite(a) & ok
        np.testing.assert_array_equal(np.isfinite(a) & ok, np.isfinite(b) & ok, err_msg=k)
        assert np.max(np.abs(a[fin] - b[fin]) / scale(a[fin]), initial=0.0) < 1e-9, k
    np.testing.assert_allclose(cc.states, py.states, rtol=1e-9, atol=1e-9)
    if py.epsilon is not None:
        assert np.max(np.abs(cc.epsilon - py.epsilon)) < 1e-14


CASES = [(m, f) for m in list_maneuvers() for f in KERNEL_FORMS]


@pytest.mark.parametrize("maneuver,formulation", CASES)
def test_compiled_equals_python_on_every_library_maneuver(maneuver, formulation):
    m = get_maneuver(maneuver)
    controls = controls_for(m, formulation)
    try:
        py, cc = _both(formulation, m.aircraft(), m.initial, controls, m.duration_s, m.step_s)
    except Exception as exc:  # a refused start is refused by both backends alike
        with pytest.raises(type(exc)):
            simulate(formulation, m.aircraft(), m.initial, controls, m.duration_s, m.step_s)
        return
    assert_same_run(py, cc)


@pytest.mark.parametrize("integrator", ["euler", "rk2", "heun", "rk4"])
def test_every_tableau_runs_compiled(integrator):
    m = get_maneuver("loop")
    py, cc = _both("quaternion", m.aircraft(), m.initial, m.controls, 12.0, 0.02, integrator=integrator)
    assert_same_run(py, cc, rtol=1e-11)


def test_located_ground_contact_is_the_same():
    f4 = F4()
    init = InitialState(h_m=800.0, speed_mps=200.0, flight_path_rad=-0.5)
    sched = ControlSchedule([0.0, 30.0], [0.05, 0.05], [0.5, 0.5], roll_rate_rps=[0.0, 0.0])
    py, cc = _both("quaternion", f4, init, sched, 30.0, 0.05)
    assert py.status == "stopped" and "ground" in py.reason
    assert_same_run(py, cc)
    assert abs(cc.h_m[-1]) < 1e-6


def test_cubic_controls_and_limit_events_are_the_same():
    f4 = F4()
    init = InitialState(h_m=3000.0, speed_mps=230.0)
    sched = ControlSchedule([0.0, 2.0, 4.0, 6.0], [0.2, 0.6, 1.0, 1.3], [1.0, 0.9, 1.0, 1.0],
                            bank_rad=[0.0, 0.4, 0.9, 0.3], interpolation="cubic")
    py, cc = _both("euler", f4, init, sched, 6.0, 0.01)
    assert py.status == "stopped"  # a limit (load factor or CL) ends the pull
    assert_same_run(py, cc)


def test_raise_mode_beyond_the_table_fails_the_same_way():
    strict = F4(beyond_table="raise")
    init = InitialState(h_m=21000.0, speed_mps=300.0, flight_path_rad=0.6)
    sched = ControlSchedule([0.0, 20.0], [0.1, 0.1], [1.0, 1.0], roll_rate_rps=[0.0, 0.0])
    py, cc = _both("quaternion", strict, init, sched, 20.0, 0.02)
    assert py.status == "failed"
    assert_same_run(py, cc)


def test_backend_choice_and_fallback():
    m = get_maneuver("loop")
    with pytest.raises(UnknownNameError, match="backend"):
        simulate("quaternion", m.aircraft(), m.initial, m.controls, 1.0, 0.02, backend="gpu")
    # a Python phi(t) schedule (two_system_phi) and a duck-typed aircraft run in the Python loop (and say so)
    two = simulate("two_system_phi", m.aircraft(), m.initial, controls_for(m, "two_system_phi"), 1.0, 0.02,
                   phi_schedule=lambda t: 0.0)
    assert two.settings["backend"] == "python"
    from flight_standin import StandInAircraft

    duck = simulate("quaternion", StandInAircraft(), m.initial, m.controls, 1.0, 0.02)
    assert duck.settings["backend"] == "python"
    # adaptive runs are SciPy's
    ad = simulate("quaternion", m.aircraft(), m.initial, m.controls, 1.0, 0.02, adaptive=True)
    assert ad.settings["backend"] == "python"


def test_mass_running_out_is_a_located_stop_not_a_negative_mass():
    from allattitude.flight.aircraft import ConstantCoefficientAircraft

    # Isp 1e-3 s: the fuel flow (T / (Isp g0)) eats the whole mass within a few seconds
    ac = ConstantCoefficientAircraft(mass_kg=9000.0, wing_area_m2=25.0, cl_alpha_per_rad=4.5, cd0=0.02,
                                     k_induced=0.09, thrust_max_n=40000.0, isp_s=1e-3)
    init = InitialState(h_m=20000.0, speed_mps=250.0)
    sched = ControlSchedule([0.0, 40.0], [0.0, 0.0], [1.0, 1.0], roll_rate_rps=[0.0, 0.0])
    py, cc = _both("quaternion", ac, init, sched, 40.0, 0.01, events=("mass",))
    assert py.status == "stopped" and "mass fell to zero" in py.reason
    assert_same_run(py, cc)
    assert abs(cc.mass_kg[-1]) < 1e-6 * 9000.0 and np.all(cc.mass_kg >= -1e-6)
    ac.empty_mass_kg = 6000.0
    py, cc = _both("euler", ac, init, ControlSchedule([0.0, 40.0], [0.0, 0.0], [1.0, 1.0], bank_rad=[0.0, 0.0]),
                   40.0, 0.01)
    assert "6000 kg" in py.reason
    assert_same_run(py, cc)
    assert cc.mass_kg[-1] == pytest.approx(6000.0, abs=1e-6)
    b = simulate_batch("quaternion", ac, [init, init], sched, 40.0, 0.01, events=("mass",))
    assert list(b.reason) == ["mass", "mass"]
    np.testing.assert_allclose(b.final("mass_kg"), 6000.0, atol=1e-6)


def test_runaway_step_counts_are_refused_before_starting():
    from allattitude.errors import StepSizeError

    m = get_maneuver("loop")
    with pytest.raises(StepSizeError, match="default limit"):
        simulate("quaternion", m.aircraft(), m.initial, m.controls, 35.0, 1e-300)
    with pytest.raises(StepSizeError, match="default limit"):
        simulate("quaternion", m.aircraft(), m.initial, m.controls, 1e308, 0.02)
    with pytest.raises(InputError, match="GB"):
        simulate_batch("quaternion", m.aircraft(), [m.initial] * 1000, m.controls, 3000.0, 0.001, keep="all")
    # an explicit budget is a promise: the run goes, and stops when the budget is used up
    tr = simulate("quaternion", m.aircraft(), m.initial, m.controls, 35.0, 1e-6, max_steps=100)
    assert tr.status == "failed" and "100 steps" in tr.reason


def test_thrust_factor_scales_thrust_and_fuel_flow():
    """Over one very short step the fuel used (T / (Isp g0) dt) scales with the factor, on both backends."""
    f4 = F4()
    init = InitialState(h_m=5000.0, speed_mps=220.0)
    sched = ControlSchedule([0.0, 1.0], [0.2, 0.2], [0.8, 0.8], roll_rate_rps=[0.0, 0.0])
    used = {}
    for backend in ("python", "compiled"):
        for tf in (1.0, 0.5, 1.7):
            # a 10-us step: thrust hardly changes within it (V and with it Mach move by ~1e-5 m/s)
            tr = simulate("quaternion", f4, init, sched, 1e-5, 1e-5, thrust_factor=tf, backend=backend)
            used[backend, tf] = tr.mass_kg[0] - tr.mass_kg[-1]
        for tf in (0.5, 1.7):
            assert used[backend, tf] / used[backend, 1.0] == pytest.approx(tf, rel=1e-6)
    fr = f4.forces(5000.0, 220.0, 0.2, 0.8)
    assert used["compiled", 1.0] == pytest.approx(fr.fuel_flow_kgps * 1e-5, rel=1e-6)
