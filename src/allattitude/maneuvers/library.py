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

Units: SI inside, angles in rad; names say ``_deg`` where degrees are used.  The design
numbers below (lift coefficients, nodal times) were chosen for the F-4 data of
DESIGN.md section 7 and checked by the tests in ``tests/maneuvers``: lift coefficients
stay within the aircraft's C_L limit and the load factor stays below its limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from ..errors import UnknownNameError

__all__ = [
    "TRAJECTORY_CLASSES",
    "EndCondition",
    "EndCheck",
    "Maneuver",
    "list_maneuvers",
    "get_maneuver",
    "end_quantities",
    "check_end_conditions",
    "wrap_angle",
    "wind_angles_from_quaternion",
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


def wind_angles_from_quaternion(quat: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _initial(**kw: Any) -> Any:
    from ..flight.state import InitialState

    return InitialState(**kw)


def _schedule(t_s: list[float], cl: list[float], throttle: list[float], p_dps: list[float]) -> tuple[Any, dict]:
    """Build the primary ControlSchedule from nodal points (p_w given in deg/s for readability)."""
    from ..flight.controls import ControlSchedule

    t = np.asarray(t_s, dtype=float)
    p = np.radians(np.asarray(p_dps, dtype=float))
    sched = ControlSchedule(t, np.asarray(cl, float), np.asarray(throttle, float), roll_rate_rps=p,
                            interpolation="linear")
    nodes = {"t_s": tuple(map(float, t)), "lift_coefficient": tuple(map(float, cl)),
             "throttle": tuple(map(float, throttle)), "roll_rate_dps": tuple(map(float, p_dps))}
    return sched, nodes


def _near(quantity: str, target: float, tolerance: float, description: str) -> EndCondition:
    return EndCondition(quantity, float(target), float(tolerance), description)


# --------------------------------------------------------------------------------------
# Maneuver definitions.  Numbers are design choices for the F-4 (m0 = 19 051 kg,
# S = 49.24 m^2); the comments give the load factor they correspond to.
# --------------------------------------------------------------------------------------


def _aileron_roll() -> Maneuver:
    # Level at 3 km, 220 m/s: q̄S ≈ 1.08 MN, so C_L ≈ 0.18 holds 1 g.  One full roll with a
    # trapezoidal p_w (0.5 s ramps, 180 deg/s plateau): ∫p_w dt = 360°.
    sched, nodes = _schedule(
        [0.0, 1.0, 1.5, 3.0, 3.5, 6.0],
        [0.18, 0.18, 0.18, 0.18, 0.18, 0.18],
        [0.8] * 6,
        [0.0, 0.0, 180.0, 180.0, 0.0, 0.0],
    )
    return Maneuver(
        name="aileron_roll",
        title="Horizontal (aileron) roll",
        description="Straight and level at 3 km and 220 m/s, one full 360° roll about the velocity vector "
        "(p_w ramps to 180°/s in 0.5 s, holds 1.5 s, ramps back); the lift coefficient stays at its 1 g "
        "value, so the path sags a little while the lift points sideways and down.",
        trajectory_class=1,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=220.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=0.0),
        controls=sched,
        duration_s=6.0,
        step_s=0.02,
        expected=(
            _near("bank_rad", 0.0, 2.0 * _DEG, "wings level after one full roll (within 2°)"),
            _near("heading_change_rad", 0.0, 2.0 * _DEG, "same heading as before the roll (within 2°)"),
            _near("flight_path_rad", 0.0, 5.0 * _DEG, "still nearly level (within 5°)"),
            _near("altitude_change_m", 0.0, 150.0, "altitude within 150 m of entry"),
        ),
        figures="Figs. 17–18 (quaternion histories of a horizontal roll)",
        nodes=nodes,
    )


def _roll_180() -> Maneuver:
    # Three nodal points for a p_w-controlled 180° roll (Fig. 22): 0 -> 180 deg/s -> 0 over two
    # intervals of Δt = 1 s gives ∫p_w dt = 180° and the piecewise-quadratic μ of Fig. 23.  A
    # μ-controlled method needs only two nodes (a linear μ over one interval, Fig. 24).  C_L
    # is moved from +1 g to −1 g while rolling so the aircraft ends inverted and nearly level.
    sched, nodes = _schedule(
        [0.0, 0.5, 1.5, 2.5, 5.0],
        [0.18, 0.18, 0.0, -0.18, -0.18],
        [0.8] * 5,
        [0.0, 0.0, 180.0, 0.0, 0.0],
    )
    return Maneuver(
        name="roll_180",
        title="180° roll with three nodal points",
        description="Straight and level at 3 km and 220 m/s, a half roll to inverted flight flown with the "
        "thesis's three-nodal-point roll-rate history (p_w = 0, 180°/s, 0 at t = 0.5, 1.5, 2.5 s), "
        "while the lift coefficient goes from its +1 g to its −1 g value so the aircraft stays nearly level.",
        trajectory_class=1,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=220.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=0.0),
        controls=sched,
        duration_s=5.0,
        step_s=0.02,
        expected=(
            _near("bank_rad", math.pi, 2.0 * _DEG, "inverted (|μ| = 180° within 2°)"),
            _near("heading_change_rad", 0.0, 3.0 * _DEG, "same heading (within 3°)"),
            _near("flight_path_rad", 0.0, 5.0 * _DEG, "nearly level (within 5°)"),
        ),
        figures="Figs. 22–24 (control and bank histories of a roll)",
        nodes=nodes,
    )


