"""The report's parts: each runs one study or library entry point into its folder and returns its HTML.

The 2006 study (:func:`_run_shin2006`), the maneuver gallery in 3-D (:func:`_run_gallery`), the
capability matrix (:func:`_run_matrix`), the optimal flight paths (:func:`_run_optimization`) and
the thesis's parameter optimization (:func:`_run_thesis_optimization`), listed in :data:`PARTS`.
The parts compute nothing themselves: the numbers come from the library (the published optima
from :mod:`allattitude.optimize.published`).
"""

from __future__ import annotations

import html
import json
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from .._jsonutil import to_jsonable
from ..errors import AllAttitudeError
from .context import PartContext

__all__ = ["PARTS", "QUICK_GALLERY", "files_under"]


def files_under(d: Path, root: Path) -> list[str]:
    """Every file under ``d``, as POSIX paths relative to ``root``, sorted."""
    return sorted(p.relative_to(root).as_posix() for p in d.rglob("*") if p.is_file())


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


def _markdown_tables_html(ctx: PartContext) -> str:
    """Every ``.md`` file of the part, rendered (tables as ``<table>``), with a link to the file."""
    from .markdown import markdown_html

    out = []
    for md in sorted(ctx.out.glob("*.md")):
        rel = ctx.rel(md)
        out.append(f"<section class='md'><p class='src'>from <a href='{html.escape(rel)}'>{html.escape(md.name)}</a></p>"
                   f"{markdown_html(md.read_text(encoding='utf-8'))}</section>")
    return "".join(out)


def _write_json(path: Path, data: Any) -> Path:
    path.write_text(json.dumps(to_jsonable(data), allow_nan=False) + "\n", encoding="utf-8")
    return path


def _run_shin2006(ctx: PartContext) -> str:
    from ..studies.shin2006 import run_study
    from .shin2006_figures import draw_study

    duration = 2.0 if ctx.quick else 10.0
    result = run_study(ctx.out, duration_s=duration, quick=ctx.quick,
                       progress=lambda done, total, label: ctx.progress(done, total, label))
    figures = draw_study(ctx.out, result)
    _write_json(ctx.out / "figure_data.json", result["figure_data"])
    cmd = f"allattitude study shin2006 --duration {duration:g}{' --quick' if ctx.quick else ''} --out DIR"
    for f in figures:
        ctx.note(f, data=["figure_data.json", "shin2006.json", "runs.csv"], command=cmd)
    return _claims_html(result) + _markdown_tables_html(ctx)


def _run_matrix(ctx: PartContext) -> str:
    from ..maneuvers.matrix import run_matrix
    from .flight_figures import draw_figures

    ctx.progress(0, 1, "flying every formulation through every maneuver")
    result = run_matrix(ctx.out, quick=ctx.quick)
    ctx.progress(1, 1, "figures")
    cmd = f"allattitude fly matrix{' --quick' if ctx.quick else ''} --out DIR"
    for png in draw_figures(result["figures"], ctx.out):
        ctx.note(png, data=[png.with_suffix(".json").name, "matrix.json"], command=cmd)
    parts = [_markdown_tables_html(ctx)]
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


#: Maneuvers of the quick gallery: the planar loop (the view that used to degenerate) and a roll.
QUICK_GALLERY = ("loop", "aileron_roll")


