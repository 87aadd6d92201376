"""``allattitude fly``: fly a named maneuver or a scenario file, or write the capability matrix.

Usage::

    allattitude fly --list
    allattitude fly MANEUVER [--formulation F] [--out DIR]
    allattitude fly --scenario FILE.toml [--formulation F] [--out DIR]
    allattitude fly matrix --out DIR [--quick]

A flight writes ``DIR/trajectory.csv``, ``DIR/summary.json``, ``DIR/time_histories.png``,
``DIR/path_3d.png`` and ``DIR/path_3d.html``.  ``matrix`` writes ``matrix.json``,
``matrix.md`` and the thesis-finding figures.  Bad input (unknown maneuver or
formulation, a malformed scenario file) is an :class:`~allattitude.errors.AllAttitudeError`:
the root CLI prints one line on stderr and exits with status 2.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Optional

import typer

from ..errors import ConfigError, InputError

__all__ = ["register", "fly_maneuver", "fly_scenario", "write_flight_outputs"]

MATRIX_KEYWORD = "matrix"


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


def _jsonable(x: Any) -> Any:
    import numpy as np

    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def fly_maneuver(name: str, formulation: str, out: Path) -> dict[str, Any]:
    """Fly library maneuver ``name`` with ``formulation`` and write the outputs to ``out``."""
    from ..flight.simulate import list_formulations, simulate
    from ..maneuvers import check_end_conditions, get_maneuver
    from ..maneuvers.matrix import controls_for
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
    from ..flight.scenario import load_scenario
    from ..flight.simulate import list_formulations, simulate
    from .._validate import choose

    if not path.is_file():
        raise ConfigError(f"--scenario: file not found: {path}")
    sc = load_scenario(path)
    run = sc.run
    form = formulation or run.formulation
    choose("--formulation", form, list_formulations(), "formulation")
    kw: dict[str, Any] = {"integrator": run.integrator, "adaptive": run.adaptive, "normalize": run.normalize}
    if run.rtol is not None:
        kw["rtol"] = run.rtol
    if run.atol is not None:
        kw["atol"] = run.atol
    traj = simulate(form, sc.aircraft, sc.initial, sc.controls, run.duration_s, run.step_s, **kw)
    title = sc.title or path.stem
    return write_flight_outputs(traj, out, f"{title} — {form}", {"scenario": str(path)})


def register(app: typer.Typer) -> None:
    """Add the ``fly`` command to the root app."""

    @app.command("fly")
    def fly(
        maneuver: Optional[str] = typer.Argument(
            None, help="Maneuver name (see --list), or 'matrix' to write the capability matrix."),
        formulation: Optional[str] = typer.Option(
            None, "--formulation", "-f", help="Formulation (default: quaternion, or the scenario's)."),
        out: Path = typer.Option(Path("fly-out"), "--out", "-o", help="Output directory."),
        list_: bool = typer.Option(False, "--list", help="List the maneuvers and formulations, then exit."),
        scenario: Optional[Path] = typer.Option(None, "--scenario", help="Fly a scenario TOML file."),
        quick: bool = typer.Option(False, "--quick", help="matrix only: fewer maneuvers, coarser steps."),
    ) -> None:
        """Fly a named maneuver or a scenario file; `fly matrix` writes the capability matrix."""
        if list_:
            from ..flight.simulate import list_formulations
            from ..maneuvers import get_maneuver, list_maneuvers

            typer.echo("maneuvers (class):")
            for n in list_maneuvers():
                m = get_maneuver(n)
                typer.echo(f"  {n:22s} ({m.trajectory_class}) {m.title}")
            typer.echo("formulations: " + ", ".join(list_formulations()))
            return
        if scenario is not None:
            if maneuver is not None:
                raise InputError("fly: give either MANEUVER or --scenario, not both")
            s = fly_scenario(scenario, formulation, out)
            _report(s, out)
            return
        if maneuver is None:
            raise InputError("fly: missing MANEUVER (or --list, --scenario FILE, 'matrix'); see 'allattitude fly --help'")
        if maneuver == MATRIX_KEYWORD:
            if formulation is not None:
                raise InputError("fly matrix: --formulation does not apply (the matrix flies every formulation)")
            from ..maneuvers.matrix import run_matrix

            res = run_matrix(out, quick=quick)
            counts: dict[str, int] = {}
            for c in res["cells"]:
                counts[c["status"]] = counts.get(c["status"], 0) + 1
            typer.echo(f"capability matrix: {len(res['formulations'])} formulations × {len(res['maneuvers'])} maneuvers: "
                       + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
                       + f"; {res['seconds']:.1f} s; wrote {out / 'matrix.json'} and {out / 'matrix.md'}")
            return
        s = fly_maneuver(maneuver, formulation or "quaternion", out)
        _report(s, out)


def _report(summary: dict[str, Any], out: Path) -> None:
    status = summary.get("status", "?")
    reason = summary.get("reason", "")
    line = f"{summary.get('formulation', '?')}: {status} ({reason}); t_end = {float(summary.get('t_end_s', 0.0)):.2f} s"
    if "end_conditions_met" in summary:
        line += f"; end conditions {'met' if summary['end_conditions_met'] else 'NOT met'}"
    if summary.get("epsilon_max") is not None:
        line += f"; max |ε| = {summary['epsilon_max']:.2e}"
    typer.echo(line)
    typer.echo(f"wrote {out}/trajectory.csv, summary.json, time_histories.png, path_3d.png, path_3d.html")
