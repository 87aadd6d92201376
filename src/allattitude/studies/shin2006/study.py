"""``run_study``: reference, runs, timing, switch-over sweep, claims, files -- in that order."""

from __future__ import annotations

import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..._jsonutil import to_jsonable as _jsonable
from ...errors import AllAttitudeError, InputError
from ._util import _attitude_error, _f
from .claims import ClaimContext, evaluate_claims
from .config import (
    MAX_DURATION_S,
    STUDY_INTEGRATORS,
    STUDY_METHODS,
    STUDY_OPTIONS,
    STUDY_STEPS_S,
    SWITCHOVER_DEG,
    ProgressFn,
)
from .reference import _position_floor, _reference
from .runs import (
    _evaluate,
    _propagate,
    _run_id,
    _specs,
    _switchover,
    _table1,
    _time_specs,
)
from .schema import validate_result
from .writers import _write_tables, write_result

__all__ = ["run_study"]


def run_study(out_dir: str | Path, duration_s: float = 10.0, quick: bool = False,
              progress: ProgressFn | None = None) -> dict[str, Any]:
    """Run the 2006 study and write its JSON and tables into ``out_dir`` (figures: the caller draws them).

    The returned result carries ``figure_data`` for
    :func:`allattitude.report.shin2006_figures.draw_study`, which draws the figures and records
    their names in ``shin2006.json`` (the CLI and the report do).

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if missing; must not be an existing file).
    duration_s : float
        Horizon [s]; the study's is 10 s.  Must be a multiple of 0.05 s.  Shorter horizons are
        for tests: claims that need events after the horizon are reported as not testable.
    quick : bool
        Fewer timing rounds and steps, fewer switch-over thresholds (for tests and quick
        reports); the accuracy runs are the same.
    progress : callable, optional
        ``progress(done, total, label)`` called as work completes (the CLI drives a rich bar).

    Returns
    -------
    dict
        The content written to ``out_dir/shin2006.json``.

    Raises
    ------
    StepSizeError
        ``duration_s`` not positive, not finite, not a multiple of 0.05 s or above
        ``MAX_DURATION_S``.
    InputError
        ``out_dir`` exists and is not a directory, or cannot be created.
    """
    from ..._validate import positive_float
    from ...errors import StepSizeError

    t_start = time.perf_counter()
    duration_s = positive_float(duration_s, "duration_s", StepSizeError)
    nbig = duration_s / max(STUDY_STEPS_S)
    if abs(nbig - round(nbig)) > 1e-9 * max(1.0, nbig) or round(nbig) < 1:
        raise StepSizeError(f"duration_s: {duration_s:g} s is not a multiple of the study's step 0.05 s")
    if duration_s > MAX_DURATION_S:  # the reference grid and the stored series grow with it
        raise StepSizeError(f"duration_s: {duration_s:g} s is longer than the study's limit {MAX_DURATION_S:g} s")
    duration_s = round(nbig) * max(STUDY_STEPS_S)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir: {str(out)!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"out_dir: cannot create {str(out)!r} ({exc.strerror or exc})") from None

    specs = _specs(quick)
    thresholds = SWITCHOVER_DEG if not quick else (10.0, 30.0, 45.0, 60.0, 85.0)
    rounds = 3 if quick else 7
    timing_steps = 10_000 if quick else 100_000
    total = len(specs) + rounds + len(thresholds) * len(STUDY_INTEGRATORS) * len(STUDY_STEPS_S) + 2
    done = 0

    # reference on the finest grid that contains every step used (0.01 divides 0.05)
    t0 = time.perf_counter()
    ref = _reference(duration_s, min(STUDY_STEPS_S))
    ref_seconds = time.perf_counter() - t0
    done += 1
    if progress:
        progress(done, total, "reference")

    ref.info["position_quadrature_floor_m"] = _position_floor(ref)

    runs: list[dict[str, Any]] = []
    series: dict[str, dict[str, np.ndarray]] = {}
    for s in specs:
        rec, ser = _evaluate(s, duration_s, ref)
        runs.append(rec)
        if ser is not None:
            series[s.id] = ser
        done += 1
        if progress:
            progress(done, total, f"accuracy: {s.id}")

    timed, done = _time_specs([s for s, r in zip(specs, runs) if r["status"] in ("ok", "stopped")],
                              timing_steps, rounds, progress, done, total)
    base = timed.get(_run_id("quaternion", "ab2", 0.01, STUDY_OPTIONS["quaternion"], "study_matrix"))
    for r in runs:
        tm = timed.get(r["id"])
        if tm:
            r["ns_per_step"] = tm["ns_per_step"]
            r["ns_per_step_median"] = tm["ns_per_step_median"]
            r["timing_steps"] = tm["timing_steps"]
            r["relative_cost"] = tm["ns_per_step"] / base["ns_per_step"] if base else None
            if tm["timing_steps"] < timing_steps:
                r["timing_note"] = (f"the timed run stopped after {tm['timing_steps']} of {timing_steps} steps "
                                    "(singularity or divergence); short runs are dominated by the per-call cost")

    switch_rows, done = _switchover(duration_s, ref, progress, done, total, thresholds)

    # RK-4 "assumed exact" reference of the study vs ours: how far is a fine RK-4 solution?
    rk_ref_check = None
    try:
        rk = _propagate(duration_s, 0.001, "quaternion", "rk4", {"k": 0.0})
        qr, _, _ = ref.on(np.asarray(rk.t)[::10], 0.01)
        rk_ref_check = {"method": "quaternion", "integrator": "rk4", "step_s": 0.001, "k": 0.0,
                        "max_attitude_error_vs_ours_rad": _f(_attitude_error(np.asarray(rk.quat)[::10], qr).max())}
    except AllAttitudeError as exc:  # pragma: no cover - reported, not fatal
        rk_ref_check = {"error": str(exc)}
    done += 1
    if progress:
        progress(done, total, "reference check")

    table1 = _table1(runs)
    claims = evaluate_claims(ClaimContext(runs, series, table1, switch_rows, duration_s,
                                          float(np.max(np.abs(ref.euler[:, 1])))))

    tables = _write_tables(out, table1, switch_rows, runs)

    import numba
    import scipy

    result: dict[str, Any] = {
        "study": "shin2006",
        "title": "A Comparison Study of Real-Time Solution to All-Attitude Angles of an Aircraft (Shin, Lee & Yoon, 2006)",
        "config": {
            "duration_s": duration_s, "quick": bool(quick), "profile": "shin2006: P = (pi/4) sin(pi t), Q = pi, R = -P [rad/s]",
            "initial_attitude": "level (q0 = identity)", "study_methods": list(STUDY_METHODS),
            "study_integrators": list(STUDY_INTEGRATORS), "study_steps_s": list(STUDY_STEPS_S),
            "study_options": STUDY_OPTIONS, "timing_steps": timing_steps, "timing_rounds": rounds,
            "switchover_thresholds_deg": list(thresholds),
        },
        "reference": {
            "ours": {**ref.info, "grid_step_s": min(STUDY_STEPS_S),
                     "seconds": ref_seconds},
            "study": "RK-4 solution 'assumed to be exact' (step size not stated in the paper)",
            "rk4_h0.001_vs_ours": rk_ref_check,
        },
        "runs": runs,
        "table1": table1,
        "switchover": switch_rows,
        "claims": claims,
        "files": {"figures": [], "tables": tables},  # figures: drawn by report.shin2006_figures.draw_study
        "notes": [
            "Errors are judged by the attitude error angle (rotation angle between computed and reference attitude); "
            "Euler-angle errors are wrapped to (-pi, pi] and blow up near theta = +-pi/2 even when the attitude is right.",
            "The study's DCM pitch 'errors' near t = 6 s come from MATLAB assigning 0 when asin(-a13) fails (|a13| > 1); "
            "we record failure events (time, reason) and report the would-be MATLAB error as evidence only.",
            "The study used an RK-4 solution 'assumed exact' as reference; ours is the library's DOP853 reference "
            "(see 'reference'); the RK-4 h = 0.001 s solution's distance from it is reported.",
            "Timings: every configuration is timed through allattitude.propagate (compiled kernels) over "
            f"{timing_steps} steps, round-robin over {rounds} rounds, minimum kept; ns_per_step_median shows the noise.",
            "Position errors: the propagator integrates position on its output grid after the run; "
            "reference.ours.position_quadrature_floor_m is the error that quadrature alone gives with the exact "
            "attitude at each step (position errors near it carry no information about the method).",
            "Claim criteria are fixed in the code (each claim's 'criterion'); no parameter was tuned to make a claim hold.",
        ],
        "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                    "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                    "numba": numba.__version__},
        "seconds": None,
    }
    result["seconds"] = time.perf_counter() - t_start
    result = _jsonable(result)
    validate_result(result)
    write_result(out, result)
    # the data the figures need (not in the JSON): allattitude.report.shin2006_figures.draw_study draws them
    result["figure_data"] = {"series": series, "runs": runs, "switch_rows": switch_rows,
                             "methods": STUDY_METHODS, "steps_s": STUDY_STEPS_S}
    return result
