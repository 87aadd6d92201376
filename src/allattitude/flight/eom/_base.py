"""Runtime wrapper shared by the formulations: discrete mode, events, force evaluation.

The raw right-hand sides (module-level ``rhs`` functions in each formulation
module) are pure scalar functions. Everything that branches on values - set
switching, vertical crossing, the dummy-control bank flip, renormalization -
lives here and in :mod:`allattitude.flight.simulate`, never in the RHS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np

from ...errors import InputError
from ._physics import G0_MPS2, quat_from_euler321

__all__ = ["Mode", "EventSpec", "Env", "Formulation", "StandardState"]


@dataclass(frozen=True)
class Mode:
    """Discrete part of a formulation's state (constant within an integration step).

    Attributes
    ----------
    set_index : int
        1 = horizon-based equations, 2 = vertical-frame (set 2) equations.
    bank_offset_rad : float
        Dummy-control offset (thesis Fig. 12): the bank that enters the
        equations is ``mu = mu_star(t) + bank_offset_rad`` where ``mu_star`` is
        the user's (continuous) bank schedule. Flipped by pi at each vertical
        crossing by the mu-controlled formulations.
    phi_ref_rad, mu_star_ref_rad : float
        Method 4 (``two_system_phi``): set-2 bank phi(t) = phi_ref + mu_star(t) - mu_star_ref.
    crossings : int
        Number of vertical crossings so far.
    approach_n, approach_e : float
        Horizontal direction (unit, NED) of the velocity when the vertical was approached
        (``two_system``: its vertical crossing is where the horizontal velocity along
        this direction changes sign).
    memo_value : float or None
        Step-size rules toward the vertical (``inertial``, ``two_system``): the monitored
        quantity (|gamma|, or the horizontal-velocity fraction) at the last accepted step.
    memo_prev : (float, float) or None
        That quantity one step earlier and the step length between the two.
    step_reduced : bool
        The current step was shortened by the step-size rule.

    The driver carries the mode from step to step (the formulation objects keep no state
    of a run): :meth:`Formulation.propose_step` and :meth:`Formulation.after_accept` return
    the updated mode.
    """

    set_index: int = 1
    bank_offset_rad: float = 0.0
    phi_ref_rad: float = 0.0
    mu_star_ref_rad: float = 0.0
    crossings: int = 0
    approach_n: float = 1.0
    approach_e: float = 0.0
    memo_value: float | None = None
    memo_prev: tuple[float, float] | None = None
    step_reduced: bool = False

    def with_(self, **kw: Any) -> "Mode":
        return replace(self, **kw)


@dataclass(frozen=True)
class EventSpec:
    """A monitored scalar ``fn(s, y, mode, env)``; the event fires when it goes from > 0 to <= 0.

    ``action`` is one of ``"fail"`` (run ends, status failed), ``"stop"`` (run
    ends, status stopped), ``"complete"`` (run ends, status completed),
    ``"switch"`` / ``"cross"`` (the formulation's :meth:`Formulation.handle`
    maps the state and mode, and the run continues).
    """

    kind: str
    fn: Callable[..., float]
    action: str
    describe: Callable[..., str] | None = None


@dataclass(frozen=True)
class StandardState:
    """Formulation-independent view of one state (SI, rad)."""

    x_m: float
    y_m: float
    h_m: float
    speed_mps: float
    heading_rad: float
    flight_path_rad: float
    bank_rad: float
    quat: tuple[float, float, float, float]
    mass_kg: float


@dataclass
class Env:
    """Aircraft + control schedule + constants seen by a formulation during one run.

    Parameters
    ----------
    aircraft : object with ``forces(h_m, speed_mps, lift_coefficient, throttle)``
        returning an object with ``lift_n, drag_n, thrust_n, side_n,
        fuel_flow_kgps, thrust_aoa_rad, alpha_rad, mach`` (FLIGHT_API.md).
    controls : object with ``lift_coefficient(t)``, ``throttle(t)`` and
        ``bank_rad(t)`` and/or ``roll_rate_rps(t)``.
    thrust_sideslip_rad : float
        nu, held constant (default 0, as the thesis assumes).
    thrust_factor : float
        Multiplies the thrust (and fuel flow) of the scheduled throttle (dispersion studies;
        default 1).
    wind : WindModel, optional
        The air's motion (:mod:`allattitude.air`); None or ``NoWind()``: still air, and the wind
        terms are not evaluated at all.
    """

    aircraft: Any
    controls: Any
    g: float = G0_MPS2
    thrust_sideslip_rad: float = 0.0
    phi_schedule: Callable[[float], float] | None = None
    thrust_factor: float = 1.0
    wind: Any = None

    @property
    def wind_record(self) -> np.ndarray | None:
        """The wind's parameter record, or None in still air (no wind or ``NoWind``)."""
        if self.wind is None or self.wind.name == "none":
            return None
        rec = self.__dict__.get("_wind_record")
        if rec is None:
            rec = self.__dict__["_wind_record"] = self.wind.record()
        return rec

    def forces(self, t: float, h_m: float, speed_mps: float
               ) -> tuple[float, float, float, float, float, float, float, float, Any]:
        """Forces and controls at time ``t``: (T, D, L, Q, eps, beta, cl, throttle, forces_obj).

        A small cache serves the repeated evaluations at one state (events, recording).
        """
        key = (float(t), float(h_m), float(speed_mps))
        cache = self.__dict__.setdefault("_cache", {})
        hit = cache.get(key)
        if hit is not None:
            return hit
        cl = float(self.controls.lift_coefficient(t))
        thr = float(self.controls.throttle(t))
        f = self.aircraft.forces(h_m, speed_mps, cl, thr * self.thrust_factor)
        out = (float(f.thrust_n), float(f.drag_n), float(f.lift_n), float(f.side_n),
               float(f.thrust_aoa_rad), float(f.fuel_flow_kgps), cl, thr, f)
        if len(cache) >= 8:
            cache.clear()
        cache[key] = out
        return out

    def bank_star(self, t: float) -> float:
        return float(self.controls.bank_rad(t))

    def roll_rate(self, t: float) -> float:
        return float(self.controls.roll_rate_rps(t))


