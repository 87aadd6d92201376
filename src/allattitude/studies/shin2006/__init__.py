"""The 2006 comparison study of real-time all-attitude solutions, reproduced.

Seed: ``shared/seeds/000_9b9501d3b51498d6.txt`` (Shin, Lee & Yoon 2006).  The study drives a
"non-aerodynamic 6-DOF rigid body" with the body rates of its eq. (9),
P = (π/4) sin πt, Q = π, R = −P [rad/s], from level attitude, for 10 s, and compares the
quaternion method (eq. 2 with constraint gain k = 10), the direction-cosine method (eq. 4 with
the cofactor orthogonalization of eq. 5) and the dual Euler method (eqs. 7–8, switch-over at
θ = ±π/4, ±3π/4) under AB-2 and RK-4 at h = 0.01 s and 0.05 s.

:func:`run_study` runs that matrix plus every other method/integrator pair of the library at
both steps (and a few option variants), measures errors against a high-accuracy reference,
times every run with the compiled kernels through the public :func:`allattitude.propagate`,
and writes

* ``shin2006.json`` — every run, Table 1 (ours beside the study's), the switch-over-angle
  study, and the ``claims`` list (each conclusion of the study, ``reproduced`` true/false,
  with the numbers behind it);
* ``fig1_pitch_h0.01.png`` … ``fig6_roll_h0.05.png`` — the study's Figs. 1–6 (Euler-angle
  errors vs time, three methods, AB-2), plus the attitude-error-angle and switch-over figures;
* ``table1.md`` / ``table1.html``, ``switchover.md`` and ``runs.csv``.

Differences from the study (recorded in the JSON ``notes``):

* Reference: the study used an RK-4 solution "assumed to be exact" (step not stated); ours
  is the library's DOP853 reference at tight tolerance on the quaternion equations.  We also
  report how far an RK-4 h = 0.001 s solution is from it.
* The study's DCM "errors" near t ≈ 6 s come from MATLAB assigning 0 when asin(−a13) fails
  (|a13| > 1).  The library records a failure event (time, reason) instead; we report the
  events and, as evidence only, the pitch error MATLAB's zero would have produced.
* Errors are judged primarily by the attitude error angle (rotation angle between computed and
  reference attitude); Euler-angle errors (wrapped to (−π, π]) are reported as in the study,
  but they blow up near θ = ±π/2 even when the attitude is right.

Claim criteria are fixed in :mod:`.claims` before looking at any result; nothing is tuned.

Modules: :mod:`.config` (the study's set-up), :mod:`.reference` (the high-accuracy truth),
:mod:`.runs` (one accuracy run per configuration, timing, the switch-over sweep, Table 1),
:mod:`.claims` (one function per conclusion, :data:`~.claims.CLAIMS`), :mod:`.writers`
(JSON and tables), :mod:`.schema` (:func:`validate_result`) and :mod:`.study` (:func:`run_study`).
"""


from __future__ import annotations

from ._util import _attitude_error, _f, _unit, _wrap
from .claims import CLAIMS, ClaimContext, evaluate_claims
from .config import (
    ALL_METHODS,
    CLASSICAL_INTEGRATORS,
    GEOMETRIC_INTEGRATORS,
    MAX_DURATION_S,
    STUDY_INTEGRATORS,
    STUDY_METHODS,
    STUDY_OPTIONS,
    STUDY_STEPS_S,
    STUDY_TABLE1,
    SWITCHOVER_DEG,
    VARIANTS,
    ProgressFn,
)
from .schema import validate_result
from .study import run_study
from .writers import write_result

__all__ = [
    "STUDY_INTEGRATORS",
    "STUDY_METHODS",
    "STUDY_OPTIONS",
    "STUDY_STEPS_S",
    "STUDY_TABLE1",
    "SWITCHOVER_DEG",
    "run_study",
    "validate_result",
]

# importable from here as before the split (not part of __all__)
_REEXPORTED = (_attitude_error, _f, _unit, _wrap, CLAIMS, ClaimContext, evaluate_claims, ALL_METHODS,
               CLASSICAL_INTEGRATORS, GEOMETRIC_INTEGRATORS, MAX_DURATION_S, VARIANTS, ProgressFn, write_result)