def _split_s() -> Maneuver:
    # Thesis: starts upside down in level flight and pulls through to level flight the other
    # way.  6 km, 160 m/s, inverted; C_L = 0.9 (≈ 2.4 g at entry; peak ≈ 4.6 g).
    sched, nodes = _schedule(
        [0.0, SPLIT_S_END_S],
        [0.9, 0.9],
        [0.3, 0.3],
        [0.0, 0.0],
    )
    return Maneuver(
        name="split_s",
        title="Split-S",
        description="Inverted straight and level at 6 km and 160 m/s, then a constant pull (C_L = 0.9, "
        "30 % throttle, p_w = 0) through the vertical dive back to level flight, right side up, on the "
        "reverse heading.  In the χ-γ-μ angles χ jumps 0→180° and μ 180°→0 at γ = −90° (Fig. 4); no roll is flown.",
        trajectory_class=2,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=6000.0, speed_mps=160.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=math.pi),
        controls=sched,
        duration_s=SPLIT_S_END_S,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", math.pi, 2.0 * _DEG, "heading reversed (within 2°)"),
            _near("bank_rad", 0.0, 2.0 * _DEG, "right side up (within 2°)"),
            _near("flight_path_rad", 0.0, 5.0 * _DEG, "level at the end (within 5°)"),
            _near("min_flight_path_rad", -math.pi / 2, 0.5 * _DEG, "passes the vertical dive"),
        ),
        figures="Figs. 4, 6–8 (Euler angles and the inertial method in a Split-S)",
        nodes=nodes,
    )


def _loop() -> Maneuver:
    # 3 km, 250 m/s, full throttle, C_L = 0.8 (≈ 6 g at entry), p_w = 0 all the way.
    sched, nodes = _schedule([0.0, LOOP_END_S], [0.8, 0.8], [1.0, 1.0], [0.0, 0.0])
    return Maneuver(
        name="loop",
        title="Loop",
        description="Wings level at 3 km and 250 m/s, full throttle, a constant pull (C_L = 0.8, p_w = 0) "
        "through 360° of pitch in the vertical plane, passing the vertical climb, the inverted top and "
        "the vertical dive, back to level flight.",
        trajectory_class=2,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=250.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=0.0),
        controls=sched,
        duration_s=LOOP_END_S,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", 0.0, 2.0 * _DEG, "entry heading (within 2°)"),
            _near("altitude_change_m", 0.0, LOOP_ALT_TOL_M, f"entry altitude (within {LOOP_ALT_TOL_M:.0f} m)"),
            _near("flight_path_rad", 0.0, 5.0 * _DEG, "level at the end (within 5°)"),
            _near("bank_rad", 0.0, 2.0 * _DEG, "wings level (within 2°)"),
            _near("max_flight_path_rad", math.pi / 2, 0.5 * _DEG, "passes the vertical climb"),
        ),
        figures="Fig. 14 (set 1 and set 2 angles for a loop)",
        nodes=nodes,
    )


