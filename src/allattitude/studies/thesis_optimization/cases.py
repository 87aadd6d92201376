"""The study's cases, formulations and names (what is run; :mod:`.study` runs it)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["CASES", "COLLOCATION_FORMULATIONS", "COLLOCATION_MAX_ITER", "Case", "MANEUVER", "MU_ALL_THE_WAY", "NEAR", "NODE_SERIES",
           "NODE_SERIES_FORMULATIONS", "RUN_ITERATIONS", "RUN_MAX_TIME_S", "SERIES", "STUDY_FORMULATIONS",
           "THESIS_NAMES", "cases"]

#: Formulations tried on every case, in the order of the thesis.
STUDY_FORMULATIONS = ("euler", "regularized", "inertial", "two_system", "two_system_rpy", "two_system_phi",
                      "vertical_plane", "quaternion")
#: The thesis's name of each formulation.
THESIS_NAMES = {"euler": "usual equations (2.16)", "regularized": "cos(gamma) time transformation (2.17-2.19)",
                "inertial": "method 1: inertial acceleration, dummy control",
                "two_system": "method 2: two-system, yaw-pitch-roll set 2, mu by (3.34), dummy control",
                "two_system_rpy": "method 3: two-system, roll-pitch-yaw set 2 (p_w = 0), dummy control",
                "two_system_phi": "method 4: two-system, phi as the set-2 control, dummy control",
                "vertical_plane": "vertical plane (III.3)", "quaternion": "quaternion, roll rate as control (IV)"}
#: The mu-controlled formulations that keep mu as the control all the way (thesis V: none can fly
#: a roll at the vertical).
MU_ALL_THE_WAY = ("euler", "regularized", "inertial", "two_system", "two_system_rpy", "vertical_plane")
#: Collocation takes single-set time formulations.
COLLOCATION_FORMULATIONS = ("euler", "vertical_plane", "quaternion")


@dataclass(frozen=True)
class Case:
    key: str
    trajectory_class: str
    build: Callable[[], Any]
    nodes: int = 11
    steps: int = 200
    #: formulations started also from the problem's own default guess (claim d)
    default_guess_formulations: tuple[str, ...] = ()
    #: (description, builder) of a neighbouring problem whose collocation optimum is a second,
    #: not-optimal guess for every formulation (starting at the optimum itself is the easy test)
    neighbour: tuple[str, Callable[[], Any]] | None = None
    #: the library maneuver a pilot would fly for the case (its name, or a guess string
    #: "maneuver:NAME" / "scenario:FILE.toml"): its flight from the case's initial state
    #: (:mod:`allattitude.optimize.maneuver_guess`) is a third start for every formulation
    maneuver: str | None = None


def cases() -> list[Case]:
    from ...optimize.registry import get_problem, split_s, vertical_roll, zoom_climb

    return [Case("min-time-climb", "first", lambda: get_problem("min-time-climb"), nodes=11, steps=200),
            Case("split-s", "second", lambda: get_problem("split-s"), nodes=11,
                 default_guess_formulations=("inertial", "two_system_phi"),
                 neighbour=("the Split-S at 170 m/s", lambda: split_s(170.0)), maneuver="split_s"),
            Case("zoom-climb", "third (near-vertical)", lambda: get_problem("zoom-climb"), nodes=11,
                 neighbour=("the zoom from 320 m/s", lambda: zoom_climb(320.0)), maneuver="loop"),
            # 17 nodal points: with 9 the roll at the vertical cannot be represented (docs/optimization.md)
            Case("vertical-roll", "fourth", lambda: get_problem("vertical-roll"), nodes=17,
                 default_guess_formulations=("quaternion", "two_system_phi"),
                 neighbour=("the vertical roll to 60 deg", lambda: vertical_roll(60.0)),
                 maneuver="vertical_climb_roll")]




#: the default study's cases (a function: building a problem imports the optimizer)
CASES = cases
#: claim (f): nodal points per control, on the reversal at 200 m/s (one roll in, one out)
NODE_SERIES = (4, 6, 8, 11)
NODE_SERIES_FORMULATIONS = ("euler", "quaternion")
#: Every optimization's wall-time budget (s; the claims count the runs stopped by it).  Its
#: iteration budget is the solver's: the problem's max_iter per IPOPT solve, at most 500 SLSQP
#: iterations per penalty weight (optimize.solve).
RUN_MAX_TIME_S = 40.0
#: The collocation runs' IPOPT iteration budget per solve (at most the problem's own max_iter):
#: the collocation optima the study uses take at most 119 iterations in all (mesh refinements
#: included); the euler formulation through the vertical (split-s, vertical-roll), which cannot
#: converge there, ran 669 and 881 iterations into the 40 s wall budget.  An iteration budget
#: stops those the same way on any machine load, in about a third of that time.
COLLOCATION_MAX_ITER = 300
RUN_ITERATIONS = (f"collocation: min(the problem's max_iter, {COLLOCATION_MAX_ITER}) per IPOPT solve; shooting: at "
                  "most 500 SLSQP iterations per penalty weight")
#: the case name of the claim-(f) series
SERIES = "reversal-200-node-series"
#: the guess name of shooting runs started from a neighbouring problem's optimum
NEAR = "neighbouring optimum"
#: the guess name of shooting runs started from the case's flown library maneuver (Case.maneuver)
MANEUVER = "flown maneuver"
