"""Scenario files (TOML): aircraft, initial state, control nodes and run settings, strictly checked.

Schema
------
Top level (keys other than these are errors)::

    title = "..."            # optional string
    description = "..."      # optional string
    aircraft = "f4"          # a built-in aircraft by name ...
    [aircraft]               # ... or a user aircraft table (see below)
    [initial]                # required
    [controls]               # required
    [run]                    # required
    [wind]                   # optional: the air's motion (docs/air.md; default still air)
    [turbulence]             # optional: Dryden turbulence (docs/air.md; default none)

``[aircraft]`` -- one of three forms:

* built-in with options: ``builtin = "f4"`` and optionally ``beyond_table = "clamp" | "raise"``,
  ``thrust_incidence_deg``;
* constant coefficients: ``mass_kg``, ``wing_area_m2``, ``cl_alpha_per_rad``, ``cd0``,
  ``k_induced`` (CD = cd0 + k_induced CL^2), ``thrust_max_n`` (all required numbers);
* tables against Mach: ``mach = [...]`` (strictly increasing, >= 0, >= 2 nodes) and then
  ``cl_alpha_per_rad``, ``cd0``, ``k_induced`` are arrays of the same length; ``thrust_max_n``
  is a number or an array of that length; optional ``beyond_table``.

Optional for user aircraft: ``name`` (string), ``thrust_incidence_deg`` (default 0; thrust angle
of attack = alpha + this), ``isp_s`` (> 0; omitted = constant mass), ``alpha_max_deg``,
``cl_max``, ``load_factor_max``, ``speed_min_mps`` (limits; defaults as
:class:`~allattitude.flight.aircraft.ConstantCoefficientAircraft`).

``[initial]`` -- required ``h_m``, ``speed_mps`` (> 0), ``heading_deg``, ``flight_path_deg``
(|.| <= 90); optional ``x_m`` (0), ``y_m`` (0) (each within +-1e7 m: a flat earth), ``bank_deg`` (0), ``mass_kg`` (> 0; default:
the aircraft's).

``[controls]`` -- required ``t_s`` (strictly increasing), ``lift_coefficient``, ``throttle``
(each in [0, 1]) and exactly one of ``bank_deg`` (mu, for bank-controlled formulations) or
``roll_rate_dps`` (p_w, quaternion formulation); all arrays of the same length >= 1.
Optional ``interpolation = "linear" | "cubic"`` (default linear).

``[run]`` -- required ``formulation`` (string), ``duration_s`` (> 0), ``step_s``
(0 < step_s <= duration_s); optional ``integrator`` (string, default "rk4"), ``adaptive``
(bool, false), ``normalize`` (bool, true), ``rtol``, ``atol`` (> 0, for adaptive runs).
``integrator`` must be one of the driver's fixed-step integrators ("rk4", "euler"), or of its
adaptive ones when ``adaptive = true``; the formulation must fly the roll control the
``[controls]`` table gives (``roll_rate_dps``: quaternion; ``bank_deg``: all others).

``[wind]`` -- optional, read by :func:`allattitude.air.config.wind_from_table` (``model`` = "none" |
"uniform" | "power" | "log" | "table" | "gust" and that model's keys, docs/air.md); a gust's
``airspeed_mps`` defaults to ``initial.speed_mps``.

``[turbulence]`` -- optional, read by :func:`allattitude.air.config.turbulence_from_table`
(``model = "dryden"``, ``intensity`` = "light" | "moderate" | "severe" or ``sigma_mps`` + ``scale_m``,
``seed``); flown by ``simulate(..., turbulence=)`` on top of the ``[wind]``.

Numbers may be written as TOML integers or floats; booleans are never numbers; NaN and
infinities are rejected (the strict reader is :mod:`allattitude.tomlio`; its
``read_text_file`` and ``toml_type_name`` are importable from here as before).  Every error
is a :class:`~allattitude.errors.ConfigError` whose message starts with the file and names the dotted key, e.g.
``scenario.toml: initial.speed_mps: must be > 0, got -5.0``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..errors import AllAttitudeError, ConfigError
from ..tomlio import TomlTable, loads, read_text_file, toml_type_name
from .aircraft import (
    BEYOND_TABLE,
    Aircraft,
    AircraftLimits,
    ConstantCoefficientAircraft,
    TableAircraft,
    default_limits,
    get_aircraft,
    list_aircraft,
    stall_speed,
)
from .atmosphere import H_MAX_M, H_MIN_M
from .controls import INTERPOLATIONS, ControlSchedule
from .state import InitialState

__all__ = ["Scenario", "RunConfig", "load_scenario", "load_scenario_text", "scenario_from_mapping", "POSITION_MAX_M",
           "aircraft_from_mapping", "initial_from_mapping", "check_controls_for_formulation",
           "formulation_control_kind"]

#: Largest |initial.x_m|, |initial.y_m| accepted [m]: 10 000 km, a quarter of the earth's circumference.
POSITION_MAX_M = 1.0e7


@dataclass(frozen=True)
class RunConfig:
    """Run settings of a scenario (see the module docstring)."""

    formulation: str
    duration_s: float
    step_s: float
    integrator: str = "rk4"
    adaptive: bool = False
    normalize: bool = True
    rtol: float | None = None
    atol: float | None = None


@dataclass(frozen=True)
class Scenario:
    """A loaded scenario.

    Attributes
    ----------
    aircraft : Aircraft
    initial : InitialState
    controls : ControlSchedule
    run : RunConfig
    source : str
        The file (or label) it was read from.
    title, description : str
    wind : WindModel or None
        The ``[wind]`` table's model (None: still air).
    turbulence : DrydenTurbulence or None
        The ``[turbulence]`` table's model (None: none).
    """

    aircraft: Aircraft
    initial: InitialState
    controls: ControlSchedule
    run: RunConfig
    source: str = "<string>"
    title: str = ""
    description: str = ""
    raw: dict = field(default_factory=dict, repr=False)
    wind: Any = None
    turbulence: Any = None

    def simulate_kwargs(self) -> dict[str, Any]:
        """Keyword arguments for ``allattitude.flight.simulate.simulate``.

        ``simulate(**scenario.simulate_kwargs())``; rtol/atol are passed only when given.
        """
        kw: dict[str, Any] = dict(
            formulation=self.run.formulation, aircraft=self.aircraft, initial=self.initial,
            controls=self.controls, duration_s=self.run.duration_s, step_s=self.run.step_s,
            integrator=self.run.integrator, adaptive=self.run.adaptive, normalize=self.run.normalize,
        )
        if self.run.rtol is not None:
            kw["rtol"] = self.run.rtol
        if self.run.atol is not None:
            kw["atol"] = self.run.atol
        if self.wind is not None:
            kw["wind"] = self.wind
        if self.turbulence is not None:
            kw["turbulence"] = self.turbulence
        return kw


# --------------------------------------------------------------------------------------
# Sections
# --------------------------------------------------------------------------------------

_USER_AIRCRAFT_KEYS = ("name", "mass_kg", "wing_area_m2", "cl_alpha_per_rad", "cd0", "k_induced", "thrust_max_n",
                       "thrust_incidence_deg", "isp_s", "mach", "beyond_table", "alpha_max_deg", "cl_max",
                       "load_factor_max", "speed_min_mps")


def _aircraft_from_table(d: Any, source: str, prefix: str = "aircraft") -> Aircraft:
    t = TomlTable(d, prefix, source)
    if t.has("builtin"):
        name = t.string("builtin", choices=list_aircraft())
        beyond = t.string("beyond_table", required=False, default="clamp", choices=BEYOND_TABLE)
        eps0 = t.number("thrust_incidence_deg", required=False, default=0.0, abs_le=90.0)
        t.finish()
        return get_aircraft(name, beyond_table=beyond, thrust_incidence_rad=math.radians(eps0))
    name = t.string("name", required=False, default="user")
    mass = t.number("mass_kg", gt=0.0)
    area = t.number("wing_area_m2", gt=0.0)
    eps0 = math.radians(t.number("thrust_incidence_deg", required=False, default=0.0, abs_le=90.0))
    isp = t.number("isp_s", required=False, default=None, gt=0.0)
    tabulated = t.has("mach")
    if tabulated:
        mach = t.array("mach", ge=0.0, min_length=2, increasing=True)
        n = len(mach)
        cla: Any = t.array("cl_alpha_per_rad", gt=0.0, length=n)  # per Mach here, one number below
        cd0: Any = t.array("cd0", ge=0.0, length=n)
        k: Any = t.array("k_induced", ge=0.0, length=n)
        if isinstance(t.data.get("thrust_max_n"), list):
            thrust: Any = t.array("thrust_max_n", ge=0.0, length=n)
        else:
            thrust = t.number("thrust_max_n", ge=0.0)
        beyond = t.string("beyond_table", required=False, default="clamp", choices=BEYOND_TABLE)
        cla_for_limits = float(np.min(cla))
    else:
        cla = t.number("cl_alpha_per_rad", gt=0.0)
        cd0 = t.number("cd0", ge=0.0)
        k = t.number("k_induced", ge=0.0)
        thrust = t.number("thrust_max_n", ge=0.0)
        cla_for_limits = cla
    limits = _limits(t, mass, area, cla_for_limits)
    t.finish()
    try:
        if tabulated:
            return TableAircraft(name=name, mass_kg=mass, wing_area_m2=area, mach=mach, cl_alpha_per_rad=cla,
                                 cd0=cd0, k_induced=k, thrust_max_n=thrust, thrust_incidence_rad=eps0,
                                 isp_s=isp, limits=limits, beyond_table=beyond)
        return ConstantCoefficientAircraft(name=name, mass_kg=mass, wing_area_m2=area, cl_alpha_per_rad=cla,
                                           cd0=cd0, k_induced=k, thrust_max_n=thrust, thrust_incidence_rad=eps0,
                                           isp_s=isp, limits=limits)
    except AllAttitudeError as exc:  # should not happen after the checks; keep the file in the message
        raise ConfigError(f"{source}: {prefix}: {exc}") from None


def aircraft_from_mapping(d: Mapping[str, Any], source: str) -> Aircraft:
    """Aircraft from a TOML ``[aircraft]`` table.

    Raises
    ------
    ConfigError
        Unknown/missing keys, wrong types, impossible values; the message names the key
        (``aircraft.<key>``) and ``source``.
    """
    return _aircraft_from_table(d, source)


def _limits(t: TomlTable, mass: float, area: float, cla: float) -> AircraftLimits:
    default = default_limits(mass, area, cla)
    alpha_deg = t.number("alpha_max_deg", required=False, default=None, gt=0.0, le=90.0)
    alpha = default.alpha_max_rad if alpha_deg is None else math.radians(alpha_deg)
    cl_max = t.number("cl_max", required=False, default=None, gt=0.0)
    if cl_max is None:
        cl_max = cla * alpha
    n_max = t.number("load_factor_max", required=False, default=default.load_factor_max, gt=0.0)
    v_min = t.number("speed_min_mps", required=False, default=None, ge=0.0)
    if v_min is None:
        v_min = stall_speed(mass, area, cl_max)
    return AircraftLimits(alpha_max_rad=alpha, cl_max=cl_max, load_factor_max=n_max, speed_min_mps=v_min)


def initial_from_mapping(d: Any, source: str, prefix: str = "initial") -> InitialState:
    """The initial state from a TOML ``[initial]`` table (keys in the module docstring).

    Raises
    ------
    ConfigError
        Unknown/missing keys, wrong types, values out of range; the message names ``source`` and the key.
    """
    t = TomlTable(d, prefix, source)
    # flat earth: positions beyond POSITION_MAX_M (a quarter of the earth's circumference) mean nothing
    # (and overflow the figures' axis arithmetic near 1e308)
    x = t.number("x_m", required=False, default=0.0, abs_le=POSITION_MAX_M)
    y = t.number("y_m", required=False, default=0.0, abs_le=POSITION_MAX_M)
    h = t.number("h_m", ge=H_MIN_M, le=H_MAX_M)
    v = t.number("speed_mps", gt=0.0)
    chi = t.number("heading_deg")
    gam = t.number("flight_path_deg", abs_le=90.0)
    mu = t.number("bank_deg", required=False, default=0.0)
    m = t.number("mass_kg", required=False, default=None, gt=0.0)
    t.finish()
    return InitialState(x_m=x, y_m=y, h_m=h, speed_mps=v, heading_rad=math.radians(chi),
                        flight_path_rad=math.radians(gam), bank_rad=math.radians(mu), mass_kg=m)


def _controls(d: Any, source: str) -> ControlSchedule:
    t = TomlTable(d, "controls", source)
    ts = t.array("t_s", increasing=True)
    n = len(ts)
    cl = t.array("lift_coefficient", length=n)
    thr = t.array("throttle", length=n, ge=0.0, le=1.0)
    has_bank, has_rate = t.has("bank_deg"), t.has("roll_rate_dps")
    if has_bank and has_rate:
        raise t.error("bank_deg", "give either bank_deg or roll_rate_dps, not both")
    if not (has_bank or has_rate):
        raise t.error("bank_deg", "missing required key: give bank_deg (bank-controlled formulations) "
                                  "or roll_rate_dps (quaternion formulation)")
    bank = t.array("bank_deg", length=n, required=False)
    rate = t.array("roll_rate_dps", length=n, required=False)
    kind = t.string("interpolation", required=False, default="linear", choices=INTERPOLATIONS)
    t.finish()
    return ControlSchedule(ts, cl, thr, bank_rad=None if bank is None else np.radians(bank),
                           roll_rate_rps=None if rate is None else np.radians(rate), interpolation=kind)


def _formulation_names() -> tuple[str, ...]:
    """The formulation names the simulate driver accepts."""
    from .simulate import list_formulations

    return tuple(list_formulations())


def _integrator_names() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(fixed-step, adaptive) integrator names of the simulate driver."""
    from .simulate import ADAPTIVE_INTEGRATORS, FIXED_INTEGRATORS

    return tuple(FIXED_INTEGRATORS), tuple(sorted(ADAPTIVE_INTEGRATORS))