class Formulation:
    """Base class: one point-mass formulation bound to one run (holds no physics itself).

    Subclasses define ``name``, ``state_names``, ``control`` ("bank" or
    "roll_rate"), and implement :meth:`initial`, :meth:`deriv`,
    :meth:`speed_altitude`, :meth:`standard`. The independent variable ``s`` is
    the time t except for ``regularized`` (tau, with t carried in the state).
    """

    name: str = ""
    state_names: tuple[str, ...] = ()
    control: str = "bank"
    independent: str = "time"
    singular_set: str = ""
    adaptive: bool = False  # set by simulate() for the run's driver

    def __init__(self, **options: Any) -> None:
        unknown = set(options) - set(self.option_defaults())
        if unknown:
            raise InputError(
                f"formulation {self.name!r}: unknown option(s) {sorted(unknown)}; "
                f"valid: {sorted(self.option_defaults())}")
        self.options = {**self.option_defaults(), **options}

    # -- configuration -------------------------------------------------------------------------
    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {}

    # -- required interface --------------------------------------------------------------------
    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        raise NotImplementedError

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        raise NotImplementedError

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        """(h_m, speed_mps) of a state."""
        raise NotImplementedError

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        raise NotImplementedError

    # -- optional hooks ------------------------------------------------------------------------
    def time_of(self, s: float, y: np.ndarray) -> float:
        """Physical time of a state (``s`` unless the independent variable is not time)."""
        return s

    def time_of_arrays(self, s: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Vectorized :meth:`time_of` over rows ``Y`` (N, n) at ``s`` (N,)."""
        return np.asarray(s, dtype=float)

    def events(self, mode: Mode) -> list[EventSpec]:
        """Formulation-specific monitored events (singularity, switching, vertical crossing)."""
        return []

    def handle(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env
               ) -> tuple[np.ndarray, Mode, str, str | None]:
        """Apply a ``switch``/``cross`` event; returns (new y, new mode, detail text, recorded kind or None)."""
        raise NotImplementedError(f"{self.name}: no handler for event {kind!r}")

    def post_step(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> tuple[np.ndarray, float | None]:
        """Called after each accepted step; returns (state, epsilon or None)."""
        return y, None

    def propose_step(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float) -> tuple[float, Mode]:
        """(step length actually taken from ``s`` when the nominal one is ``h``, updated mode) (fixed step)."""
        return h, mode

    def after_accept(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float) -> tuple[str | None, Mode]:
        """Fixed-step hook after an accepted step: (event kind to apply now or None, updated mode)."""
        return None, mode

    def approach(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env) -> tuple[float, np.ndarray]:
        """Adaptive driver hook before a ``cross`` event is applied: may advance (s, y) closer to it."""
        return s, y

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray] | None:
        """Vectorized :meth:`standard` over rows ``Y`` (N, n) at ``s`` (N,), or None (not provided).

        Keys: x_m, y_m, h_m, speed_mps, heading_rad, flight_path_rad, bank_rad, quat (N, 4), mass_kg.
        """
        return None

    def describe(self) -> dict[str, str]:
        return {"name": self.name, "state": ", ".join(self.state_names), "control": self.control,
                "singular_set": self.singular_set}

    # -- helpers -------------------------------------------------------------------------------
    def with_wind(self, s: float, y: np.ndarray, mode: Mode, env: Env, d: tuple) -> np.ndarray:
        """The still-air derivatives ``d`` as an array, plus the wind's terms when ``env`` has a wind
        (:mod:`allattitude.flight.eom.wind`; still air returns ``d`` untouched, bit for bit)."""
        rec = env.wind_record
        if rec is None:
            return np.array(d)
        from .wind import wind_terms_of

        terms = wind_terms_of(self.name, mode.set_index, y, self.time_of(s, y), rec, 0,
                              float(getattr(self, "chi0", 0.0)))
        return np.array(d) + np.array(terms)

    def bank(self, t: float, mode: Mode, env: Env) -> float:
        """Bank entering the equations: schedule (dummy control mu*) plus the mode's offset."""
        return env.bank_star(t) + mode.bank_offset_rad


def quat_rows(chi: np.ndarray, gamma: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions of 3-2-1 wind angles (vectorized :func:`quat_tuple`)."""
    return np.stack(quat_from_euler321(chi, gamma, mu), axis=-1)


def quat_tuple(chi: float, gamma: float, mu: float) -> tuple[float, float, float, float]:
    """The quaternion of 3-2-1 wind angles as four floats (for :class:`StandardState`)."""
    return quat_floats(quat_from_euler321(chi, gamma, mu))


def quat_floats(q: Any) -> tuple[float, float, float, float]:
    """A quaternion's four components (any indexable of 4 numbers) as floats."""
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def initial_angles(initial: Any) -> tuple[float, float, float]:
    """(heading, flight path, bank) of an InitialState-like object, checked finite."""
    vals = []
    for name in ("heading_rad", "flight_path_rad", "bank_rad"):
        v = float(getattr(initial, name))
        if not math.isfinite(v):
            raise InputError(f"initial.{name}: must be finite, got {v}")
        vals.append(v)
    return vals[0], vals[1], vals[2]


def check_flight_path_range(name: str, gamma: float) -> None:
    """The chi-gamma-mu sets take gamma in [-90, 90] deg; beyond it is another angle triple.

    (chi, gamma, mu) with |gamma| > 90 deg is the attitude (chi + 180, +/-180 - gamma, mu + 180);
    integrating it as given runs the chi equation with cos(gamma) < 0 (and the regularized
    time dt/dtau = cos(gamma) backwards), so it is refused.
    """
    if math.cos(gamma) < 0.0:
        raise InputError(f"initial.flight_path_rad: {gamma:.9g} rad is beyond +/-90 deg; formulation {name!r} "
                         "takes the flight-path angle in [-pi/2, pi/2] (give the same attitude as heading + pi, "
                         "+/-pi - flight_path, bank + pi)")


def initial_position(initial: Any) -> tuple[float, float, float, float]:
    """(x, y, h, V) of an InitialState-like object, checked (V > 0)."""
    vals = []
    for name in ("x_m", "y_m", "h_m", "speed_mps"):
        v = float(getattr(initial, name))
        if not math.isfinite(v):
            raise InputError(f"initial.{name}: must be finite, got {v}")
        vals.append(v)
    if vals[3] <= 0.0:
        raise InputError(f"initial.speed_mps: must be > 0, got {vals[3]}")
    return vals[0], vals[1], vals[2], vals[3]
