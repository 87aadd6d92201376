"""The capability matrix and the findings as markdown tables (``matrix.md``)."""

from __future__ import annotations

from typing import Any

from ..library import TRAJECTORY_CLASSES, get_maneuver

__all__ = ["matrix_markdown", "md_cell"]


def md_cell(text: Any) -> str:
    """``text`` as the content of one markdown table cell: ``|`` escaped (``\\|``), line breaks as spaces.

    An unescaped ``|`` in a failure reason or an explanation splits the cell and shifts the rest
    of the row.
    """
    return str(text).replace("\r", " ").replace("\n", " ").replace("|", "\\|")


def matrix_markdown(result: dict[str, Any]) -> str:
    """The capability matrix and the findings as markdown tables."""
    forms = result["formulations"]
    mans = result["maneuvers"]
    cell = {(c["maneuver"], c["formulation"]): c for c in result["cells"]}
    tol = result["tolerance"]
    lines = [
        "# Capability matrix: formulation × maneuver",
        "",
        f"Reference: {result['reference']['description']}. Agreement: completed, max position difference ≤ "
        f"{tol['position_m']} m and max attitude difference ≤ {tol['attitude_deg']}° over the common time. "
        "Cells: status, then max position (m) / attitude (deg) difference, or the failure time and reason.",
        "",
        "| maneuver (class) | " + " | ".join(forms) + " |",
        "|---|" + "---|" * len(forms),
    ]
    for mn in mans:
        cls = get_maneuver(mn).trajectory_class
        row = [f"{mn} ({cls})"]
        for f in forms:
            c = cell.get((mn, f))
            if c is None:
                row.append("—")
            elif c["status"] == "failed":
                row.append(f"**failed** t={c.get('failure_time_s', 0.0):.2f}s: {md_cell(str(c.get('reason', ''))[:70])}")
            else:
                row.append(f"{c['status']} {c['max_position_m']:.3g} m / {c['max_attitude_deg']:.3g}°")
        lines.append("| " + " | ".join(row) + " |")
    explained = [c for c in result["cells"] if c["status"] == "disagrees"]
    if explained:
        lines += ["", "## Disagreements, explained (measured)", "", "| maneuver | formulation | why |", "|---|---|---|"]
        for c in explained:
            lines.append(f"| {c['maneuver']} | {c['formulation']} | {md_cell(c.get('explanation', ''))} |")
    lines += ["", "## Maneuvers", "", "| maneuver | class | duration (s) | step (s) | what it is |", "|---|---|---|---|---|"]
    for mn in mans:
        mm = get_maneuver(mn)
        lines.append(f"| {mn} | {mm.trajectory_class} | {mm.duration_s:g} | {mm.step_s:g} | {md_cell(mm.description)} |")
    lines += ["", "Trajectory classes (thesis, in our words): "
              + " ".join(f"({k}) {v}" for k, v in TRAJECTORY_CLASSES.items())]
    lines += ["", "## Thesis findings (measured)", "", "| finding | figure | reproduced | evidence |", "|---|---|---|---|"]
    for fd in result["findings"]:
        lines.append(f"| {fd['name']} | {md_cell(fd.get('figure', ''))} | {md_cell(fd.get('reproduced'))} | "
                     f"{md_cell(fd.get('evidence', ''))} |")
    return "\n".join(lines) + "\n"