def _run_gallery(ctx: PartContext) -> str:
    """Fly every library maneuver in every formulation that can start it; one 3-D view per maneuver."""
    from ..flight.simulate import list_formulations, simulate
    from ..maneuvers import check_end_conditions, get_maneuver, list_maneuvers
    from ..maneuvers.matrix import controls_for
    from .flight_figures import plot_path_3d
    from .viewer import flight_viewer, write_viewer_html

    names = [n for n in list_maneuvers() if n in QUICK_GALLERY] if ctx.quick else list_maneuvers()
    rows = []
    for k, name in enumerate(names):
        ctx.progress(k, len(names), name)
        m = get_maneuver(name)
        flown: list[tuple[str, Any]] = []
        refused: list[str] = []
        for f in list_formulations():
            try:
                flown.append((f, simulate(f, m.aircraft(), m.initial, controls_for(m, f), m.duration_s, m.step_s)))
            except AllAttitudeError as exc:  # the formulation cannot start this maneuver: said in the table
                refused.append(f"{f}: {exc}")
        runs = dict(flown)
        traj = runs["quaternion"]
        checks = check_end_conditions(m, traj)
        met = traj.status == "completed" and all(c.passed for c in checks)
        csv = ctx.out / f"{name}_quaternion.csv"
        traj.to_csv(csv)
        png = plot_path_3d(traj, ctx.out / f"{name}_path_3d.png", title=m.title)
        ctx.note(png, data=[csv.name], command=f"allattitude fly {name} --formulation quaternion --out DIR")
        order = [("quaternion", traj)] + [(f, t) for f, t in flown if f != "quaternion"]
        fig = flight_viewer(order, title=f"{m.title}: {len(order)} formulations (toggle above)", show="quaternion")
        page = write_viewer_html(fig, ctx.out / f"{name}_3d.html", plotlyjs=ctx.plotlyjs)
        others = ", ".join(f"{html.escape(f)} ({html.escape(t.status)} at {float(t.t_s[-1]):.1f} s)"
                           for f, t in flown if f != "quaternion")
        rows.append(
            f"<tr><td>{html.escape(name)}</td><td>{html.escape(str(m.trajectory_class))}</td>"
            f"<td>{html.escape(traj.status)}: {html.escape(str(traj.reason))}</td>"
            f"<td class='{'ok' if met else 'bad'}'>{'met' if met else 'NOT met'}</td>"
            f"<td><a href='{html.escape(ctx.rel(page))}'>3-D view with attitude</a></td>"
            f"<td>{others}" + (f"<br><small>cannot start: {html.escape('; '.join(refused))}</small>" if refused else "")
            + "</td></tr>"
        )
    ctx.progress(len(names), len(names), "done")
    return (
        "<p>Each maneuver flown by the quaternion formulation (roll rate p_w as control) and by every other "
        "formulation that can start it; end conditions are the quaternion run's own checks (see "
        "<code>allattitude fly --list</code>). The 3-D views draw the aircraft at its computed wind-axis "
        "attitude along the path, a time slider moves it, and the formulations can be shown one at a time "
        "or together. Rerun one: <code>allattitude fly NAME --formulation F --out DIR</code>.</p>"
        "<table><tr><th>maneuver</th><th>thesis class</th><th>quaternion run</th><th>end conditions</th>"
        "<th>view</th><th>other formulations (status, end time)</th></tr>" + "".join(rows) + "</table>"
    )