def _immelmann() -> Maneuver:
    # Half loop up (C_L = 0.9, full throttle), then near the inverted top a half roll with the
    # three-nodal-point p_w history while C_L eases, then C_L for about 1 g.
    t1 = IMMELMANN_ROLL_START_S
    sched, nodes = _schedule(
        [0.0, t1, t1 + 1.0, t1 + 2.0, t1 + 5.0],
        IMMELMANN_CL,
        [1.0] * 5,
        [0.0, 0.0, 180.0, 0.0, 0.0],
    )
    return Maneuver(
        name="immelmann",
        title="Immelmann turn",
        description="Wings level at 3 km and 250 m/s, full throttle: a half loop up (C_L = 0.9, p_w = 0) "
        "through the vertical climb to inverted level flight on the reverse heading, then a half roll "
        "(p_w = 0, 180°/s, 0 over two 1-s intervals) to right side up while C_L eases to 0.1, then C_L = 0.5 for about 1 g.",
        trajectory_class=2,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=250.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=0.0),
        controls=sched,
        duration_s=t1 + 5.0,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", math.pi, 3.0 * _DEG, "heading reversed (within 3°)"),
            _near("bank_rad", 0.0, 3.0 * _DEG, "right side up (within 3°)"),
            _near("flight_path_rad", 0.0, 10.0 * _DEG, "nearly level (within 10°)"),
            _near("altitude_change_m", IMMELMANN_DH_M, 400.0, f"gains {IMMELMANN_DH_M:.0f} ± 400 m (about the loop diameter)"),
            _near("max_flight_path_rad", math.pi / 2, 0.5 * _DEG, "passes the vertical climb"),
        ),
        figures="Section IV.5 (p_w = 0 for loops and Immelmanns)",
        nodes=nodes,
    )


def _lazy_eight() -> Maneuver:
    # Fig. 21 (first part): start banked 30°, level, with a lift coefficient too high for a
    # level turn (C_L = 0.6 ≈ 2.4 g at entry against 1.15 g needed) and p_w = 0: the climbing turn
    # steepens the bank (p_w = μ̇ − χ̇ sin γ = 0 ⇒ μ̇ = χ̇ sin γ > 0) until the nose falls through.
    sched, nodes = _schedule([0.0, LAZY_EIGHT_END_S], [0.6, 0.6], [1.0, 1.0], [0.0, 0.0])
    return Maneuver(
        name="lazy_eight",
        title="Lazy Eight (first part)",
        description="Level at 3 km and 180 m/s, banked 30°, then C_L = 0.6 (too much lift for a level turn), "
        "full throttle and zero roll rate: a climbing turn whose bank steepens by itself (μ̇ = χ̇ sin γ) "
        "until the flight path tips over into the descending part (Fig. 21).",
        trajectory_class=1,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=180.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=30.0 * _DEG),
        controls=sched,
        duration_s=LAZY_EIGHT_END_S,
        step_s=0.02,
        expected=LAZY_EIGHT_EXPECTED,
        figures="Fig. 21 (quaternion and Euler angle histories for a Lazy Eight)",
        nodes=nodes,
    )