def formulation_control_kind(name: str) -> str | None:
    """``"roll_rate"`` or ``"bank"``: the roll control formulation ``name`` flies (None if unknown)."""
    from .eom import formulation_class

    if name not in _formulation_names():
        return None
    return str(getattr(formulation_class(name), "control", "bank"))


def check_controls_for_formulation(controls: ControlSchedule, formulation: str, source: str,
                                   key: str = "run.formulation") -> None:
    """ConfigError naming ``source`` and ``key`` if ``controls`` lack the roll control ``formulation`` flies."""
    kind = formulation_control_kind(formulation)
    if kind == "roll_rate" and not controls.has_roll_rate:
        raise ConfigError(f"{source}: {key}: formulation {formulation!r} flies a roll rate; the [controls] table "
                          "gives bank_deg, it needs roll_rate_dps")
    if kind == "bank" and not controls.has_bank:
        raise ConfigError(f"{source}: {key}: formulation {formulation!r} flies a bank angle; the [controls] table "
                          "gives roll_rate_dps, it needs bank_deg")


def _run(d: Any, source: str) -> RunConfig:
    t = TomlTable(d, "run", source)
    formulation = t.string("formulation", choices=_formulation_names())
    duration = t.number("duration_s", gt=0.0)
    step = t.number("step_s", gt=0.0)
    if step > duration:
        raise t.error("step_s", f"must be <= duration_s ({duration:g}), got {step:g}")
    adaptive = t.boolean("adaptive", default=False)
    fixed, adaptive_names = _integrator_names()
    valid = adaptive_names if adaptive else fixed
    integrator = t.string("integrator", required=False, default="rk4")
    if valid and integrator not in valid:
        raise t.error("integrator", f"unknown {'adaptive' if adaptive else 'fixed-step'} integrator "
                                    f"{integrator!r} (adaptive = {str(adaptive).lower()}); valid: {', '.join(valid)}")
    normalize = t.boolean("normalize", default=True)
    rtol = t.number("rtol", required=False, default=None, gt=0.0)
    atol = t.number("atol", required=False, default=None, gt=0.0)
    t.finish()
    return RunConfig(formulation=formulation, duration_s=duration, step_s=step, integrator=integrator,
                     adaptive=adaptive, normalize=normalize, rtol=rtol, atol=atol)


