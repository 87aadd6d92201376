"""``run_matrix``: every formulation through every maneuver, the findings, ``matrix.json`` and ``matrix.md``."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

from ..._jsonutil import to_jsonable as _jsonable
from ...errors import InputError
from ..library import check_end_conditions, get_maneuver, list_maneuvers
from .cells import (
    ATTITUDE_TOL_DEG,
    POSITION_TOL_M,
    REFERENCE_DIVISOR,
    _cached_reference,
    compare_to_reference,
    run_cell,
)
from .findings import (
    _safe_finding,
    finding_epsilon_vs_attitude_step,
    finding_fourth_class,
    finding_inertial_stall,
    finding_lazy_eight,
    finding_linear_bank_breakaway,
    finding_positive_quaternion,
    finding_roll_nodal_points,
)
from .render import matrix_markdown

__all__ = ["QUICK_MANEUVERS", "QUICK_STEP_SCALE", "REFERENCE_CHECK_MANEUVER", "run_matrix", "validate_matrix_result"]

#: Maneuvers flown in quick mode, and the factor applied to their steps there.
QUICK_MANEUVERS = ("aileron_roll", "split_s")
QUICK_STEP_SCALE = 2.5
#: The maneuver whose reference is also checked against a run at half the reference step.
REFERENCE_CHECK_MANEUVER = "vertical_climb_roll"


def validate_matrix_result(d: Any) -> None:
    """Check the structure of a ``run_matrix`` result (or its JSON); raise InputError on the first problem."""
    def need(cond: bool, what: str) -> None:
        if not cond:
            raise InputError(f"matrix result: {what}")

    need(isinstance(d, dict), "not a mapping")
    for k in ("formulations", "maneuvers", "cells", "findings", "tolerance", "reference", "quick", "seconds"):
        need(k in d, f"missing key {k!r}")
    need(isinstance(d["formulations"], list) and bool(d["formulations"]), "formulations must be a non-empty list")
    need(isinstance(d["maneuvers"], list) and bool(d["maneuvers"]), "maneuvers must be a non-empty list")
    need(set(d["tolerance"]) >= {"position_m", "attitude_deg"}, "tolerance needs position_m and attitude_deg")
    pairs = {(c.get("maneuver"), c.get("formulation")) for c in d["cells"]}
    need(pairs == {(m, f) for m in d["maneuvers"] for f in d["formulations"]}, "cells must cover every maneuver × formulation once")
    need(len(d["cells"]) == len(pairs), "duplicate cells")
    for c in d["cells"]:
        need(c.get("status") in ("agrees", "disagrees", "failed"), f"bad status in cell {c.get('maneuver')}/{c.get('formulation')}")
        need(isinstance(c.get("reason", ""), str), "reason must be a string")
        if c["status"] == "failed":
            need(isinstance(c.get("failure_time_s"), (int, float)), "failed cell needs failure_time_s")
            continue
        for k in ("max_position_m", "max_attitude_deg"):
            need(isinstance(c.get(k), (int, float)) and math.isfinite(c[k]), f"cell needs finite {k}")
        if c["status"] == "disagrees":
            need(isinstance(c.get("explanation"), str) and c["explanation"] != "",
                 f"disagreeing cell {c.get('maneuver')}/{c.get('formulation')} needs an explanation")
    need(isinstance(d["findings"], list), "findings must be a list")
    for fd in d["findings"]:
        for k in ("name", "claim", "reproduced", "evidence"):
            need(k in fd, f"finding missing {k!r}")


def run_matrix(out_dir: str | Path, quick: bool = False) -> dict[str, Any]:
    """Run the capability matrix and the thesis findings; write ``matrix.json``, ``matrix.md`` and PNGs.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if missing).
    quick : bool
        Only the maneuvers in :data:`QUICK_MANEUVERS` and a shorter ε sweep (for tests).

    Returns
    -------
    dict
        ``formulations``, ``maneuvers``, ``cells`` (one per pair: status ``agrees`` /
        ``disagrees`` / ``failed``, reason, failure time, max position and attitude
        differences), ``findings`` (name, figure, claim, reproduced, evidence, data),
        ``tolerance``, ``reference``, ``quick``, ``seconds`` (all written to ``matrix.json``),
        and ``figures``: the :class:`FigureSpec` list the findings want drawn (not in the
        JSON; :func:`allattitude.report.flight_figures.draw_figures` draws them -- computing
        code never imports ``report/``).
    """
    from ...flight.simulate import list_formulations

    t_start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    formulations = list(list_formulations())
    maneuvers = [n for n in list_maneuvers() if (not quick or n in QUICK_MANEUVERS)]
    cells = []
    ref_err = {}
    scale = QUICK_STEP_SCALE if quick else 1.0
    for mn in maneuvers:
        m = get_maneuver(mn)
        h = m.step_s * scale
        h_ref = h / REFERENCE_DIVISOR
        ref = _cached_reference(mn, h_ref)
        if not quick and mn == REFERENCE_CHECK_MANEUVER:
            ref_err[mn] = compare_to_reference(ref, _cached_reference(mn, h_ref / 2))
        checks = check_end_conditions(m, ref)
        for f in formulations:
            c = run_cell(f, mn, ref, step_s=h, reference_step_s=h_ref)
            if f == "quaternion":
                c["end_checks"] = [ch.as_dict() for ch in checks]
            cells.append(c)
    skipped = {"reproduced": "not run (quick mode)", "evidence": "run without --quick", "data": {}}
    findings = [
        _safe_finding(finding_inertial_stall, out) if not quick else
        {"name": "inertial_unmodified_stall", "figure": "Figs. 6–7", "claim": "see the full matrix", **skipped},
        _safe_finding(finding_linear_bank_breakaway, out) if not quick else
        {"name": "linear_bank_breakaway", "figure": "Figs. 9–11", "claim": "see the full matrix", **skipped},
        _safe_finding(finding_positive_quaternion, out),
        _safe_finding(finding_epsilon_vs_attitude_step, out, quick=quick),
        _safe_finding(finding_roll_nodal_points, out),
        _safe_finding(finding_lazy_eight, out) if not quick else
        {"name": "lazy_eight_bank", "figure": "Fig. 21", "claim": "see the full matrix", **skipped},
        finding_fourth_class(cells),
    ]
    result = {
        "formulations": formulations,
        "maneuvers": maneuvers,
        "maneuver_classes": {mn: get_maneuver(mn).trajectory_class for mn in maneuvers},
        "maneuver_details": {mn: get_maneuver(mn).summary() for mn in maneuvers},
        "cells": cells,
        "findings": findings,
        "tolerance": {"position_m": POSITION_TOL_M, "attitude_deg": ATTITUDE_TOL_DEG,
                      "metric": "max over the common time of |r_run − r_ref| and of the wind-axes attitude error angle"},
        "reference": {"formulation": "quaternion", "integrator": "rk4", "normalize": True,
                      "step": f"run step / {REFERENCE_DIVISOR}",
                      "run_step_scale": scale,
                      "description": f"quaternion (4.53), RK4, normalized, step = run step / {REFERENCE_DIVISOR}",
                      "error_vs_half_step": ref_err},
        "quick": bool(quick),
    }
    figures = [f.pop("_figure") for f in findings if "_figure" in f]
    result["seconds"] = time.perf_counter() - t_start
    result = _jsonable(result)
    validate_matrix_result(result)
    (out / "matrix.json").write_text(json.dumps(result, indent=2, ensure_ascii=False), encoding="utf-8")
    (out / "matrix.md").write_text(matrix_markdown(result), encoding="utf-8")
    result["figures"] = figures  # drawn by the caller: allattitude.report.flight_figures.draw_figures
    return result
