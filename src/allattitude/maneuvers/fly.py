"""Fly one named maneuver or one scenario file and write its outputs (CSV, JSON, figures).

Library functions behind ``allattitude fly`` and the report's maneuver gallery.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Optional

from .._jsonutil import to_jsonable as _jsonable
from ..errors import ConfigError

__all__ = ["fly_maneuver", "fly_scenario", "write_flight_outputs"]


def write_flight_outputs(traj: Any, out: Path, title: str, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write trajectory.csv, summary.json and the figures for one flight; return the summary."""
    from ..report.flight_figures import plot_path_3d, plot_time_histories, write_path_3d_html

    out.mkdir(parents=True, exist_ok=True)
    traj.to_csv(out / "trajectory.csv")
    summary = dict(traj.summary())
    final = summary.get("final") or {}
    summary["final_state"] = final
    eps = getattr(traj, "epsilon", None)
    summary["epsilon_max"] = (float(max(abs(float(e)) for e in eps if math.isfinite(float(e))))
                              if eps is not None and len(eps) else None)
    if extra:
        summary.update(extra)
    plot_time_histories(traj, out / "time_histories.png", title=title)
    plot_path_3d(traj, out / "path_3d.png", title=title)
    write_path_3d_html(traj, out / "path_3d.html", title=title)
    summary["files"] = ["trajectory.csv", "summary.json", "time_histories.png", "path_3d.png", "path_3d.html"]
    (out / "summary.json").write_text(json.dumps(_jsonable(summary), indent=2, ensure_ascii=False), encoding="utf-8")
    return summary


def fly_maneuver(name: str, formulation: str, out: Path) -> dict[str, Any]:
    """Fly library maneuver ``name`` with ``formulation`` and write the outputs to ``out``."""
    from ..flight.simulate import list_formulations, simulate
    from .library import check_end_conditions, get_maneuver
    from .matrix import controls_for
    from .._validate import choose

    m = get_maneuver(name)
    choose("--formulation", formulation, list_formulations(), "formulation")
    traj = simulate(formulation, m.aircraft(), m.initial, controls_for(m, formulation), m.duration_s, m.step_s)
    checks = [c.as_dict() for c in check_end_conditions(m, traj)]
    extra = {"maneuver": m.summary(), "end_checks": checks,
             "end_conditions_met": all(c["passed"] for c in checks) if traj.status == "completed" else False}
    return write_flight_outputs(traj, out, f"{m.title} — {formulation}", extra)


def fly_scenario(path: Path, formulation: Optional[str], out: Path) -> dict[str, Any]:
    """Fly a scenario TOML file (its [run] formulation unless ``formulation`` overrides it)."""
    from ..flight.scenario import check_controls_for_formulation, load_scenario
    from ..flight.simulate import list_formulations, simulate
    from .._validate import choose

    if path.is_dir():
        raise ConfigError(f"--scenario: {path} is a directory, not a scenario file")
    if not path.is_file():
        raise ConfigError(f"--scenario: file not found: {path}")
    sc = load_scenario(path)
    run = sc.run
    form = formulation or run.formulation
    choose("--formulation", form, list_formulations(), "formulation")
    if formulation:
        check_controls_for_formulation(sc.controls, form, str(path), key="--formulation")
    kw: dict[str, Any] = {"integrator": run.integrator, "adaptive": run.adaptive, "normalize": run.normalize}
    if run.rtol is not None:
        kw["rtol"] = run.rtol
    if run.atol is not None:
        kw["atol"] = run.atol
    traj = simulate(form, sc.aircraft, sc.initial, sc.controls, run.duration_s, run.step_s, **kw)
    title = sc.title or path.stem
    return write_flight_outputs(traj, out, f"{title} — {form}", {"scenario": str(path)})