def _vertical_climb_roll() -> Maneuver:
    # Pull up (C_L = 0.7, ≈ 5.8 g at entry) to the vertical, unload (C_L = 0) and roll 90° about the velocity with
    # three p_w nodes while vertical, then pull over the top.  With no roll the exit heading would
    # be χ0 + 180° (a half loop); a roll of φ about the upward velocity turns the lift direction,
    # so the exit heading becomes χ0 + 180° − φ (φ = +90° → exit east when entering north).
    ta, tb = VCLIMB_CUT_S, VCLIMB_PULL_S
    sched, nodes = _schedule(
        [0.0, ta - 0.2, ta, ta + 0.3, ta + 1.3, ta + 2.3, tb, tb + 0.3, VCLIMB_END_S],
        [0.7, 0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.7, 0.7],
        [1.0] * 9,
        [0.0, 0.0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0, 0.0],
    )
    return Maneuver(
        name="vertical_climb_roll",
        title="Vertical climb with a 90° roll at the vertical",
        description="Wings level at 2 km and 250 m/s, full throttle: pull up (C_L = 0.7) into a vertical climb, "
        "unload (C_L = 0), roll 90° about the vertical velocity (p_w = 0, 90°/s, 0 over two 1-s intervals), "
        "then pull over the top (C_L = 0.7) and leave inverted on a heading turned by the roll angle from the "
        "no-roll exit (χ0 + 180° − 90°).",
        trajectory_class=4,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=2000.0, speed_mps=250.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=0.0),
        controls=sched,
        duration_s=VCLIMB_END_S,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", math.pi - VCLIMB_ROLL_RAD, 3.0 * _DEG,
                  "exit heading = entry + 180° − roll angle (within 3°)"),
            _near("vertical_time_s", VCLIMB_VERTICAL_S, 0.5 * VCLIMB_VERTICAL_S,
                  "stays within 2° of the vertical for a finite time"),
            _near("max_flight_path_rad", math.pi / 2, 0.5 * _DEG, "reaches the vertical climb"),
            _near("flight_path_rad", 0.0, 10.0 * _DEG, "nearly level at the end (within 10°)"),
            _near("bank_rad", math.pi, 10.0 * _DEG, "inverted at the end (within 10°)"),
        ),
        figures="Section III.4 / IV.6 (fourth class: rolls at the vertical)",
        nodes=nodes,
    )


def _vertical_roll() -> Maneuver:
    # The strict fourth class: start *exactly* vertical (γ = 90°, climbing, unloaded), roll 90°
    # about the velocity with three p_w nodes, then pull over the top.  At γ = 90° χ and μ are
    # undefined (only their difference is), so no formulation with μ as its control can even be
    # started here (thesis §III.4: the inertial method cannot start vertical at all).
    sched, nodes = _schedule(
        [0.0, 0.5, 1.5, 2.5, 3.0, 3.3, VROLL_END_S],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.7, 0.7],
        [1.0] * 7,
        [0.0, 0.0, 90.0, 0.0, 0.0, 0.0, 0.0],
    )
    return Maneuver(
        name="vertical_roll",
        title="90° roll in an exactly vertical climb",
        description="Starts exactly vertical (γ = 90°) at 3 km and 220 m/s, unloaded (C_L = 0), full throttle; "
        "rolls 90° about the vertical velocity (p_w = 0, 90°/s, 0 at t = 0.5, 1.5, 2.5 s), then pulls over the "
        "top (C_L = 0.7) and leaves inverted on heading χ0 + 180° − 90°.",
        trajectory_class=4,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=3000.0, speed_mps=220.0, heading_rad=0.0,
                         flight_path_rad=math.pi / 2, bank_rad=0.0),
        controls=sched,
        duration_s=VROLL_END_S,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", math.pi - VCLIMB_ROLL_RAD, 3.0 * _DEG,
                  "exit heading = entry + 180° − roll angle (within 3°)"),
            _near("flight_path_rad", 0.0, 10.0 * _DEG, "nearly level at the end (within 10°)"),
            _near("bank_rad", math.pi, 10.0 * _DEG, "inverted at the end (within 10°)"),
        ),
        figures="§III.4 / §IV.6 (fourth class, started in the vertical)",
        nodes=nodes,
    )


