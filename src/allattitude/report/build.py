"""Assemble the main report: the 2006 study reproduced, the flight-path capability matrix, and the
optimal flight paths.

``build_report(out_dir)`` runs each part through its library entry point, collects the
files each part writes, and writes ``out_dir/index.html`` (self-contained apart from the
PNG/HTML figures next to it) and ``out_dir/report.json`` (what ran, how long it took,
and each part's status).  A part that fails is reported as failed in both files and
makes the whole build raise :class:`~allattitude.errors.AllAttitudeError` at the end,
so ``make report`` never pretends to have succeeded.
"""

from __future__ import annotations

import html
import json
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import AllAttitudeError

__all__ = ["build_report", "ReportPart", "ReportError"]


class ReportError(AllAttitudeError):
    """One or more report parts failed."""


@dataclass
class ReportPart:
    """One section of the report and what it produced."""

    key: str
    title: str
    status: str = "not run"
    seconds: float = 0.0
    summary_html: str = ""
    files: list[str] = field(default_factory=list)
    error: str = ""


def _files_under(d: Path, root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in d.rglob("*") if p.is_file())


def _claims_html(result: dict[str, Any]) -> str:
    claims = result.get("claims") or []
    if not claims:
        return ""
    rows = []
    for c in claims:
        ok = c.get("reproduced")
        mark = "yes" if ok is True else ("no" if ok is False else html.escape(str(ok)))
        rows.append(
            f"<tr><td>{html.escape(str(c.get('claim', c.get('id', ''))))}</td>"
            f"<td class='{'ok' if ok is True else 'bad'}'>{mark}</td>"
            f"<td>{html.escape(str(c.get('evidence', '')))}</td></tr>"
        )
    return (
        "<h3>The study's conclusions, checked</h3><table><tr><th>claim</th><th>reproduced</th>"
        "<th>evidence (measured)</th></tr>" + "".join(rows) + "</table>"
    )


def _markdown_tables_html(d: Path) -> str:
    out = []
    for md in sorted(d.glob("*.md")):
        out.append(f"<h3>{html.escape(md.name)}</h3><pre>{html.escape(md.read_text())}</pre>")
    return "".join(out)


def _run_shin2006(out: Path, quick: bool) -> str:
    from ..studies.shin2006 import run_study

    from .shin2006_figures import draw_study

    result = run_study(out, duration_s=2.0 if quick else 10.0, quick=quick)
    draw_study(out, result)
    return _claims_html(result) + _markdown_tables_html(out)


def _run_matrix(out: Path, quick: bool) -> str:
    from ..maneuvers.matrix import run_matrix
    from .flight_figures import draw_figures

    result = run_matrix(out, quick=quick)
    draw_figures(result["figures"], out)
    parts = [_markdown_tables_html(out)]
    rows = []
    for f in result.get("findings") or []:
        ok = f.get("reproduced")
        rows.append(
            f"<tr><td>{html.escape(str(f.get('name', '')))}</td><td>{html.escape(str(f.get('claim', '')))}</td>"
            f"<td class='{'ok' if ok is True else 'bad'}'>{html.escape(str(ok))}</td>"
            f"<td>{html.escape(str(f.get('evidence', '')))}</td></tr>"
        )
    if rows:
        parts.append(
            "<h3>The thesis's findings, measured</h3><table><tr><th>finding</th><th>thesis says</th>"
            "<th>reproduced</th><th>evidence (measured)</th></tr>" + "".join(rows) + "</table>"
        )
    return "".join(parts)


def _run_gallery(out: Path, quick: bool) -> str:
    """Fly every library maneuver with the quaternion formulation; interactive 3-D paths."""
    from ..flight.simulate import simulate
    from ..maneuvers import check_end_conditions, get_maneuver, list_maneuvers
    from ..maneuvers.matrix import controls_for
    from .flight_figures import plot_path_3d, write_path_3d_html

    names = list_maneuvers()[:2] if quick else list_maneuvers()
    rows = []
    for name in names:
        m = get_maneuver(name)
        traj = simulate("quaternion", m.aircraft(), m.initial, controls_for(m, "quaternion"), m.duration_s, m.step_s)
        checks = check_end_conditions(m, traj)
        met = traj.status == "completed" and all(c.passed for c in checks)
        plot_path_3d(traj, out / f"{name}_path_3d.png", title=m.title)
        # one plotly.min.js for the whole folder (offline-capable, written once)
        write_path_3d_html(traj, out / f"{name}_path_3d.html", title=m.title, include_plotlyjs="directory")
        rows.append(
            f"<tr><td>{html.escape(name)}</td><td>{html.escape(str(m.trajectory_class))}</td>"
            f"<td>{html.escape(traj.status)}: {html.escape(str(traj.reason))}</td>"
            f"<td class='{'ok' if met else 'bad'}'>{'met' if met else 'NOT met'}</td>"
            f"<td><a href='{html.escape(name)}_path_3d.html'>interactive 3-D</a></td></tr>"
        )
    return (
        "<p>Each maneuver flown by the quaternion formulation (roll rate p_w as control); "
        "end conditions are the maneuver's own checks (see <code>allattitude fly --list</code>).</p>"
        "<table><tr><th>maneuver</th><th>thesis class</th><th>run</th><th>end conditions</th><th>view</th></tr>"
        + "".join(rows).replace("href='", f"href='{out.name}/")
        + "</table>"
    )