def _run_optimization(ctx: PartContext) -> str:
    """The optimal-control problems solved by collocation, re-simulated, beside published optima."""
    from ..optimize import solve
    from ..optimize.analysis import path_shape
    from ..optimize.registry import min_time_reversal
    from ..optimize.published import PUBLISHED_MIN_TIME_CLIMB
    from .optimize_figures import draw_solution
    from .viewer import flight_viewer, write_viewer_html

    out, quick = ctx.out, ctx.quick
    speeds = (200.0,) if quick else (120.0, 200.0, 300.0)
    total = 1 + len(speeds) + (0 if quick else 3)
    done = [0]

    def run(label: str, *args: Any, **kw: Any) -> Any:
        ctx.progress(done[0], total, label)
        sol = solve(*args, **kw)
        done[0] += 1
        ctx.progress(done[0], total, label)
        return sol

    def keep(sol: Any, name: str, command: str) -> str:
        d = out / name
        sol.to_dir(d)
        data = [p.name for p in (d / "solution.json", d / "trajectory.csv") if p.is_file()]
        for png in draw_solution(sol, d):
            ctx.note(png, data=[f"{name}/{f}" for f in data], command=command)
        return f"<a href='{html.escape(ctx.rel(d / 'solution.json'))}'>solution.json</a>"

    def view(name: str, title: str, sols: Sequence[tuple[str, Any]]) -> str:
        tracks = [(lbl, s.trajectory) for lbl, s in sols if s.trajectory is not None]
        if not tracks:
            return ""
        page = write_viewer_html(flight_viewer(tracks, title=title), out / f"{name}_3d.html", plotlyjs=ctx.plotlyjs)
        return f" <a href='{html.escape(ctx.rel(page))}'>3-D view with attitude</a>"

    def status(sol: Any) -> str:
        return f"<span class='{'ok' if sol.solved else 'bad'}'>{html.escape(sol.status)}</span>"

    parts = []
    climb = run("min-time-climb", "min-time-climb", nodes=12 if quick else None, refine=1 if quick else None)
    pub = "".join(f"<tr><td>{html.escape(n)}</td><td>{v:.2f} s</td><td>{100 * (climb.final_time_s / v - 1):+.2f} %</td></tr>"
                  for n, v in PUBLISHED_MIN_TIME_CLIMB.items())
    link = keep(climb, "min_time_climb", "allattitude optimize min-time-climb --out DIR")
    parts.append(
        "<h3>F-4 minimum time to climb (Bryson, Desai &amp; Hoffman 1969)</h3>"
        f"<p>Ours: <b>{climb.final_time_s:.2f} s</b>, {status(climb)} ({html.escape(climb.message)}); "
        f"{climb.iterations} IPOPT iterations, {climb.solve_time_s:.2f} s; {link}."
        + view("min_time_climb", "F-4 minimum time to climb (re-simulated)", [("quaternion", climb)])
        + " Rerun: <code>allattitude optimize min-time-climb --out DIR</code>.</p>"
        "<table><tr><th>published</th><th>t_f</th><th>ours against it</th></tr>" + pub + "</table>")
    rows = []
    base = None
    for speed in speeds:
        sol = run(f"min-time-reversal {speed:g} m/s", min_time_reversal(speed),
                  nodes=20 if quick else None, refine=0 if quick else None)
        if speed == 200.0:
            base = sol
        sh = path_shape(sol.trajectory) if sol.trajectory is not None else None
        cmd = ("allattitude optimize min-time-reversal --out DIR" if speed == 200.0
               else "allattitude report --part optimization --out DIR")
        rows.append(f"<tr><td>{speed:g} m/s</td><td>{sol.final_time_s:.2f} s</td><td>{status(sol)}</td>"
                    + (f"<td>{html.escape(sh['shape'])}</td><td>{sh['gamma_min_deg']:.1f} … {sh['gamma_max_deg']:.1f}°</td>"
                       f"<td>{sh['altitude_change_m']:.0f} m</td><td>{sh['bank_start_deg']:.0f}°</td>" if sh else
                       "<td colspan='4'>-</td>")
                    + f"<td>{keep(sol, f'reversal_{speed:g}', cmd)}</td></tr>")
    reversal_views = [("quaternion", base)] if base is not None else []
    parts.append(
        "<h3>Minimum-time reversal (quaternion formulation, roll rate as control)</h3>"
        "<p>From straight and level flight at 5 000 m to the reverse heading, level and wings level, at most "
        "1 000 m lower. Rerun: <code>allattitude optimize min-time-reversal --out DIR</code>.</p>"
        "<table><tr><th>initial speed</th><th>t_f</th><th>status</th><th>shape</th><th>γ range</th><th>Δh</th>"
        "<th>initial bank</th><th>files</th></tr>" + "".join(rows) + "</table>")
    if base is not None and base.solved and not quick:
        eu = run("min-time-reversal, euler", min_time_reversal(200.0), formulation="euler", guess=base)
        keep(eu, "reversal_200_euler", "allattitude optimize min-time-reversal --formulation euler --out DIR")
        reversal_views.append((f"euler ({eu.status})", eu))
        parts.append(f"<p>The same at 200 m/s in the χ-γ-μ (euler) formulation, bank as control (no roll-rate "
                     f"limit), from the quaternion answer: {eu.final_time_s:.2f} s, {status(eu)}.</p>")
    if reversal_views:
        parts.append("<p>At 200 m/s:" + view("reversal_200", "Minimum-time reversal at 200 m/s", reversal_views) + "</p>")
    if not quick:
        vr = run("vertical-roll", "vertical-roll")
        inter = (vr.resimulation or {}).get("interior", {}).get("flight_path_deg", {})
        vre = run("vertical-roll, euler", "vertical-roll", formulation="euler", max_iter=150, refine=0)
        link = keep(vr, "vertical_roll", "allattitude optimize vertical-roll --out DIR")
        parts.append(
            "<h3>Vertical roll (the thesis's fourth class)</h3>"
            f"<p>Quaternion: <b>{vr.final_time_s:.2f} s</b>, {status(vr)}; the re-flown path reaches "
            f"γ = {inter.get('value', float('nan')):.2f}° at {inter.get('t_s', float('nan')):.2f} s; "
            f"{link}. χ-γ-μ formulation (singular at the vertical): {status(vre)} "
            f"({html.escape(vre.message)})."
            + view("vertical_roll", "Vertical roll", [("quaternion", vr), (f"euler ({vre.status})", vre)])
            + "</p>")
    return "".join(parts)


