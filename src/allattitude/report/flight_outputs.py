"""The files of one flown flight: trajectory CSV, summary JSON and figures (what ``allattitude fly`` writes)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from .._jsonutil import to_jsonable

__all__ = ["write_flight_outputs", "FLIGHT_FILES"]

FLIGHT_FILES = ["trajectory.csv", "summary.json", "time_histories.png", "path_3d.png", "path_3d.html"]


def write_flight_outputs(flight: Any, out: Path) -> dict[str, Any]:
    """Write ``FLIGHT_FILES`` for a :class:`~allattitude.maneuvers.fly.FlownFlight` into ``out``; return the summary."""
    from .flight_figures import plot_path_3d, plot_time_histories, write_path_3d_html

    traj, title = flight.trajectory, flight.title
    out.mkdir(parents=True, exist_ok=True)
    traj.to_csv(out / "trajectory.csv")
    summary = dict(traj.summary())
    summary["final_state"] = summary.get("final") or {}
    eps = getattr(traj, "epsilon", None)
    summary["epsilon_max"] = (float(max(abs(float(e)) for e in eps if math.isfinite(float(e))))
                              if eps is not None and len(eps) else None)
    summary.update(flight.extra)
    plot_time_histories(traj, out / "time_histories.png", title=title)
    plot_path_3d(traj, out / "path_3d.png", title=title)
    write_path_3d_html(traj, out / "path_3d.html", title=title)
    summary["files"] = list(FLIGHT_FILES)
    (out / "summary.json").write_text(json.dumps(to_jsonable(summary), indent=2, ensure_ascii=False), encoding="utf-8")
    return summary
