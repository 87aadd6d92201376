"""Named aerobatic maneuvers for the default aircraft and the formulation capability matrix.

The library (:mod:`.library`) gives each maneuver an initial state, a nodal-point control
history, a duration, its trajectory class in the sense of the 1982 thesis, and the end
conditions it is expected to reach.  :mod:`.matrix` flies every formulation through every
maneuver and reproduces the thesis's numerical findings.  ``run_matrix`` is imported
lazily so that ``import allattitude.maneuvers`` stays cheap.
"""

from __future__ import annotations

from typing import Any

from .library import (
    TRAJECTORY_CLASSES,
    EndCondition,
    EndCheck,
    Maneuver,
    check_end_conditions,
    end_quantities,
    get_maneuver,
    list_maneuvers,
)

__all__ = [
    "TRAJECTORY_CLASSES",
    "EndCondition",
    "EndCheck",
    "Maneuver",
    "check_end_conditions",
    "end_quantities",
    "get_maneuver",
    "list_maneuvers",
    "run_matrix",
]


def run_matrix(out_dir: Any, quick: bool = False) -> dict:
    """Run the capability matrix (see :func:`allattitude.maneuvers.matrix.run_matrix`)."""
    from .matrix import run_matrix as _run

    return _run(out_dir, quick=quick)
