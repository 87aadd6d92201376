"""The maneuver library: named aerobatic maneuvers for the default aircraft ("f4").

Each :class:`Maneuver` carries an initial state, a nodal-point control history, a
duration, its trajectory class in the sense of the 1982 thesis (seed 001, Section I and
the Section IV discussion), and the end conditions a correct integration must reach.

Controls.  The primary control history of every maneuver is the one the thesis's
quaternion method flies (Section IV.5): lift coefficient C_L, throttle, and the wind-axis
roll rate p_w, all linearly interpolated between nodal points.  A maneuver flown with
p_w = 0 (Split-S, loop, the pull-ups) needs no roll at all, even though the bank angle
μ of the χ-γ-μ set jumps by 180° wherever the flight path passes the vertical; the
bank-angle history that μ-controlled formulations need is derived from a tight quaternion
run along the same path (:mod:`allattitude.maneuvers.bank`), as the thesis's dummy
control μ* (Fig. 12): continuous, and equal to μ until the first vertical crossing.

Data.  Each maneuver is a file ``maneuvers/data/<name>.toml`` shipped with the package: a
scenario file (the schema ``allattitude fly --scenario FILE`` reads,
:mod:`allattitude.flight.scenario`) with a ``[maneuver]`` table for its trajectory class, the
thesis figures and its expected end conditions (:func:`maneuver_from_mapping`).
:func:`get_maneuver` reads it.

Units: SI inside, angles in rad; names say ``_deg`` where degrees are used (the files give
angles in degrees).  The design numbers (lift coefficients, nodal times) were chosen for the
F-4 data of Bryson, Desai & Hoffman (1969) (`flight/data/f4_bryson1969.toml`) and checked by the tests in ``tests/maneuvers``: lift
coefficients stay within the aircraft's C_L limit and the load factor stays below its limit.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from .._typing import ArrayLike
from ..errors import ConfigError, UnknownNameError

__all__ = [
    "DATA_DIR",
    "END_QUANTITIES",
    "MANEUVER_NAMES",
    "TRAJECTORY_CLASSES",
    "EndCheck",
    "EndCondition",
    "Maneuver",
    "check_end_conditions",
    "end_quantities",
    "get_maneuver",
    "list_maneuvers",
    "load_maneuver_file",
    "maneuver_file",
    "maneuver_from_mapping",
    "wind_angles_from_quaternion",
    "wrap_angle",
]

#: The thesis's trajectory classes (Section I, and Section IV.6 for the fourth), in our words.
TRAJECTORY_CLASSES: dict[int, str] = {
    1: "first class: the flight-path angle stays inside ±(90° − ε), so the usual χ-γ-μ equations (2.16) "
    "integrate it; ε depends on the accuracy of the computation.",
    2: "second class: the flight-path angle passes through ±90° (for example a Split-S or a loop) "
    "but does not stay there.",
    3: "third class: the flight-path angle stays at ±90° for a finite time (a vertical climb or dive).",
    4: "fourth class: a third-class trajectory with a rolling maneuver while vertical (a vertical roll); "
    "no method that keeps the bank angle μ as its control can fly it.",
}

_DEG = math.pi / 180.0


from ..rotation.angles import wrap_angle  # noqa: E402  (re-exported: the package's one wrap)


def wind_angles_from_quaternion(quat: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heading χ, flight-path angle γ and bank μ (rad) of a wind-axes quaternion history.

    Parameters
    ----------
    quat : array_like, shape (..., 4)
        q = C_wind<-ref, scalar first (need not be exactly unit; the norm is divided out).

    Returns
    -------
    heading_rad, flight_path_rad, bank_rad : ndarray, shape (...)
        The 3-2-1 angles with γ in [−π/2, π/2] (thesis eqs. (4.39)–(4.40)); χ and μ are
        ill-defined at γ = ±π/2, where atan2 returns whatever its rounding gives.
    """
    q = np.asarray(quat, dtype=float)
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    sin_gamma = np.clip(2.0 * (q0 * q2 - q1 * q3) / n2, -1.0, 1.0)
    gamma = np.arcsin(sin_gamma)
    chi = np.arctan2(2.0 * (q0 * q3 + q1 * q2), q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
    mu = np.arctan2(2.0 * (q0 * q1 + q2 * q3), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)
    return chi, gamma, mu


@dataclass(frozen=True)
class EndCondition:
    """One expected end condition: ``|quantity − target| ≤ tolerance``.

    Angle quantities (names ending in ``_rad``) compare the wrapped difference.  The
    quantity names are the keys of :func:`end_quantities`.
    """

    quantity: str
    target: float
    tolerance: float
    description: str

    def as_dict(self) -> dict[str, Any]:
        return {"quantity": self.quantity, "target": self.target, "tolerance": self.tolerance,
                "description": self.description}


@dataclass(frozen=True)
class EndCheck:
    """The outcome of one :class:`EndCondition` on a trajectory."""

    condition: EndCondition
    value: float
    error: float
    passed: bool

    def as_dict(self) -> dict[str, Any]:
        return {**self.condition.as_dict(), "value": self.value, "error": self.error, "passed": self.passed}


@dataclass(frozen=True)
class Maneuver:
    """A named maneuver: initial state, primary control history, duration and expected end.

    Attributes
    ----------
    name : str
        Registry key (``get_maneuver(name)``).
    title, description : str
        Human-readable name and what the maneuver does and how the controls fly it.
    trajectory_class : int
        The thesis's class 1–4 (:data:`TRAJECTORY_CLASSES`).
    initial : InitialState
        Start state (SI, NED flat earth, wind-axis angles in rad).
    controls : ControlSchedule
        Primary nodal history: lift coefficient, throttle and roll rate p_w (rad/s); linear
        interpolation.  μ-controlled formulations get :meth:`controls_for` instead.
    duration_s, step_s : float
        Simulated time and the fixed step used by the CLI and the capability matrix.
    expected : tuple of EndCondition
        What the end of a correct integration looks like.
    figures : str
        The thesis figures the maneuver relates to.
    aircraft_name : str
        Aircraft registry name (``allattitude.flight.aircraft.get_aircraft``).
    """

    name: str
    title: str
    description: str
    trajectory_class: int
    initial: Any
    controls: Any
    duration_s: float
    step_s: float
    expected: tuple[EndCondition, ...]
    figures: str = ""
    aircraft_name: str = "f4"
    nodes: dict[str, tuple[float, ...]] = field(default_factory=dict)

    @property
    def class_definition(self) -> str:
        """The thesis's definition of this maneuver's trajectory class (in our words)."""
        return TRAJECTORY_CLASSES[self.trajectory_class]

    def aircraft(self) -> Any:
        """The aircraft model (``get_aircraft(self.aircraft_name)``)."""
        return _aircraft(self.aircraft_name)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready description (no simulation)."""
        ini = self.initial
        return {
            "name": self.name,
            "title": self.title,
            "description": self.description,
            "trajectory_class": self.trajectory_class,
            "class_definition": self.class_definition,
            "figures": self.figures,
            "aircraft": self.aircraft_name,
            "duration_s": self.duration_s,
            "step_s": self.step_s,
            "initial": {
                "x_m": ini.x_m, "y_m": ini.y_m, "h_m": ini.h_m, "speed_mps": ini.speed_mps,
                "heading_deg": math.degrees(ini.heading_rad), "flight_path_deg": math.degrees(ini.flight_path_rad),
                "bank_deg": math.degrees(ini.bank_rad),
            },
            "nodes": {k: list(v) for k, v in self.nodes.items()},
            "expected": [c.as_dict() for c in self.expected],
        }


@lru_cache(maxsize=8)
def _aircraft(name: str) -> Any:
    from ..flight.aircraft import get_aircraft

    return get_aircraft(name)


# --------------------------------------------------------------------------------------
# The maneuvers are data: one scenario file each in ``maneuvers/data`` (package data),
# with a ``[maneuver]`` table for the class, the figures and the expected end conditions.
# --------------------------------------------------------------------------------------

#: Folder of the maneuver files (``<name>.toml``), shipped with the package.
DATA_DIR = Path(__file__).resolve().parent / "data"

#: The library's maneuvers in presentation order (each is ``DATA_DIR / f"{name}.toml"``).
MANEUVER_NAMES: tuple[str, ...] = (
    "aileron_roll",
    "roll_180",
    "split_s",
    "loop",
    "immelmann",
    "lazy_eight",
    "vertical_climb_roll",
    "vertical_roll",
    "vertical_dive",
)

_MANEUVER_KEYS = ("trajectory_class", "figures", "expected")
_EXPECTED_KEYS = ("quantity", "target", "tolerance", "target_deg", "tolerance_deg", "description")


def maneuver_file(name: str) -> Path:
    """Path of the data file of library maneuver ``name`` (UnknownNameError if there is none)."""
    if not isinstance(name, str) or name not in MANEUVER_NAMES:
        raise UnknownNameError(f"maneuver: unknown maneuver {name!r}; valid: {', '.join(list_maneuvers())}")
    return DATA_DIR / f"{name}.toml"


def _expected(items: Any, source: str) -> tuple[EndCondition, ...]:
    def err(i: int | None, key: str, msg: str) -> ConfigError:
        where = "maneuver.expected" + ("" if i is None else f"[{i}]") + (f".{key}" if key else "")
        return ConfigError(f"{source}: {where}: {msg}")

    if not isinstance(items, list) or not items:
        raise err(None, "", "expected a non-empty array of tables ([[maneuver.expected]])")
    out = []
    for i, d in enumerate(items):
        if not isinstance(d, dict):
            raise err(i, "", "expected a table")
        unknown = sorted(set(d) - set(_EXPECTED_KEYS))
        if unknown:
            raise err(i, unknown[0], f"unknown key; valid: {', '.join(_EXPECTED_KEYS)}")
        qty = d.get("quantity")
        if qty not in END_QUANTITIES:
            raise err(i, "quantity", f"unknown quantity {qty!r}; valid: {', '.join(END_QUANTITIES)}")
        angle = qty.endswith("_rad")  # angles are written in degrees
        keys = ("target_deg", "tolerance_deg") if angle else ("target", "tolerance")
        vals = []
        for k in keys:
            v = d.get(k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                other = "" if k in d else (f" (an angle quantity: give {k})" if angle else f" (give {k})")
                raise err(i, k, f"expected a finite number, got {v!r}{other}")
            vals.append(math.radians(v) if angle else float(v))
        extra = [k for k in ("target", "tolerance", "target_deg", "tolerance_deg") if k in d and k not in keys]
        if extra:
            raise err(i, extra[0], f"does not apply to {qty!r} (give {' and '.join(keys)})")
        if vals[1] <= 0:
            raise err(i, keys[1], f"must be > 0, got {d[keys[1]]!r}")
        desc = d.get("description")
        if not isinstance(desc, str) or not desc:
            raise err(i, "description", "expected a non-empty string")
        out.append(EndCondition(qty, vals[0], vals[1], desc))
    return tuple(out)


def maneuver_from_mapping(doc: Any, name: str, source: str = "<mapping>") -> tuple[Maneuver, Any]:
    """A :class:`Maneuver` and its :class:`~allattitude.flight.scenario.Scenario` from a parsed maneuver file.

    The document is a scenario (``allattitude.flight.scenario``; built-in aircraft by name, a
    quaternion run at a fixed step, roll-rate controls) plus a ``[maneuver]`` table:
    ``trajectory_class`` (1-4), ``figures`` (string, optional) and ``[[maneuver.expected]]``
    entries ``quantity`` (a key of :func:`end_quantities`), ``target`` and ``tolerance`` in the
    quantity's unit -- ``target_deg`` and ``tolerance_deg`` for the angle (``_rad``) quantities --
    and ``description``.

    Raises
    ------
    ConfigError
        Naming ``source`` and the dotted key.
    """
    from ..flight.scenario import scenario_from_mapping

    if not isinstance(doc, dict):
        raise ConfigError(f"{source}: expected a TOML document (a table)")
    doc = dict(doc)
    man = doc.pop("maneuver", None)
    if not isinstance(man, dict):
        raise ConfigError(f"{source}: maneuver: missing [maneuver] table (trajectory_class, figures, expected)")
    unknown = sorted(set(man) - set(_MANEUVER_KEYS))
    if unknown:
        raise ConfigError(f"{source}: maneuver.{unknown[0]}: unknown key; valid: {', '.join(_MANEUVER_KEYS)}")
    cls = man.get("trajectory_class")
    if isinstance(cls, bool) or cls not in TRAJECTORY_CLASSES:
        raise ConfigError(f"{source}: maneuver.trajectory_class: expected one of 1, 2, 3, 4, got {cls!r}")
    figures = man.get("figures", "")
    if not isinstance(figures, str):
        raise ConfigError(f"{source}: maneuver.figures: expected a string, got {figures!r}")
    expected = _expected(man.get("expected"), source)
    if not isinstance(doc.get("aircraft"), str):
        raise ConfigError(f"{source}: aircraft: a maneuver flies a built-in aircraft, given by name")
    sc = scenario_from_mapping(doc, source)
    run = sc.run
    if run.formulation != "quaternion" or run.adaptive or run.integrator != "rk4" or not run.normalize:
        raise ConfigError(f"{source}: run: a maneuver's primary run is formulation = \"quaternion\", integrator = "
                          "\"rk4\", adaptive = false, normalize = true (other formulations fly its derived controls)")
    if not sc.title or not sc.description:
        raise ConfigError(f"{source}: title, description: a maneuver needs both")
    ctl = doc["controls"]
    nodes = {"t_s": tuple(map(float, ctl["t_s"])), "lift_coefficient": tuple(map(float, ctl["lift_coefficient"])),
             "throttle": tuple(map(float, ctl["throttle"])), "roll_rate_dps": tuple(map(float, ctl["roll_rate_dps"]))}
    m = Maneuver(name=name, title=sc.title, description=sc.description, trajectory_class=int(cls), initial=sc.initial,
                 controls=sc.controls, duration_s=run.duration_s, step_s=run.step_s, expected=expected, figures=figures,
                 aircraft_name=doc["aircraft"], nodes=nodes)
    return m, sc


def load_maneuver_file(path: str | os.PathLike[str]) -> tuple[Maneuver, Any]:
    """Read a maneuver file (:func:`maneuver_from_mapping`); the maneuver is named after the file."""
    import tomllib

    from ..tomlio import read_text_file

    p = os.fspath(path)
    try:
        doc = tomllib.loads(read_text_file(p, "maneuver file"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: invalid TOML: {exc}") from None
    return maneuver_from_mapping(doc, Path(p).stem, p)


def list_maneuvers() -> list[str]:
    """Names of the maneuvers in the library, in presentation order."""
    return list(MANEUVER_NAMES)


@lru_cache(maxsize=None)
def get_maneuver(name: str) -> Maneuver:
    """The maneuver called ``name``, read from its data file (:func:`maneuver_file`).

    Raises
    ------
    UnknownNameError
        If ``name`` is not in :func:`list_maneuvers` (the message lists the valid names).
    """
    return load_maneuver_file(maneuver_file(name))[0]


# --------------------------------------------------------------------------------------
# End conditions
# --------------------------------------------------------------------------------------

#: The quantities an end condition may refer to (the keys of :func:`end_quantities`).
END_QUANTITIES = ("heading_change_rad", "altitude_change_m", "speed_change_mps", "flight_path_rad", "bank_rad",
                  "max_flight_path_rad", "min_flight_path_rad", "vertical_time_s", "t_end_s")

#: |γ| at or above this counts as "vertical" for ``vertical_time_s``.
VERTICAL_THRESHOLD_RAD = 88.0 * _DEG


def _trajectory_angles(traj: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    quat = getattr(traj, "quat", None)
    if quat is not None:
        q = np.asarray(quat, dtype=float)
        if q.ndim == 2 and q.shape[1] == 4 and np.all(np.isfinite(q)):
            return wind_angles_from_quaternion(q)
    return (np.asarray(traj.heading_rad, float), np.asarray(traj.flight_path_rad, float),
            np.asarray(traj.bank_rad, float))


def end_quantities(traj: Any, initial: Any) -> dict[str, float]:
    """Quantities at the end of a trajectory that the end conditions refer to.

    Angles are taken from the wind-axes quaternion when the trajectory has one (so they are
    the same for every formulation), else from its χ, γ, μ histories.

    Returns
    -------
    dict
        ``heading_change_rad`` (wrapped χ_end − χ_0), ``altitude_change_m``,
        ``speed_change_mps``, ``flight_path_rad`` and ``bank_rad`` (final), ``max_flight_path_rad``,
        ``min_flight_path_rad``, ``vertical_time_s`` (time with |γ| ≥ 88°), ``t_end_s``.
    """
    chi, gamma, mu = _trajectory_angles(traj)
    t = np.asarray(traj.t_s, dtype=float)
    vertical = np.abs(gamma) >= VERTICAL_THRESHOLD_RAD
    dt = np.diff(t)
    vert_time = float(np.sum(dt * (vertical[1:] & vertical[:-1]))) if t.size > 1 else 0.0
    return {
        "heading_change_rad": float(wrap_angle(chi[-1] - initial.heading_rad)),
        "altitude_change_m": float(np.asarray(traj.h_m)[-1] - initial.h_m),
        "speed_change_mps": float(np.asarray(traj.speed_mps)[-1] - initial.speed_mps),
        "flight_path_rad": float(gamma[-1]),
        "bank_rad": float(wrap_angle(mu[-1])),
        "max_flight_path_rad": float(np.max(gamma)),
        "min_flight_path_rad": float(np.min(gamma)),
        "vertical_time_s": vert_time,
        "t_end_s": float(t[-1]),
    }


def check_end_conditions(maneuver: Maneuver, traj: Any) -> list[EndCheck]:
    """Evaluate every expected end condition of ``maneuver`` on ``traj``."""
    values = end_quantities(traj, maneuver.initial)
    out = []
    for cond in maneuver.expected:
        v = values[cond.quantity]
        err = float(wrap_angle(v - cond.target)) if cond.quantity.endswith("_rad") else v - cond.target
        out.append(EndCheck(cond, v, err, bool(abs(err) <= cond.tolerance)))
    return out