#: Published optima of the F-4 minimum time to climb with the same data (DESIGN notes; cited in
#: tests/optimize/test_collocation.py and docs/optimization.md).
_PUBLISHED_CLIMB = (("YAPSS (Gauss pseudospectral)", 320.45), ("Dymos", 321.0), ("PSOPT (trapezoidal)", 318.81))


def _run_optimization(out: Path, quick: bool) -> str:
    """The optimal-control problems solved by collocation, re-simulated, beside published optima."""
    from ..optimize import solve
    from ..optimize.analysis import path_shape
    from ..optimize.problems import min_time_reversal
    from .optimize_figures import draw_solution

    def keep(sol, name: str) -> str:
        d = out / name
        sol.to_dir(d)
        draw_solution(sol, d)
        return f"<a href='{out.name}/{name}/solution.json'>solution.json</a>"

    def status(sol) -> str:
        return f"<span class='{'ok' if sol.solved else 'bad'}'>{html.escape(sol.status)}</span>"

    parts = []
    climb = solve("min-time-climb", nodes=12 if quick else None, refine=1 if quick else None)
    pub = "".join(f"<tr><td>{html.escape(n)}</td><td>{v:.2f} s</td><td>{100 * (climb.final_time_s / v - 1):+.2f} %</td></tr>"
                  for n, v in _PUBLISHED_CLIMB)
    parts.append(
        "<h3>F-4 minimum time to climb (Bryson, Desai &amp; Hoffman 1969)</h3>"
        f"<p>Ours: <b>{climb.final_time_s:.2f} s</b>, {status(climb)} ({html.escape(climb.message)}); "
        f"{climb.iterations} IPOPT iterations, {climb.solve_time_s:.2f} s; {keep(climb, 'min_time_climb')}. "
        "Rerun: <code>allattitude optimize min-time-climb --out DIR</code>.</p>"
        "<table><tr><th>published</th><th>t_f</th><th>ours against it</th></tr>" + pub + "</table>")
    rows = []
    base = None
    for speed in ((200.0,) if quick else (120.0, 200.0, 300.0)):
        sol = solve(min_time_reversal(speed), nodes=20 if quick else None, refine=0 if quick else None)
        if speed == 200.0:
            base = sol
        sh = path_shape(sol.trajectory) if sol.trajectory is not None else None
        rows.append(f"<tr><td>{speed:g} m/s</td><td>{sol.final_time_s:.2f} s</td><td>{status(sol)}</td>"
                    + (f"<td>{html.escape(sh['shape'])}</td><td>{sh['gamma_min_deg']:.1f} … {sh['gamma_max_deg']:.1f}°</td>"
                       f"<td>{sh['altitude_change_m']:.0f} m</td><td>{sh['bank_start_deg']:.0f}°</td>" if sh else
                       "<td colspan='4'>-</td>")
                    + f"<td>{keep(sol, f'reversal_{speed:g}')}</td></tr>")
    parts.append(
        "<h3>Minimum-time reversal (quaternion formulation, roll rate as control)</h3>"
        "<p>From straight and level flight at 5 000 m to the reverse heading, level and wings level, at most "
        "1 000 m lower. Rerun: <code>allattitude optimize min-time-reversal --out DIR</code>.</p>"
        "<table><tr><th>initial speed</th><th>t_f</th><th>status</th><th>shape</th><th>γ range</th><th>Δh</th>"
        "<th>initial bank</th><th>files</th></tr>" + "".join(rows) + "</table>")
    if base is not None and base.solved and not quick:
        eu = solve(min_time_reversal(200.0), formulation="euler", guess=base)
        parts.append(f"<p>The same at 200 m/s in the χ-γ-μ (euler) formulation, bank as control (no roll-rate "
                     f"limit), from the quaternion answer: {eu.final_time_s:.2f} s, {status(eu)}.</p>")
    if not quick:
        vr = solve("vertical-roll")
        inter = (vr.resimulation or {}).get("interior", {}).get("flight_path_deg", {})
        vre = solve("vertical-roll", formulation="euler", max_iter=150, refine=0)
        parts.append(
            "<h3>Vertical roll (the thesis's fourth class)</h3>"
            f"<p>Quaternion: <b>{vr.final_time_s:.2f} s</b>, {status(vr)}; the re-flown path reaches "
            f"γ = {inter.get('value', float('nan')):.2f}° at {inter.get('t_s', float('nan')):.2f} s; "
            f"{keep(vr, 'vertical_roll')}. χ-γ-μ formulation (singular at the vertical): {status(vre)} "
            f"({html.escape(vre.message)}).</p>")
    return "".join(parts)