def scenario_from_mapping(d: Mapping[str, Any], source: str = "<mapping>") -> Scenario:
    """Build a :class:`Scenario` from an already-parsed TOML document.

    Raises
    ------
    ConfigError
        Any schema violation; the message names ``source`` and the dotted key.
    """
    top = TomlTable(d, "", source)
    title = top.string("title", required=False, default="")
    description = top.string("description", required=False, default="")
    ac_raw = top.value("aircraft", True)
    if isinstance(ac_raw, str):
        if ac_raw not in list_aircraft():
            raise top.error("aircraft", f"unknown aircraft {ac_raw!r}; valid: {', '.join(list_aircraft())} "
                                        "(or give an [aircraft] table)")
        aircraft = get_aircraft(ac_raw)
    elif isinstance(ac_raw, Mapping):
        aircraft = _aircraft_from_table(ac_raw, source)
    else:
        raise top.error("aircraft", f"expected a built-in name (string) or a table, got {toml_type_name(ac_raw)}")
    initial = initial_from_mapping(top.value("initial", True), source)
    controls = _controls(top.value("controls", True), source)
    run = _run(top.value("run", True), source)
    wind_table = top.value("wind", False)
    turbulence_table = top.value("turbulence", False)
    top.finish()
    check_controls_for_formulation(controls, run.formulation, source)
    wind = None
    if wind_table is not None:
        from ..air.config import wind_from_table

        if not isinstance(wind_table, Mapping):
            raise top.error("wind", f"expected a table, got {toml_type_name(wind_table)}")
        wind = wind_from_table(wind_table, source, "wind", default_airspeed_mps=initial.speed_mps)
        if wind.name == "none":
            wind = None
    turbulence = None
    if turbulence_table is not None:
        from ..air.config import turbulence_from_table

        if not isinstance(turbulence_table, Mapping):
            raise top.error("turbulence", f"expected a table, got {toml_type_name(turbulence_table)}")
        turbulence = turbulence_from_table(turbulence_table, source, "turbulence")
    return Scenario(aircraft=aircraft, initial=initial, controls=controls, run=run, source=source,
                    title=title, description=description, raw=dict(d), wind=wind, turbulence=turbulence)


def load_scenario_text(text: str, source: str = "<string>") -> Scenario:
    """Parse TOML ``text`` and build a :class:`Scenario` (errors name ``source``)."""
    return scenario_from_mapping(loads(text, source), source)


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read a scenario TOML file (schema in the module docstring).

    Raises
    ------
    ConfigError
        Unreadable file, invalid TOML (file and line), unknown/missing keys, wrong types,
        impossible values -- always naming the file and the key.
    """
    p = os.fspath(path)
    return load_scenario_text(read_text_file(p, "scenario file"), p)


# The reader's names as this module gave them before it moved to allattitude.tomlio (kept for old imports).
_Table = TomlTable
_tname = toml_type_name
_initial = initial_from_mapping
