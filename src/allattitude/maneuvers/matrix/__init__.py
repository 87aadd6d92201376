"""Capability matrix: every formulation × every maneuver, and the thesis's findings, measured.

``run_matrix(out_dir, quick=False)`` flies each formulation of :mod:`allattitude.flight`
through each maneuver of :mod:`allattitude.maneuvers.library` at the maneuver's fixed step
(RK4) and compares it with a tight quaternion reference run of the same maneuver:

* reference: quaternion formulation (4.53), RK4, normalized, step = maneuver step / 2
  (``REFERENCE_DIVISOR``); its own error is estimated against a run at half that step and
  reported (``reference_error``);
* metric, over the common time of run and reference: the maximum position difference
  |r_run − r_ref| (m) and the maximum wind-axes attitude difference, the rotation angle of
  C_run·C_refᵀ (deg; sign-safe for q and −q, valid at the vertical where Euler-angle
  differences are meaningless);
* a cell is ``agrees`` when the run completed its full duration with
  max position difference ≤ ``POSITION_TOL_M`` and max attitude difference ≤
  ``ATTITUDE_TOL_DEG``; ``disagrees`` when it completed but is outside the tolerance;
  ``failed`` when the formulation ended early (its reason and time are recorded).

μ-controlled formulations fly the maneuver's derived dummy-control history μ*
(:mod:`allattitude.maneuvers.bank`), the quaternion its nodal p_w history.

The thesis findings (seed 001: Figs. 6–7, 9–11, 17–18, 21, 22–24, 25 and the fourth-class
statement of §III.4 / §IV.6) are measured by the ``finding_*`` functions and written with
the matrix to ``matrix.json`` and ``matrix.md`` (plus PNG figures) in ``out_dir``.

Modules: :mod:`.cells` (one formulation through one maneuver, compared with the reference;
the tolerances), :mod:`.findings` (the thesis's findings, measured), :mod:`.render` (the
markdown tables) and :mod:`.run` (:func:`run_matrix`, :func:`validate_matrix_result`).
"""

from __future__ import annotations

from ..bank import controls_for
from .cells import (
    ATTITUDE_TOL_DEG,
    MAX_STEPS_FACTOR,
    POSITION_TOL_M,
    REFERENCE_DIVISOR,
    attitude_difference_rad,
    compare_to_reference,
    explain_disagreement,
    quat_from_wind_angles,
    run_cell,
)
from .findings import (
    BREAKAWAY_INTERVAL_S,
    BREAKAWAY_START_DEG,
    FigureSpec,
    finding_epsilon_vs_attitude_step,
    finding_fourth_class,
    finding_inertial_stall,
    finding_lazy_eight,
    finding_linear_bank_breakaway,
    finding_positive_quaternion,
    finding_roll_nodal_points,
)
from .render import matrix_markdown, md_cell
from .run import (
    QUICK_MANEUVERS,
    QUICK_STEP_SCALE,
    REFERENCE_CHECK_MANEUVER,
    run_matrix,
    validate_matrix_result,
)

__all__ = [
    "ATTITUDE_TOL_DEG",
    "POSITION_TOL_M",
    "REFERENCE_DIVISOR",
    "attitude_difference_rad",
    "compare_to_reference",
    "explain_disagreement",
    "finding_epsilon_vs_attitude_step",
    "finding_fourth_class",
    "finding_inertial_stall",
    "finding_lazy_eight",
    "finding_linear_bank_breakaway",
    "finding_positive_quaternion",
    "finding_roll_nodal_points",
    "matrix_markdown",
    "quat_from_wind_angles",
    "run_cell",
    "run_matrix",
    "validate_matrix_result",
]

# importable from here as before the split (not part of __all__)
_REEXPORTED = (controls_for, MAX_STEPS_FACTOR, BREAKAWAY_INTERVAL_S, BREAKAWAY_START_DEG, FigureSpec, md_cell,
               QUICK_MANEUVERS, QUICK_STEP_SCALE, REFERENCE_CHECK_MANEUVER)