_PARTS: list[tuple[str, str, Callable[[Path, bool], str]]] = [
    ("shin2006", "All-attitude propagation: the 2006 comparison study reproduced", _run_shin2006),
    ("maneuvers", "The maneuver library, flown with the quaternion formulation", _run_gallery),
    ("flight_matrix", "Flight paths through the vertical: formulations × maneuvers", _run_matrix),
    ("optimization", "Optimal flight paths through the vertical: collocation, re-simulated", _run_optimization),
]


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;vertical-align:top}
th{background:#f3f3f3}.ok{color:#060}.bad{color:#a00}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}
pre{background:#f7f7f7;padding:.5em;overflow-x:auto}
"""


def _write_html(out_dir: Path, parts: list[ReportPart], quick: bool) -> Path:
    body = [f"<h1>allattitude {html.escape(__version__)} report</h1>"]
    if quick:
        body.append("<p><b>Quick mode:</b> shortened horizons; numbers are not the full study's.</p>")
    body.append("<ul>" + "".join(f"<li><a href='#{p.key}'>{html.escape(p.title)}</a> — {p.status} ({p.seconds:.1f} s)</li>" for p in parts) + "</ul>")
    for p in parts:
        body.append(f"<h2 id='{p.key}'>{html.escape(p.title)}</h2><p>Status: <b>{p.status}</b>, {p.seconds:.1f} s.</p>")
        if p.error:
            body.append(f"<pre class='bad'>{html.escape(p.error)}</pre>")
        body.append(p.summary_html)
        for f in p.files:
            if f.endswith(".png"):
                body.append(f"<figure><img src='{html.escape(f)}' alt='{html.escape(f)}'><figcaption>{html.escape(f)}</figcaption></figure>")
        links = [f for f in p.files if not f.endswith(".png")]
        if links:
            body.append("<p>Files: " + ", ".join(f"<a href='{html.escape(f)}'>{html.escape(f)}</a>" for f in links) + "</p>")
    page = f"<!doctype html><html><head><meta charset='utf-8'><title>allattitude report</title><style>{_CSS}</style></head><body>{''.join(body)}</body></html>"
    path = out_dir / "index.html"
    path.write_text(page, encoding="utf-8")
    return path


def build_report(out_dir: str | Path, *, quick: bool = False, parts: list[str] | None = None) -> list[ReportPart]:
    """Run every report part and write ``out_dir/index.html`` and ``out_dir/report.json``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if missing).
    quick : bool
        Shortened horizons, for tests and smoke runs.
    parts : list of str, optional
        Subset of part keys to run (default: all).

    Returns
    -------
    list of ReportPart

    Raises
    ------
    ReportError
        After writing the report, if any part failed.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    valid = [k for k, _, _ in _PARTS]
    if parts is not None:
        from .._validate import choose

        for k in parts:
            choose("parts", k, valid, "report part")
    results: list[ReportPart] = []
    for key, title, fn in _PARTS:
        if parts is not None and key not in parts:
            continue
        part = ReportPart(key, title)
        sub = out_dir / key
        sub.mkdir(exist_ok=True)
        t0 = time.perf_counter()
        try:
            part.summary_html = fn(sub, quick)
            part.status = "ok"
        except Exception as exc:  # a failing part is recorded, then re-raised as ReportError below
            part.status = "failed"
            part.error = f"{type(exc).__name__}: {exc}\n" + traceback.format_exc(limit=8)
        part.seconds = time.perf_counter() - t0
        part.files = _files_under(sub, out_dir)
        results.append(part)
    _write_html(out_dir, results, quick)
    (out_dir / "report.json").write_text(
        json.dumps(
            {
                "version": __version__,
                "quick": quick,
                "parts": [{k: getattr(p, k) for k in ("key", "title", "status", "seconds", "files", "error")} for p in results],
            },
            indent=2,
        )
    )
    failed = [p for p in results if p.status != "ok"]
    if failed:
        first = failed[0].error.splitlines()[0] if failed[0].error else ""
        raise ReportError(
            f"report parts failed: {', '.join(p.key for p in failed)} (first: {first}); see {out_dir / 'index.html'}"
        )
    return results
