"""Optimal-control problems: what is flown, from where, to what, within which limits.

A :class:`Problem` is data, in the units users write (degrees, metres, m/s) like scenario
files; the transcription converts to SI once.  The same fields are the keys of a problem
TOML file (:mod:`allattitude.optimize.problem_file`) and of the registered problems
(:mod:`allattitude.optimize.registry`).

Terminal conditions (``final``) and bounds take a number (equality) or a ``(lo, hi)`` pair.
Keys:

``final``
    ``h_m``, ``speed_mps``, ``mach``, ``heading_deg``, ``flight_path_deg``, ``bank_deg``,
    ``x_m``, ``y_m``.
``bounds``
    ``lift_coefficient``, ``throttle``, ``roll_rate_dps``, ``bank_deg`` (controls, at every
    collocation point); ``load_factor`` (L / (m g0)), ``h_m``, ``mach``, ``alpha_deg``,
    ``dynamic_pressure_pa``, ``speed_mps`` (path constraints); ``duration_s`` (the free
    final time).
``controls``
    Controls held fixed (not optimized): ``throttle``, ``bank_deg``, ``roll_rate_dps``,
    ``lift_coefficient``.  A control bound with min == max is the same as fixing it.
``wind``
    A deterministic wind (a model of :mod:`allattitude.air`, or None: still air; the ``[wind]``
    table of a problem file): the collocation dynamics and the re-simulation fly in it.
``solver``
    Defaults for :func:`~allattitude.optimize.solve`: ``tol``, ``max_iter``, ``refine``,
    ``refine_tol``, ``resim_step_s``, ``compile`` (a C-compiled NLP), ``smoothing`` (weight of a penalty on the change of the
    free controls between neighbouring collocation points, 0 = none; it is not part of the
    reported objective).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence, TypeAlias, Union

from ..errors import ConfigError
from ..flight.state import InitialState

__all__ = ["Problem", "check_initial_in_bounds", "FINAL_KEYS", "BOUND_KEYS", "CONTROL_KEYS", "OBJECTIVES", "GUESSES", "Range",
           "RangeInput"]

#: A checked range ``(lo, hi)``, lo <= hi, both finite: what :class:`Problem` stores.
Range: TypeAlias = tuple[float, float]
#: What a user may give for a range: a number (lo == hi, an equality) or a ``(min, max)`` pair
#: (a TOML ``[min, max]`` list too); :class:`Problem` checks it and stores a :data:`Range`.
RangeInput: TypeAlias = Union[float, Sequence[float]]

FINAL_KEYS = ("h_m", "speed_mps", "mach", "heading_deg", "flight_path_deg", "bank_deg", "x_m", "y_m")
CONTROL_KEYS = ("lift_coefficient", "throttle", "roll_rate_dps", "bank_deg")
PATH_KEYS = ("load_factor", "h_m", "mach", "alpha_deg", "dynamic_pressure_pa", "speed_mps")
BOUND_KEYS = CONTROL_KEYS + PATH_KEYS + ("duration_s",)
OBJECTIVES = ("min_time", "min_fuel")
#: Initial-state entries an optimizer may choose (thesis IV.5: the initial bank, through q1).
OPEN_INITIAL_KEYS = ("bank_deg",)
#: Initial guesses: the energy-state climb path (for climbs) or a straight line between the
#: end conditions (:mod:`allattitude.optimize.guess`).
GUESSES = ("energy", "straight")


#: Largest |angle| [deg] (and |roll rate| [deg/s]) a problem may state: beyond it a number is a typo.
ANGLE_LIMIT_DEG = 1.0e4
#: Sane ranges of the other keys of ``final``, ``interior`` and ``bounds`` (SI, user units): values
#: beyond them are typos that would reach the NLP as overflowing or NaN scales.
VALUE_LIMITS: dict[str, Range] = {"h_m": (-1.0e6, 1.0e6), "x_m": (-1.0e8, 1.0e8), "y_m": (-1.0e8, 1.0e8),
                                  "speed_mps": (0.0, 1.0e4), "mach": (0.0, 30.0), "load_factor": (-1.0e4, 1.0e4),
                                  "dynamic_pressure_pa": (-1.0e8, 1.0e8), "lift_coefficient": (-1.0e3, 1.0e3),
                                  "throttle": (0.0, 1.0)}
#: The range of the free final time [s]: at least one re-simulation step, at most 10^7 of them.
DURATION_LIMITS_S: Range = (0.01, 1.0e5)
#: The re-simulation step that defines "solved" (the largest finest step; a coarser flight is accepted
#: only when step doubling shows its checked values within 1 % of their tolerances) [s].
MAX_RESIM_STEP_S = 0.01
#: IPOPT's iteration limit is a C int.
MAX_ITER = 2**31 - 1
#: Largest solver values: a looser IPOPT ``tol`` makes "converged" meaningless (1e300 stopped at the
#: first iterate), more ``refine`` passes than a mesh can double within MAX_NODES are no use, and a
#: ``smoothing`` weight beyond 1e6 swamps the objective (1e300 gave CasADi a NaN objective).
SOLVER_LIMITS = {"tol": 1.0e-3, "refine": 20, "smoothing": 1.0e6}
#: A tolerance may be at most this many times its default (beyond it "solved" says little).
MAX_TOLERANCE_FACTOR = 20.0


def _check_limits(key: str, lo: float, hi: float, dotted: str) -> None:
    """ConfigError naming ``dotted`` when [lo, hi] leaves the sane range of ``key``."""
    if key.endswith("_deg") or key == "roll_rate_dps":
        lim = (-ANGLE_LIMIT_DEG, ANGLE_LIMIT_DEG)
        unit = "deg/s" if key == "roll_rate_dps" else "deg"
    elif key == "duration_s":
        lim, unit = DURATION_LIMITS_S, "s"
    else:
        lim, unit = VALUE_LIMITS.get(key, (-math.inf, math.inf)), ""
    for v in (lo, hi):
        if lim[0] == 0.0 and v < 0.0 and key in ("speed_mps", "mach"):
            raise ConfigError(f"{dotted}: must be >= 0, got {v:g}")
        if not lim[0] <= v <= lim[1]:
            raise ConfigError(f"{dotted}: {v:g}{' ' + unit if unit else ''} is outside the sane range "
                              f"[{lim[0]:g}, {lim[1]:g}]{' ' + unit if unit else ''}")


def _as_range(key: str, v: Any, where: str) -> Range:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        lo = hi = float(v)
    else:
        try:
            lo, hi = (float(x) for x in v)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}.{key}: expected a number or a [min, max] pair, got {v!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ConfigError(f"{where}.{key}: values must be finite, got [{lo:g}, {hi:g}]")
    if lo > hi:
        raise ConfigError(f"{where}.{key}: inverted bound [{lo:g}, {hi:g}] (min > max)")
    _check_limits(key, lo, hi, f"{where}.{key}")
    return lo, hi


@dataclass(frozen=True)
class Problem:
    """One optimal-control problem (user units; see the module docstring for the keys).

    Attributes
    ----------
    name, description : str
    formulation : str
        Default formulation (a name of :func:`allattitude.flight.list_formulations`).
    aircraft : Aircraft
    initial : InitialState
        Fixed initial state (SI, as for :func:`~allattitude.flight.simulate.simulate`).
    final : dict
        Terminal conditions, ``key -> (lo, hi)`` (lo == hi: equality).
    bounds : dict
        Control bounds, path constraints and ``duration_s``, ``key -> (lo, hi)``.
    controls : dict
        Controls held at a fixed value, ``key -> value``.
    objective : {"min_time", "min_fuel"}
    nodes : int
        Default number of collocation intervals.
    guess : str
        Default initial guess (:data:`GUESSES`).
    interior : dict
        Conditions at one interior point of free time (the flight is then two phases joined
        there), keys as ``final``; e.g. ``{"flight_path_deg": 90}``: pass through the vertical.
    open_initial : tuple of str
        Initial-state entries left to the optimizer (``"bank_deg"``): the aircraft may start
        already banked; in the quaternion state this is one parameter, mu0, with
        q(0) = q(chi0, gamma0, mu0).
    tolerances : dict
        Re-simulation tolerances for an honest "solved", all absolute: ``h_m``, ``speed_mps``,
        ``angle_deg`` (flight path, heading, bank; the alpha and bank bounds), ``position_m``,
        ``mach`` (terminal values and their bounds along the path), and ``load_factor``,
        ``dynamic_pressure_pa``, ``lift_coefficient``, ``roll_rate_dps`` (their bounds);
        defaults :data:`DEFAULT_TOLERANCES`, bound keys :data:`PATH_TOLERANCE_KEYS`.
    wind : WindModel or None
        The air the problem is flown in (:mod:`allattitude.air`; None or NoWind: still air).
    """

    name: str
    formulation: str
    initial: InitialState
    final: Mapping[str, Range]
    bounds: Mapping[str, Range]
    aircraft: Any = None
    controls: Mapping[str, float] = field(default_factory=dict)
    objective: str = "min_time"
    nodes: int = 30
    guess: str = "straight"
    description: str = ""
    tolerances: Mapping[str, float] = field(default_factory=dict)
    solver: Mapping[str, float] = field(default_factory=dict)
    open_initial: tuple[str, ...] = ()
    interior: Mapping[str, Range] = field(default_factory=dict)
    wind: Any = None

    # Written out (the dataclass keeps it, and replace() calls it) because ``final``, ``bounds`` and
    # ``interior`` take a RangeInput but store the checked Range: the fields' type is the stored one.
    def __init__(self, name: str, formulation: str, initial: InitialState, final: Mapping[str, RangeInput],
                 bounds: Mapping[str, RangeInput], aircraft: Any = None, controls: Mapping[str, float] | None = None,
                 objective: str = "min_time", nodes: int = 30, guess: str = "straight", description: str = "",
                 tolerances: Mapping[str, float] | None = None, solver: Mapping[str, float] | None = None,
                 open_initial: Sequence[str] = (), interior: Mapping[str, RangeInput] | None = None,
                 wind: Any = None) -> None:
        given: dict[str, Any] = {
            "name": name, "formulation": formulation, "initial": initial, "final": final, "bounds": bounds,
            "aircraft": aircraft, "controls": {} if controls is None else controls, "objective": objective,
            "nodes": nodes, "guess": guess, "description": description,
            "tolerances": {} if tolerances is None else tolerances, "solver": {} if solver is None else solver,
            "open_initial": open_initial, "interior": {} if interior is None else interior, "wind": wind}
        for k, v in given.items():  # as given; __post_init__ checks them and stores the checked forms
            object.__setattr__(self, k, v)
        self.__post_init__()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ConfigError(f"problem: name: expected a string, got {type(self.name).__name__} {self.name!r:.40}")
        where = f"problem {self.name!r}"
        self._check_types(where)
        from ..errors import InputError
        from ..flight.eom.wind import checked_wind

        try:
            object.__setattr__(self, "wind", checked_wind(self.wind))  # NoWind -> None: still air
        except InputError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        if self.aircraft is None:
            from ..flight.aircraft import F4

            object.__setattr__(self, "aircraft", F4())
        for what, d, keys in (("final", self.final, FINAL_KEYS), ("bounds", self.bounds, BOUND_KEYS),
                              ("interior", self.interior, FINAL_KEYS)):
            clean = {}
            for k, given in dict(d).items():  # a value or a (min, max) pair, as given
                if k not in keys:
                    raise ConfigError(f"{where}: {what}.{k}: unknown key (allowed: {', '.join(keys)})")
                clean[k] = _as_range(k, given, f"{where}: {what}")
            object.__setattr__(self, what, clean)
        ctl: dict[str, float] = {}
        for k in CONTROL_KEYS:  # a control bounded to one value is a fixed control
            if k in self.bounds and self.bounds[k][0] == self.bounds[k][1]:
                if k in self.controls:
                    raise ConfigError(f"{where}: controls.{k}: given both fixed and as a one-value bound")
                object.__setattr__(self, "controls", {**self.controls, k: self.bounds[k][0]})
                object.__setattr__(self, "bounds", {b: r for b, r in self.bounds.items() if b != k})
        for k, v in dict(self.controls).items():
            if k not in CONTROL_KEYS:
                raise ConfigError(f"{where}: controls.{k}: unknown key (allowed: {', '.join(CONTROL_KEYS)})")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
                raise ConfigError(f"{where}: controls.{k}: expected a finite number, got {v!r}")
            if k in self.bounds:
                raise ConfigError(f"{where}: controls.{k}: a fixed control cannot also be bounded")
            ctl[k] = float(v)
        object.__setattr__(self, "controls", ctl)
        for what, d in (("final", self.final), ("interior", self.interior)):
            for k in ("heading_deg", "bank_deg"):
                if k in d and d[k][0] != d[k][1]:
                    raise ConfigError(f"{where}: {what}.{k}: give one value (a direction is stated as an equality), "
                                      f"not the range {list(d[k])}")
        object.__setattr__(self, "open_initial", tuple(self.open_initial))
        for k in self.open_initial:
            if k not in OPEN_INITIAL_KEYS:
                raise ConfigError(f"{where}: open_initial: {k!r} cannot be left open (allowed: "
                                  f"{', '.join(OPEN_INITIAL_KEYS)})")
        if self.objective not in OBJECTIVES:
            raise ConfigError(f"{where}: objective {self.objective!r} unknown; valid: {', '.join(OBJECTIVES)}")
        if self.guess not in GUESSES:
            raise ConfigError(f"{where}: guess {self.guess!r} unknown; valid: {', '.join(GUESSES)}")
        if isinstance(self.nodes, bool) or not isinstance(self.nodes, int) or self.nodes < 2:
            raise ConfigError(f"{where}: nodes must be an integer >= 2, got {self.nodes!r}")
        for k, v in dict(self.tolerances).items():
            if k == "path":
                raise ConfigError(f"{where}: tolerances.path: path-bound tolerances are absolute per bound (no longer a "
                                  "fraction of the bound's range): give load_factor, dynamic_pressure_pa, "
                                  "lift_coefficient or roll_rate_dps; h_m, speed_mps, mach and angle_deg apply to "
                                  "their bounds too")
            if k not in DEFAULT_TOLERANCES:
                raise ConfigError(f"{where}: tolerances.{k}: unknown key (allowed: {', '.join(DEFAULT_TOLERANCES)})")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 < float(v) < math.inf:
                raise ConfigError(f"{where}: tolerances.{k}: must be a positive finite number, got {v!r}")
            cap = MAX_TOLERANCE_FACTOR * DEFAULT_TOLERANCES[k]
            if float(v) > cap:
                raise ConfigError(f"{where}: tolerances.{k}: {float(v):g} is above {cap:g} ({MAX_TOLERANCE_FACTOR:g} x "
                                  f"the default {DEFAULT_TOLERANCES[k]:g}); so loose a tolerance makes 'solved' "
                                  "meaningless")
        for k, v in dict(self.solver).items():
            if k not in SOLVER_DEFAULTS:
                raise ConfigError(f"{where}: solver.{k}: unknown key (allowed: {', '.join(SOLVER_DEFAULTS)})")
            if k == "compile":
                ok = isinstance(v, bool)
            elif k in ("max_iter", "refine"):
                ok = isinstance(v, int) and not isinstance(v, bool) and v >= 0
            else:
                ok = isinstance(v, (int, float)) and not isinstance(v, bool) and (
                    0.0 <= float(v) < math.inf if k == "smoothing" else 0.0 < float(v) < math.inf)
            if not ok or (k == "max_iter" and v < 1):
                raise ConfigError(f"{where}: solver.{k}: invalid value {v!r} "
                                  f"({'a non-negative integer' if k == 'refine' else 'a positive integer' if k == 'max_iter' else 'a positive finite number'})")
            if k in SOLVER_LIMITS and v > SOLVER_LIMITS[k]:
                raise ConfigError(f"{where}: solver.{k}: {v:g} is above the largest useful value {SOLVER_LIMITS[k]:g}")
            if k == "max_iter" and v > MAX_ITER:
                raise ConfigError(f"{where}: solver.max_iter: {v} is beyond IPOPT's integer range (at most {MAX_ITER})")
            if k == "resim_step_s" and v > MAX_RESIM_STEP_S:
                raise ConfigError(f"{where}: solver.resim_step_s: {v:g} s is above {MAX_RESIM_STEP_S:g} s, the largest "
                                  "re-simulation step of a 'solved' answer")
        dur = self.bounds.get("duration_s")
        if dur is None:
            raise ConfigError(f"{where}: bounds.duration_s is required (the range of the free final time)")
        if dur[0] <= 0.0:
            raise ConfigError(f"{where}: bounds.duration_s: must be > 0, got [{dur[0]:g}, {dur[1]:g}]")
        _check_limits("duration_s", dur[0], dur[1], f"{where}: bounds.duration_s")
        if "resim_step_s" in self.solver:
            from .._validate import DEFAULT_MAX_STEPS, MAX_STEPS_ENV, work_limits

            step = float(self.solver["resim_step_s"])
            n = dur[1] / step
            if n > DEFAULT_MAX_STEPS and n > work_limits()[0]:
                raise ConfigError(f"{where}: solver.resim_step_s: {step:g} s re-flies the longest duration ({dur[1]:g} s) "
                                  f"in {n:.3g} steps, above the limit of {work_limits()[0]:.3g} steps (environment "
                                  f"variable {MAX_STEPS_ENV}); use a longer step")
        for k, v in (("heading_deg", self.initial.heading_rad), ("bank_deg", self.initial.bank_rad)):
            _check_limits(k, math.degrees(v), math.degrees(v), f"{where}: initial.{k}")
        if "throttle" in self.bounds and not (0.0 <= self.bounds["throttle"][0] and self.bounds["throttle"][1] <= 1.0):
            raise ConfigError(f"{where}: bounds.throttle: must lie within [0, 1], got {list(self.bounds['throttle'])}")
        if "throttle" in self.controls and not 0.0 <= self.controls["throttle"] <= 1.0:
            raise ConfigError(f"{where}: controls.throttle: must lie within [0, 1], got {self.controls['throttle']:g}")

    def _check_types(self, where: str) -> None:
        """ConfigError naming the field of a value of the wrong type (before any value is read)."""
        def bad(name: str, expected: str, v: Any) -> ConfigError:
            return ConfigError(f"{where}: {name}: expected {expected}, got {type(v).__name__} {v!r:.40}")

        for name in ("formulation", "objective", "guess", "description"):
            if not isinstance(getattr(self, name), str):
                raise bad(name, "a string", getattr(self, name))
        if not isinstance(self.initial, InitialState):
            raise bad("initial", "an InitialState (allattitude.flight.state)", self.initial)
        if self.aircraft is not None and not callable(getattr(self.aircraft, "params", None)):
            raise bad("aircraft", "an aircraft object (e.g. allattitude.flight.aircraft.F4())", self.aircraft)
        for name in ("final", "bounds", "controls", "tolerances", "solver", "interior"):
            if not isinstance(getattr(self, name), Mapping):
                raise bad(name, "a mapping (dict) of key -> value", getattr(self, name))
        oi = self.open_initial
        if isinstance(oi, str) or not isinstance(oi, (tuple, list)) or not all(isinstance(k, str) for k in oi):
            raise bad("open_initial", "a tuple of names", oi)

    def checked(self) -> "Problem":
        """The problem checked again (a copy): its dicts may have been changed in place since it was built.

        Raises
        ------
        ConfigError
            As on construction, naming the field (a NaN, inverted or missing bound, an unknown key).
        """
        copies: dict[str, Any] = {f: dict(getattr(self, f)) if isinstance(getattr(self, f), Mapping) else getattr(self, f)
                                  for f in ("final", "bounds", "controls", "tolerances", "solver", "interior")}
        return replace(self, **copies)

    @property
    def mass_kg(self) -> float:
        """Initial mass (the initial state's, else the aircraft's)."""
        return self.initial.resolved_mass_kg(self.aircraft)

    def with_initial(self, **changes: float) -> "Problem":
        """The same problem from a changed initial state (SI keys of :class:`InitialState`)."""
        return replace(self, initial=replace(self.initial, **changes))

    def tolerance(self, key: str) -> float:
        return float({**DEFAULT_TOLERANCES, **self.tolerances}[key])

    def path_tolerance(self, key: str) -> float:
        """Absolute tolerance on the path or control bound ``key`` (:data:`PATH_TOLERANCE_KEYS`)."""
        return self.tolerance(PATH_TOLERANCE_KEYS[key])

    def solver_option(self, key: str) -> Any:
        return {**SOLVER_DEFAULTS, **self.solver}[key]


#: Re-simulation tolerances (see :class:`Problem`); a problem may tighten or loosen them.  All are
#: absolute, in the units of their keys; the last four are for path and control bounds only.
DEFAULT_TOLERANCES = {"h_m": 50.0, "speed_mps": 2.0, "angle_deg": 1.0, "position_m": 200.0, "mach": 0.01,
                      "load_factor": 0.2, "dynamic_pressure_pa": 1000.0, "lift_coefficient": 0.05,
                      "roll_rate_dps": 5.0}
#: The tolerance key of each bound checked along the re-flown path (absolute, whatever the bound's range).
PATH_TOLERANCE_KEYS = {"h_m": "h_m", "speed_mps": "speed_mps", "mach": "mach", "alpha_deg": "angle_deg",
                       "bank_deg": "angle_deg", "load_factor": "load_factor",
                       "dynamic_pressure_pa": "dynamic_pressure_pa", "lift_coefficient": "lift_coefficient",
                       "roll_rate_dps": "roll_rate_dps"}
#: Solver defaults (see :func:`~allattitude.optimize.solve`); a problem's ``solver`` overrides them.
SOLVER_DEFAULTS = {"tol": 1e-8, "max_iter": 1000, "refine": 2, "refine_tol": 1e-5, "resim_step_s": 0.01,
                   "smoothing": 0.0, "compile": False}


def check_initial_in_bounds(pr: Problem) -> None:
    """The fixed initial state must satisfy the altitude and speed bounds (else no flight can)."""
    for key, val in (("h_m", pr.initial.h_m), ("speed_mps", pr.initial.speed_mps)):
        if key in pr.bounds and not pr.bounds[key][0] <= val <= pr.bounds[key][1]:
            lo, hi = pr.bounds[key]
            raise ConfigError(f"problem {pr.name!r}: initial {key} = {val:g} lies outside bounds.{key} [{lo:g}, {hi:g}]")
