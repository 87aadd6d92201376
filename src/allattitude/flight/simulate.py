"""Simulate point-mass flight paths with any formulation (fixed-step or adaptive, with events).

``simulate(formulation, aircraft, initial, controls, duration_s, step_s, ...)``
integrates one of the formulations of :mod:`allattitude.flight.eom` and
returns a :class:`FlightTrajectory`. Every run ends with a stated status and
reason:

* ``completed`` - the duration was reached;
* ``stopped``   - a physical/limit event ended the run: ground contact
  (h <= 0), load factor L/(m g) above ``limits.load_factor_max``, lift
  coefficient above ``limits.cl_max``, angle of attack above
  ``limits.alpha_max_rad``, speed below ``limits.speed_min_mps``, mass down to the
  aircraft's ``empty_mass_kg`` (0 if none);
* ``failed``    - the formulation could not continue: its singularity (e.g.
  ``euler`` at cos gamma -> 0), a non-finite state, a force-model error, or
  too many steps.

Events that do not end the run are recorded too: ``set_switch``
(two-system methods), ``vertical_crossing`` (the mu-controlled formulations'
bank flip mu -> mu +/- 180 deg of thesis section III.1.2 and Fig. 12).

Drivers
-------
Fixed step (``adaptive=False``): an explicit Runge-Kutta tableau of
:mod:`allattitude.integrate` (``integrator`` "rk4", "rk2", "heun", "euler") on the
grid ``s_k = s_0 + k step_s``; an event is located inside a step by Illinois root
finding on the length of one re-taken step, the event is applied there and the next
step re-joins the grid. The steps run in the compiled kernel
(:mod:`allattitude.flight._kernel`) wherever no Python-side rule acts
(``backend="compiled"``, the default; see :func:`simulate`); the code lives in
:mod:`allattitude.flight.sim` (trajectory, events, recorder, driver). Adaptive (``adaptive=True``): :func:`scipy.integrate.solve_ivp`
(``integrator`` "rk45" (also used for "rk4"), "dop853", "rk23", "radau",
"bdf", "lsoda"; ``rtol``/``atol`` options) with terminal events; output is
sampled from the dense output every ``step_s``.

For ``regularized`` the independent variable is tau (dt/dtau = cos gamma,
thesis eq. 2.19): ``step_s`` is the tau step of the fixed-step driver (samples
at the tau grid) and the output interval in physical time of the adaptive
driver; the run completes when t reaches ``duration_s``.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .._validate import DEFAULT_MAX_STEPS, check_work, choose, finite_float, positive_float
from ..errors import AllAttitudeError, InputError, StepSizeError
from ..constants import G0_MPS2
from .eom import Env, Formulation, get_formulation, list_formulations
from .eom.wind import check_wind_for, checked_wind
from .sim.driver import ADAPTIVE_INTEGRATORS, FIXED_INTEGRATORS, Driver
from .sim.events import COMMON_EVENTS, mass_floor_kg
from .sim.recorder import heading_rate_times_sin_gamma
from .sim.trajectory import CSV_COLUMNS, Event, FlightTrajectory

__all__ = ["simulate", "simulate_batch", "FlightBatch", "FlightTrajectory", "Event", "list_formulations",
           "COMMON_EVENTS", "BACKENDS", "FIXED_INTEGRATORS", "ADAPTIVE_INTEGRATORS", "CSV_COLUMNS",
           "bank_history_to_roll_rate", "roll_rate_history_to_bank", "heading_rate_times_sin_gamma",
           "mass_floor_kg"]

BACKENDS = ("compiled", "python")
#: Longest run (nominal steps, duration_s / step_s) accepted without an explicit ``max_steps`` (or the
#: environment variable ``ALLATTITUDE_MAX_STEPS``): the samples of 10^7 steps take about 1.4 GB.
MAX_NOMINAL_STEPS = DEFAULT_MAX_STEPS
#: Memory of one recorded sample (21 columns of float64, with the wind's four), for the output-memory limit.
SAMPLE_BYTES = 21 * 8


def _check_aircraft_and_initial(aircraft: Any, initial: Any) -> None:
    """InputError unless ``aircraft`` has ``forces()`` and ``mass_kg`` and ``initial`` is an InitialState.

    The aircraft is duck-typed (any object with the :class:`~allattitude.flight.aircraft.Aircraft`
    interface flies); without the check a wrong object fails later with an AttributeError.
    """
    from .state import InitialState

    if not (callable(getattr(aircraft, "forces", None)) and hasattr(aircraft, "mass_kg")):
        raise InputError(f"aircraft: expected an aircraft (an object with forces() and mass_kg, e.g. "
                         f"allattitude.flight.aircraft.F4()), got {type(aircraft).__name__} {aircraft!r:.40}")
    if not isinstance(initial, InitialState):
        raise InputError(f"initial: expected an InitialState, got {type(initial).__name__} {initial!r:.40}")


def _check_controls(form: Formulation, controls: Any) -> None:
    for name in ("lift_coefficient", "throttle"):
        if not callable(getattr(controls, name, None)):
            raise InputError(f"controls: missing callable {name}(t)")
    if form.control == "roll_rate":
        if not getattr(controls, "has_roll_rate", callable(getattr(controls, "roll_rate_rps", None))):
            raise InputError(f"controls: formulation {form.name!r} needs a roll-rate history "
                             "(controls.roll_rate_rps); convert a bank history with "
                             "allattitude.flight.conversions.bank_to_roll_rate")
    else:
        if not getattr(controls, "has_bank", callable(getattr(controls, "bank_rad", None))):
            raise InputError(f"controls: formulation {form.name!r} needs a bank-angle history "
                             "(controls.bank_rad); convert a roll-rate history with "
                             "allattitude.flight.conversions.roll_rate_to_bank")


def simulate(formulation: str, aircraft: Any, initial: Any, controls: Any, duration_s: float, step_s: float, *,
             integrator: str = "rk4", adaptive: bool = False, normalize: bool = True,
             events: Sequence[str] = COMMON_EVENTS, t0_s: float = 0.0, rtol: float = 1e-9, atol: float = 1e-9,
             max_steps: int | None = None, gravity_mps2: float = G0_MPS2, thrust_sideslip_rad: float = 0.0,
             backend: str = "compiled", thrust_factor: float = 1.0, wind: Any = None, turbulence: Any = None,
             turbulence_passes: int = 3, turbulence_row: int = 0, turbulence_start_m: float = 0.0,
             **options: Any) -> FlightTrajectory:
    """Fly ``controls`` from ``initial`` with one formulation.

    Parameters
    ----------
    formulation : str
        One of :func:`list_formulations`.
    aircraft : Aircraft
        Anything with ``forces(h_m, speed_mps, lift_coefficient, throttle)``
        (FLIGHT_API.md); ``mass_kg`` and ``limits`` are used when present.
    initial : InitialState
        x_m, y_m, h_m, speed_mps, heading_rad, flight_path_rad, bank_rad,
        mass_kg (None -> aircraft.mass_kg). Bank-controlled formulations take
        their bank from the schedule; ``initial.bank_rad`` sets the initial
        attitude of the roll-rate formulation.
    controls : ControlSchedule
        ``lift_coefficient(t)``, ``throttle(t)`` and ``bank_rad(t)`` (bank
        formulations; this is the continuous dummy control mu* of thesis
        Fig. 12) or ``roll_rate_rps(t)`` (quaternion).
    duration_s, step_s : float
        Run length [s] and step (output interval in adaptive mode; tau step
        for ``regularized``). Time-based runs end exactly at ``duration_s``:
        when it is not a multiple of ``step_s`` the last step is shortened, and
        a ``step_s`` longer than ``duration_s`` becomes a single step.
    integrator : str
        Fixed: "rk4", "euler", "rk2" (midpoint), "heun" -- the explicit tableaux of
        :mod:`allattitude.integrate`. Adaptive: see module docstring.
    adaptive : bool
        Use scipy's ``solve_ivp`` with error control.
    normalize : bool
        Quaternion normalization between steps (quaternion formulation only).
    events : sequence of str
        Enabled common events, subset of :data:`COMMON_EVENTS`. The
        formulation's own events (singularity, switching, crossing) are always on.
    rtol, atol : float
        Adaptive tolerances.
    max_steps : int, optional
        Step budget (default 20 x duration/step + 20 000; a run that uses it up fails). Runs
        of more than :data:`MAX_NOMINAL_STEPS` (10^7) nominal steps are refused before they start
        (:class:`~allattitude.errors.WorkLimitError`, saying how many) unless it is given or the
        environment variable ``ALLATTITUDE_MAX_STEPS`` raises the limit; so are runs whose samples
        would need more than 4 GB (``ALLATTITUDE_MAX_OUTPUT_BYTES``). See
        :func:`allattitude._validate.check_work`.
    thrust_factor : float
        Multiplies thrust and fuel flow of the scheduled throttle (> 0; default 1). The
        recorded ``throttle`` is the scheduled one.
    backend : {"compiled", "python"}
        Fixed-step runs: ``"compiled"`` (default) takes the steps in which no Python-side rule
        acts in compiled code and locates events there (:mod:`allattitude.flight._kernel`;
        every formulation, with a library aircraft, a ControlSchedule and no Python
        ``phi_schedule``), the rest in Python; ``"python"`` takes every
        step in Python (the reference path). Results agree to rounding.
        ``settings["backend"]`` says which ran.
    The run stops (``mass`` event) where the mass falls to the aircraft's ``empty_mass_kg``
    (0 if it defines none): a negative mass is never integrated.
    wind : WindModel, optional
        The air's motion (:mod:`allattitude.air`: uniform, shear, table, gust), on every path
        (compiled, Python, adaptive). The state stays air-relative (speed, heading, flight path,
        bank and quaternion are airspeed-based); positions are over the ground; the trajectory's
        extras gain ``wind_n_mps``, ``wind_e_mps``, ``wind_up_mps`` and ``ground_speed_mps``.
        None or ``NoWind()``: still air, bit for bit the equations without wind.
    turbulence : DrydenTurbulence, optional
        Dryden turbulence added to ``wind`` (:mod:`allattitude.flight.turbulence`, docs/air.md): the
        seeded frozen field sampled along the path (u along the horizontal air velocity, v to its
        right, w down; parameters at the start altitude). The wind columns include it;
        ``settings["turbulence"]`` records the model, the seed and ``path_change_mps`` (the sampling
        approximation's size). None: no turbulence, the run as before bit for bit.
    turbulence_passes : int
        Flights in turbulence after the reference flight in the base wind, each sampling the field
        along the previous one's path (>= 1; default 3: in a 20 s, 30 deg banked turn in moderate
        turbulence the series moves by 2.3, 0.13, 0.004 m/s after 1, 2, 3 passes).
    turbulence_row : int
        The field's stream (a batch row's; independent streams per row, same row same series).
    turbulence_start_m : float
        Distance already flown through the field at ``t0_s`` [m] (a flight continued in pieces).
    **options
        Formulation options (e.g. ``singular_cos_tol``, ``vertical_handling``,
        ``switch_to_set2_deg``); unknown names raise InputError.

    Returns
    -------
    FlightTrajectory
    """
    if turbulence is not None or turbulence_passes != 3:
        from .turbulence import checked_turbulence

        turbulence, turbulence_passes = checked_turbulence(turbulence, turbulence_passes)
    if turbulence is not None:
        kw = dict(integrator=integrator, adaptive=adaptive, normalize=normalize, events=events, t0_s=t0_s,
                  rtol=rtol, atol=atol, max_steps=max_steps, gravity_mps2=gravity_mps2,
                  thrust_sideslip_rad=thrust_sideslip_rad, backend=backend, thrust_factor=thrust_factor, **options)
        return _in_turbulence(formulation, aircraft, initial, controls, duration_s, step_s, wind, turbulence,
                              turbulence_passes, turbulence_row, turbulence_start_m, kw)
    choose("formulation", formulation, list_formulations(), "formulation")
    duration_s = positive_float(duration_s, "duration_s", StepSizeError)
    step_s = positive_float(step_s, "step_s", StepSizeError)
    t0_s = finite_float(t0_s, "t0_s")
    gravity_mps2 = finite_float(gravity_mps2, "gravity_mps2")
    if gravity_mps2 < 0.0:
        raise InputError(f"gravity_mps2: must be >= 0 (the weight points down, +z), got {gravity_mps2}")
    thrust_sideslip_rad = finite_float(thrust_sideslip_rad, "thrust_sideslip_rad")
    thrust_factor = positive_float(thrust_factor, "thrust_factor")
    if adaptive:
        rtol = positive_float(rtol, "rtol")
        atol = positive_float(atol, "atol")
    if max_steps is not None:
        m_steps = finite_float(max_steps, "max_steps")
        if m_steps < 1 or m_steps != int(m_steps):
            raise InputError(f"max_steps: must be a positive integer, got {max_steps!r}")
        max_steps = int(m_steps)
    n_nominal = duration_s / step_s  # inf when it overflows: refused below, never int(inf)
    n_run = n_nominal if max_steps is None else min(n_nominal, max_steps)  # an explicit budget is a promise
    check_work("simulate", n_run, (n_run + 2) * SAMPLE_BYTES, max_steps=max_steps,
               count=("duration_s / step_s", duration_s, step_s))
    if step_s > duration_s and formulation != "regularized":
        step_s = duration_s
    if isinstance(events, str):  # one name, not a sequence of one-letter names
        events = (events,)
    if not isinstance(events, (list, tuple, set, frozenset)):
        raise InputError(f"events: expected an event name or a sequence of names, got {type(events).__name__} "
                         f"{events!r:.40}")
    for e in events:
        choose("events", e, COMMON_EVENTS, "event")
    choose("backend", backend, BACKENDS, "backend")
    if formulation == "quaternion":
        options.setdefault("normalize", normalize)
    form = get_formulation(formulation, **options)
    form.adaptive = bool(adaptive)
    _check_controls(form, controls)
    if adaptive:
        choose("integrator", integrator, ADAPTIVE_INTEGRATORS, "adaptive integrator")
    else:
        choose("integrator", integrator, FIXED_INTEGRATORS, "fixed-step integrator")
    _check_aircraft_and_initial(aircraft, initial)
    wind = checked_wind(wind)
    phi_schedule = options.get("phi_schedule")
    env = Env(aircraft=aircraft, controls=controls, g=float(gravity_mps2),
              thrust_sideslip_rad=float(thrust_sideslip_rad), phi_schedule=phi_schedule,
              thrust_factor=float(thrust_factor), wind=wind)
    mass = getattr(initial, "mass_kg", None)
    if mass is None:
        mass = getattr(aircraft, "mass_kg")
    mass = positive_float(mass, "initial.mass_kg")
    y0, mode0 = form.initial(initial, mass, env, float(t0_s))
    check_wind_for(form.name, wind, float(getattr(form, "chi0", 0.0)))
    h0, v0 = form.speed_altitude(y0, mode0)
    try:  # a start outside the force model (e.g. above the atmosphere) is bad input, not a limit event
        env.forces(float(t0_s), h0, v0)
    except AllAttitudeError as exc:
        raise type(exc)(f"initial state: {exc}") from None
    settings = {"formulation": formulation, "integrator": integrator, "adaptive": bool(adaptive),
                "step_s": step_s, "duration_s": duration_s, **{k: v for k, v in form.options.items()
                                                               if not callable(v)}}
    if adaptive:
        settings.update(rtol=rtol, atol=atol)
    if wind is not None:
        settings["wind"] = wind.name
    driver = Driver(form, env, list(events), duration_s, step_s, float(t0_s), integrator, adaptive,
                     rtol, atol, max_steps)
    if backend == "compiled" and not adaptive:
        from ._fast import FastForward

        driver.fast = FastForward.build(driver)
    settings["backend"] = "compiled" if driver.fast is not None else "python"
    return driver.run(y0, mode0, settings)


def _in_turbulence(formulation: str, aircraft: Any, initial: Any, controls: Any, duration_s: Any, step_s: Any,
                   wind: Any, turbulence: Any, passes: int, row: Any, start_m: Any, kw: dict[str, Any]
                   ) -> FlightTrajectory:
    """:func:`simulate` in turbulence: the reference flight in the base wind, then ``passes`` flights in
    the field sampled along the previous path (:mod:`allattitude.flight.turbulence`)."""
    from .turbulence import path_of, series_wind, turbulence_settings

    start_m = finite_float(start_m, "turbulence_start_m")
    if start_m < 0.0:
        raise InputError(f"turbulence_start_m: must be >= 0, got {start_m:g}")
    if isinstance(row, bool) or not isinstance(row, (int, np.integer)) or row < 0:
        raise InputError(f"turbulence_row: must be an integer >= 0, got {row!r}")
    base = checked_wind(wind)
    traj = simulate(formulation, aircraft, initial, controls, duration_s, step_s, wind=base, **kw)
    t0, t_end, step = float(kw["t0_s"]), float(kw["t0_s"]) + float(duration_s), float(traj.settings["step_s"])
    h0 = float(initial.h_m)
    series = None
    for _ in range(passes):
        path = path_of(traj.t_s, traj.speed_mps, traj.heading_rad, t_end)
        series = series_wind(turbulence, base, path, h0, t0, t_end, step, int(row), start_m)
        traj = simulate(formulation, aircraft, initial, controls, duration_s, step_s, wind=series, **kw)
    assert series is not None
    resampled = series_wind(turbulence, base, path_of(traj.t_s, traj.speed_mps, traj.heading_rad, t_end), h0,
                            t0, t_end, step, int(row), start_m)
    w_flown = np.array(series.evaluate(traj.x_m, traj.y_m, traj.h_m, traj.t_s)[0])
    w_path = np.array(resampled.evaluate(traj.x_m, traj.y_m, traj.h_m, traj.t_s)[0])
    change = float(np.max(np.abs(w_path - w_flown))) if w_flown.size else 0.0
    if base is None:
        traj.settings.pop("wind", None)
    else:
        traj.settings["wind"] = base.name
    traj.settings["turbulence"] = turbulence_settings(turbulence, h0, int(row), passes, change)
    return traj


# ------------------------------------------------------------------------------------------------
# FLIGHT_API.md names for the mu <-> p_w conversions (implemented in flight/conversions.py)
# ------------------------------------------------------------------------------------------------

def bank_history_to_roll_rate(traj: FlightTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, p_w) along a trajectory: the exact implied roll rate recorded by simulate().

    For a bank-controlled run this is ``mu*' - chi' sin(gamma)`` from the force balance; for a
    roll-rate run it is the flown p_w. See :mod:`allattitude.flight.conversions`.
    """
    key = "implied_roll_rate_rps" if "implied_roll_rate_rps" in traj.extras else "roll_rate_rps"
    return np.asarray(traj.t_s, dtype=float), np.asarray(traj.extras[key], dtype=float)


def roll_rate_history_to_bank(traj: FlightTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, mu*) along a trajectory: the continuous dummy bank (true bank unwrapped by half turns)."""
    from .conversions import unwrap_half_turns

    mu = unwrap_half_turns(traj.bank_rad)
    return np.asarray(traj.t_s, dtype=float), mu - (mu[0] - float(traj.bank_rad[0]))
from .batch import FlightBatch, simulate_batch  # noqa: E402  (lives beside simulate)
