"""What a capability-matrix result means, as data a golden snapshot can pin (not its bytes).

:func:`meaning` reduces a :func:`~allattitude.maneuvers.matrix.run_matrix` result to: which
formulation x maneuver cells agree with the reference, the class of the reason of every cell that
does not (the event or error that stopped it, or the mechanism of a disagreement), and the key
numbers behind each verdict; and for every thesis finding, whether it is reproduced and its key
numbers. ``tests/maneuvers/data/matrix_golden.json`` is ``meaning()`` of the pre-session matrix
(``allattitude fly matrix`` at main ffb677d); ``python tests/maneuvers/matrix_meaning.py
matrix.json`` prints it for another result.
"""

from __future__ import annotations

import json
import sys
from typing import Any

#: The key numbers of each finding (name -> data keys), scalars or the first element of a list.
FINDING_NUMBERS = {
    "inertial_unmodified_stall": ("unmodified_final_gamma_deg", "unmodified_stall_from_s", "unmodified_stall_until_s",
                                  "reference_final_gamma_deg", "modified_vertical_crossings"),
    "linear_bank_breakaway": ("final_heading_spread_deg",),
    "positive_quaternion_roll": ("continuous_final_q", "positive_jump_times_s", "continuous_max_step_change"),
    "epsilon_vs_attitude_step": ("epsilon_per_step_at_8deg", "attitude_step_at_1e-9_deg"),
    "roll_nodal_points": ("roll_complete_pw_s", "roll_complete_mu_s"),
    "lazy_eight_bank": ("bank_at_peak_gamma_deg", "peak_gamma_deg", "peak_gamma_t_s", "final_gamma_deg"),
    "fourth_class_vertical_roll": ("reproduced_per_maneuver",),
}


def reason_class(cell: dict[str, Any]) -> str | None:
    """None for an agreeing cell; else what made it fail or disagree, as a short class name.

    A failed run: the stopping event (``singularity``, ``out_of_plane``, ...) or, for a start the
    formulation refuses, ``refused:`` and the error class. A disagreement: ``set2_roll_not_flown``
    (method 3 flies p_w = 0 in set 2) or ``set2_phi_from_mu`` (method 4's φ follows μ*, and the
    same formulation agrees when given the reference's φ(t)).
    """
    if cell["status"] == "agrees":
        return None
    if cell["status"] == "failed":
        head = cell["reason"].split(":", 1)[0].strip()
        return f"refused:{head}" if cell["run_status"] == "error" else head
    data = cell.get("explanation_data") or {}
    if "with_reference_phi_schedule" in data:
        return "set2_phi_from_mu"
    if "roll_time_in_set2_s" in data:
        return "set2_roll_not_flown"
    return "unexplained"


def _number(v: Any) -> Any:
    return v[0] if isinstance(v, list) else v


def meaning(result: dict[str, Any]) -> dict[str, Any]:
    """The verdicts, reason classes and key numbers of a matrix result (see the module docstring)."""
    cells = {}
    for c in result["cells"]:
        m: dict[str, Any] = {"status": c["status"], "reason_class": reason_class(c)}
        if c["status"] == "failed":
            m["failure_time_s"] = c.get("failure_time_s")
        else:
            m["max_position_m"] = c["max_position_m"]
            m["max_attitude_deg"] = c["max_attitude_deg"]
        data = c.get("explanation_data") or {}
        if "roll_time_in_set2_s" in data:
            m["roll_time_in_set2_s"] = data["roll_time_in_set2_s"]
        alt = data.get("with_reference_phi_schedule")
        if alt is not None:
            m["with_reference_phi"] = {"status": alt["status"], "max_position_m": alt["max_position_m"],
                                       "max_attitude_deg": alt["max_attitude_deg"]}
        cells[f"{c['formulation']} x {c['maneuver']}"] = m
    findings = {}
    for f in result["findings"]:
        rep = f["reproduced"]
        findings[f["name"]] = {
            "reproduced": rep if isinstance(rep, bool) else str(rep).split(":", 1)[0],  # "partly: ..." -> "partly"
            "numbers": {k: _number(f["data"][k]) for k in FINDING_NUMBERS.get(f["name"], ())},
        }
    counts = {s: sum(c["status"] == s for c in result["cells"]) for s in ("agrees", "disagrees", "failed")}
    return {"tolerance": {k: result["tolerance"][k] for k in ("position_m", "attitude_deg")}, "counts": counts,
            "cells": cells, "findings": findings}


if __name__ == "__main__":
    print(json.dumps(meaning(json.loads(open(sys.argv[1], encoding="utf-8").read())), indent=1, sort_keys=True))
