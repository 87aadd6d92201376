"""The study's files: ``shin2006.json``, ``table1.md`` / ``table1.html``, ``switchover.md``, ``runs.csv``."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

from .config import STUDY_INTEGRATORS, STUDY_STEPS_S, STUDY_TABLE1

__all__ = ["_write_tables", "write_result"]


def _write_tables(out: Path, table1: dict[str, Any], switch_rows: list[dict[str, Any]], runs: list[dict[str, Any]]) -> list[str]:
    cols = ("quaternion", "dual_euler", "dcm")
    names = {"quaternion": "Quaternion", "dual_euler": "Dual Euler", "dcm": "Direction cosine"}

    def cell(integ: str, m: str) -> str:
        v = table1["ours"][integ][m]
        n = table1["ours_ns_per_step"][integ][m]
        return (f"{v:.2f} ({n:.0f} ns/step)" if v is not None and n is not None else "n/a") + f" / {STUDY_TABLE1[integ][m]:.2f}"

    md = ["Table 1 analogue: relative time consumption at h = 0.01 s, ours / study's (quaternion AB-2 = 1).",
          "Ours: compiled kernels through allattitude.propagate, min over round-robin repeats.", "",
          "| | " + " | ".join(names[c] for c in cols) + " |", "|---|" + "---|" * len(cols)]
    for integ in STUDY_INTEGRATORS:
        md.append(f"| {integ.upper()[:2]}-{integ[2:]} | " + " | ".join(cell(integ, c) for c in cols) + " |")
    (out / "table1.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    rows = "".join("<tr><th>" + integ.upper() + "</th>" + "".join(f"<td>{cell(integ, c)}</td>" for c in cols) + "</tr>"
                   for integ in STUDY_INTEGRATORS)
    html = ("<table><caption>Relative time consumption, h = 0.01 s: ours / study's</caption><tr><th></th>"
            + "".join(f"<th>{names[c]}</th>" for c in cols) + "</tr>" + rows + "</table>")
    (out / "table1.html").write_text(html + "\n", encoding="utf-8")

    sm = ["Switch-over-angle study: dual Euler max attitude error [rad] vs switch-over threshold |theta| (both directions).", "",
          "| threshold [deg] | " + " | ".join(f"{i.upper()} h={h:g}" for i in STUDY_INTEGRATORS for h in STUDY_STEPS_S) + " |",
          "|---|" + "---|" * (len(STUDY_INTEGRATORS) * len(STUDY_STEPS_S))]
    for deg in sorted({r["threshold_deg"] for r in switch_rows}):
        vals = []
        for i in STUDY_INTEGRATORS:
            for h in STUDY_STEPS_S:
                r = next((x for x in switch_rows if x["threshold_deg"] == deg and x["integrator"] == i and x["step_s"] == h), None)
                v = None if r is None else r["max_attitude_error_rad"]
                vals.append("—" if v is None else f"{v:.3g}")
        sm.append(f"| {deg:g} | " + " | ".join(vals) + " |")
    (out / "switchover.md").write_text("\n".join(sm) + "\n", encoding="utf-8")

    with open(out / "runs.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["id", "group", "method", "integrator", "step_s", "options", "status", "max_attitude_rad",
                    "max_pitch_rad", "max_yaw_rad", "max_roll_rad", "final_attitude_rad", "max_position_m",
                    "quat_norm_err", "dcm_orth_err", "n_failures", "ns_per_step", "relative_cost"])
        for r in runs:
            me = r["max_error_rad"] or {}
            fe = r["final_error_rad"] or {}
            ne = r["norm_error_max"] or {}
            pe = r["position_error_m"] or {}
            w.writerow([r["id"], r["group"], r["method"], r["integrator"], r["step_s"], json.dumps(r["options"]),
                        r["status"], me.get("attitude"), me.get("pitch"), me.get("yaw"), me.get("roll"),
                        fe.get("attitude"), pe.get("max"), ne.get("quaternion_norm"), ne.get("dcm_orthogonality"),
                        r["n_failures"], r["ns_per_step"], r["relative_cost"]])
    return ["table1.md", "table1.html", "switchover.md", "runs.csv"]


def write_result(out: Path, result: dict[str, Any]) -> Path:
    """Write ``out/shin2006.json`` (every key of ``result`` but the figure data)."""
    path = Path(out) / "shin2006.json"
    data = {k: v for k, v in result.items() if k != "figure_data"}
    path.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return path