def _vertical_dive() -> Maneuver:
    # From inverted level flight pull down (C_L = 0.9) to a vertical dive, unload and hold it at
    # idle, then pull out (C_L = 0.5) right side up on the reverse heading.
    ta, tb = VDIVE_CUT_S, VDIVE_PULL_S
    sched, nodes = _schedule(
        [0.0, ta - 0.2, ta, tb, tb + 0.3, VDIVE_END_S],
        [0.9, 0.9, 0.0, 0.0, 0.5, 0.5],
        [0.0] * 6,
        [0.0] * 6,
    )
    return Maneuver(
        name="vertical_dive",
        title="Vertical dive",
        description="Inverted level at 7 km and 150 m/s, idle: pull (C_L = 0.9) into a vertical dive, unload "
        "(C_L = 0) and dive vertically for a few seconds, then pull out (C_L = 0.5) to level flight right "
        "side up on the reverse heading.",
        trajectory_class=3,
        initial=_initial(x_m=0.0, y_m=0.0, h_m=7000.0, speed_mps=150.0, heading_rad=0.0,
                         flight_path_rad=0.0, bank_rad=math.pi),
        controls=sched,
        duration_s=VDIVE_END_S,
        step_s=0.02,
        expected=(
            _near("heading_change_rad", math.pi, 3.0 * _DEG, "heading reversed (within 3°)"),
            _near("bank_rad", 0.0, 3.0 * _DEG, "right side up (within 3°)"),
            _near("vertical_time_s", VDIVE_VERTICAL_S, 0.5 * VDIVE_VERTICAL_S,
                  "stays within 2° of the vertical for a finite time"),
            _near("flight_path_rad", 0.0, 10.0 * _DEG, "nearly level at the end (within 10°)"),
        ),
        figures="Section III (third-class trajectories: vertical dives)",
        nodes=nodes,
    )


# Tuned nodal times (from design runs with the quaternion formulation; see tests/maneuvers).
SPLIT_S_END_S = 18.3
LOOP_END_S = 35.0
LOOP_ALT_TOL_M = 50.0
IMMELMANN_ROLL_START_S = 15.5
IMMELMANN_DH_M = 1900.0
IMMELMANN_CL = [0.9, 0.9, 0.1, 0.5, 0.5]
VCLIMB_CUT_S = 8.89
VCLIMB_PULL_S = 11.9
VCLIMB_END_S = 22.3
VCLIMB_ROLL_RAD = math.pi / 2
VCLIMB_VERTICAL_S = 3.5
VROLL_END_S = 12.5
VDIVE_CUT_S = 10.21
VDIVE_PULL_S = 13.2
VDIVE_END_S = 27.5
VDIVE_VERTICAL_S = 3.0
LAZY_EIGHT_END_S = 32.0
LAZY_EIGHT_EXPECTED = (
    _near("max_flight_path_rad", 40.0 * _DEG, 20.0 * _DEG, "climbs first: peak γ between 20° and 60°"),
    _near("bank_rad", 95.0 * _DEG, 35.0 * _DEG, "the bank has steepened by itself with p_w = 0 (60°–130°)"),
    _near("heading_change_rad", math.pi, 20.0 * _DEG, "turned through about 180° (one lobe of the eight)"),
    _near("flight_path_rad", -20.0 * _DEG, 20.0 * _DEG, "descending part reached (γ between −40° and 0°)"),
)

_BUILDERS: dict[str, Callable[[], Maneuver]] = {
    "aileron_roll": _aileron_roll,
    "roll_180": _roll_180,
    "split_s": _split_s,
    "loop": _loop,
    "immelmann": _immelmann,
    "lazy_eight": _lazy_eight,
    "vertical_climb_roll": _vertical_climb_roll,
    "vertical_roll": _vertical_roll,
    "vertical_dive": _vertical_dive,
}


def list_maneuvers() -> list[str]:
    """Names of the maneuvers in the library, in presentation order."""
    return list(_BUILDERS)


@lru_cache(maxsize=None)
def get_maneuver(name: str) -> Maneuver:
    """The maneuver called ``name``.

    Raises
    ------
    UnknownNameError
        If ``name`` is not in :func:`list_maneuvers` (the message lists the valid names).
    """
    if not isinstance(name, str) or name not in _BUILDERS:
        raise UnknownNameError(f"maneuver: unknown maneuver {name!r}; valid: {', '.join(list_maneuvers())}")
    return _BUILDERS[name]()


# --------------------------------------------------------------------------------------
# End conditions
# --------------------------------------------------------------------------------------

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