def _run_thesis_optimization(ctx: PartContext) -> str:
    """The thesis's parameter optimization run on every formulation, and its claims checked."""
    from ..studies import thesis_optimization as study
    from .markdown import markdown_html
    from .thesis_optimization_figures import draw_thesis_optimization

    if ctx.quick:  # one case, the claim-(a) run beside the quaternion's, one after another
        case = replace(next(c for c in study.CASES() if c.key == "split-s"), default_guess_formulations=(), maneuver=None)
        result = study.run(cases=[case], node_series=(), formulations=("inertial", "quaternion"),
                           collocation_formulations=(), parallel=False, progress=ctx.progress)
        cmd = "allattitude report --quick --part thesis_optimization --out DIR"
        cached_from = None
    else:
        # 108 optimizations: a second report of the same code reuses them (unless --fresh)
        if ctx.cache:
            result, cached_from = study.cached_run(progress=ctx.progress)
        else:
            result, cached_from = study.run(progress=ctx.progress), None
        cmd = "allattitude study thesis-optimization --out DIR"
    files = study.write(result, ctx.out)
    for png in draw_thesis_optimization(result, ctx.out):
        ctx.note(png, data=[files["json"].name, files["md"].name], command=cmd)
    rows = []
    for c in result["claims"]:
        v = c["reproduced"]
        rows.append(f"<tr><td>({html.escape(c['id'])}) {html.escape(c['claim'])}</td>"
                    f"<td class='{'ok' if v == 'yes' else 'bad'}'>{html.escape(v)}</td>"
                    f"<td>{html.escape(c['criterion'])}</td>"
                    f"<td><details><summary>runs</summary><div class='json'>"
                    f"{html.escape(json.dumps(to_jsonable(c['evidence']), indent=1))}</div></details></td></tr>")
    cases = [c["case"] for c in result["setup"]["cases"]]  # (not the neighbours solved only as guesses)
    best = ", ".join(f"{html.escape(k)} {result['best_collocation_s'][k]:.2f} s" for k in cases
                     if k in result["best_collocation_s"])
    return (f"<p>The thesis ends: none of the methods was implemented in an actual parameter optimization. Here each "
            f"case is optimized by the thesis's shooting (nodal-point controls, penalty states, SLSQP with exact "
            f"gradients) in every formulation, from the same guess (the collocation optimum), and re-flown by the "
            f"simulator. {len(result['runs'])} runs in {result['setup']['wall_time_s']:.0f} s; best collocation "
            f"optima: {best}. Rerun: <code>{html.escape(cmd)}</code>"
            + (" (quick mode: one case)" if ctx.quick else "")
            + (f" (reused: this code's result, cached at <code>{html.escape(cached_from)}</code>)" if cached_from
               else "") + ".</p>"
            "<table><tr><th>thesis claim</th><th>reproduced</th><th>criterion</th><th>evidence</th></tr>"
            + "".join(rows) + "</table>"
            + f"<section class='md'><p class='src'>from <a href='{html.escape(ctx.rel(files['md']))}'>"
            f"{html.escape(files['md'].name)}</a></p>{markdown_html(files['md'].read_text(encoding='utf-8'))}</section>")


#: The report's parts in the order they run: (key, title, function of the part's context -> HTML).
PARTS: list[tuple[str, str, Callable[[PartContext], str]]] = [
    ("shin2006", "All-attitude propagation: the 2006 comparison study reproduced", _run_shin2006),
    ("maneuvers", "The maneuver library in 3-D, every formulation", _run_gallery),
    ("flight_matrix", "Flight paths through the vertical: formulations × maneuvers", _run_matrix),
    ("optimization", "Optimal flight paths through the vertical: collocation, re-simulated", _run_optimization),
    ("thesis_optimization", "The 1982 thesis's parameter optimization, run: which formulation survives the vertical",
     _run_thesis_optimization),
]
