"""The study's fixed set-up: methods, integrators, steps, options, Table 1, variants, thresholds."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

#: the three methods compared by the study, its two integrators and its two steps [s]
STUDY_METHODS = ("quaternion", "dcm", "dual_euler")
STUDY_INTEGRATORS = ("ab2", "rk4")
STUDY_STEPS_S = (0.01, 0.05)

#: options that reproduce the study's set-up (k = 10; eq. 5 cofactor orthogonalization;
#: switch-over at |θ| = π/4, which with the continued pitch is the study's ±π/4, ±3π/4)
STUDY_OPTIONS: dict[str, dict[str, Any]] = {
    "quaternion": {"k": 10.0},
    "dcm": {"orthogonalize": "cofactor"},
    "dual_euler": {"switch_to_reversed_rad": math.pi / 4, "switch_to_ordinary_rad": math.pi / 4},
    "euler321": {},
}

#: the study's Table 1: relative time consumption at h = 0.01 s (quaternion AB-2 = 1)
STUDY_TABLE1 = {
    "ab2": {"quaternion": 1.0, "dual_euler": 1.22, "dcm": 1.11},
    "rk4": {"quaternion": 1.82, "dual_euler": 2.55, "dcm": 2.03},
}

#: classical (additive) integrators and the quaternion-only geometric ones
CLASSICAL_INTEGRATORS = ("euler", "rk2", "heun", "rk4", "ab2", "ab3", "ab4", "ab5")
GEOMETRIC_INTEGRATORS = ("buss1", "buss2", "rkmk4", "magnus4", "local_linearization")
ALL_METHODS = ("quaternion", "dcm", "dual_euler", "euler321")

#: switch-over thresholds [deg] of the switch-over-angle study (both directions equal);
#: 45° is the study's recommendation, the ends approach the two sets' singular points
#: (reversed set at θ = 0, ordinary set at |θ| = 90°)
SWITCHOVER_DEG = (5.0, 10.0, 15.0, 20.0, 30.0, 37.5, 45.0, 52.5, 60.0, 70.0, 75.0, 80.0, 85.0, 88.0, 89.0)

#: variants beyond the method/integrator pairs: the constraint-suppression question of the
#: study's conclusion (quaternion without kλ, or renormalized) and the other DCM corrections
VARIANTS: tuple[tuple[str, dict[str, Any], tuple[str, ...]], ...] = (
    ("quaternion", {"k": 0.0}, STUDY_INTEGRATORS),
    ("quaternion", {"k": 10.0, "renormalize": "every_step"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "none"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "cofactor_literal"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "first_order"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "polar"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "gram_schmidt"}, STUDY_INTEGRATORS),
    # the study does not say how AB-2 was started; the library's default is an RK-4 start
    # (also after every dual-Euler set switch); an Euler start shows how much that matters
    ("quaternion", {"k": 10.0, "startup": "euler"}, ("ab2",)),
    ("dcm", {"orthogonalize": "cofactor", "startup": "euler"}, ("ab2",)),
    ("dual_euler", {"switch_to_reversed_rad": math.pi / 4, "switch_to_ordinary_rad": math.pi / 4, "startup": "euler"},
     ("ab2",)),
)

_ANGLES = ("pitch", "yaw", "roll")  # keys; euler columns are (yaw, pitch, roll)
_EULER_COL = {"yaw": 0, "pitch": 1, "roll": 2}

#: ``progress(done, total, label)``, called as work completes
ProgressFn = Callable[[int, int, str], None]

# Longest horizon run_study accepts [s]: the 0.01 s reference and the per-run series are kept
# in memory, so an absurd horizon would fail by memory exhaustion instead of a clear error.
MAX_DURATION_S = 3600.0
