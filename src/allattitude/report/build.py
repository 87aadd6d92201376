"""Assemble the main report: the 2006 study reproduced, the maneuver gallery in 3-D, the flight-path
capability matrix, and the optimal flight paths.

``build_report(out_dir)`` runs each part through its library entry point, collects the files each
part writes, and writes ``out_dir/index.html`` and ``out_dir/report.json`` (what ran, how long it
took, and each part's status).  In the page the studies' Markdown tables are HTML tables (the
``.md`` files stay beside them as data), every figure names the data files beside it and the
command that reruns it, and the interactive 3-D views (:mod:`allattitude.report.viewer`) all load
the one shared ``out_dir/plotly.min.js``, so the folder works offline.

A part that fails is reported as failed, with its reason, in both files while the other parts still
build; the whole build then raises :class:`ReportError` at the end, so ``make report`` never
pretends to have succeeded.  On a terminal, a progress display shows the stages done, the current
stage's own count where it has one, and the time left.

Layout: the parts are in :mod:`.parts`, the types they share in :mod:`.context`, the page in
:mod:`.page`; this module runs them (:func:`build_report`) and re-exports the shared types.
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import ReportError
from .context import FigureNote, PartContext, ReportPart, Tick  # noqa: F401  (re-exported)
from .page import write_html
from .parts import PARTS as _PARTS
from .parts import files_under

__all__ = ["SECOND_PROCESS_PARTS", "SOLO_PARTS", "FigureNote", "PartContext", "ReportError", "ReportPart", "build_report", "part_keys"]


def part_keys() -> list[str]:
    """The report's part keys, in the order they run (what ``allattitude report --part`` takes)."""
    return [k for k, _, _ in _PARTS]


class _Display:
    """A rich display on stderr: the stages (done of total, elapsed, time left) and each stage's own count."""

    def __init__(self, bar: Any, n_parts: int) -> None:
        self._bar = bar
        self._overall = bar.add_task("", total=n_parts, stage="report")
        self._tasks: dict[str, Any] = {}

    def update(self, key: str, done: int, total: int | None, label: str) -> None:
        if key not in self._tasks:
            self._tasks[key] = self._bar.add_task(label, total=total, stage=key)
        self._bar.update(self._tasks[key], completed=done, total=total, description=label)

    def finish(self, key: str, status: str) -> None:
        task = self._tasks[key]
        total = self._bar.tasks[task].total or 1
        self._bar.update(task, completed=total, total=total, description=status)
        self._bar.advance(self._overall)


@contextmanager
def _progress_display(enabled: bool, n_parts: int) -> Iterator[_Display | None]:
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(TextColumn("[bold]{task.fields[stage]:<14}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(), TextColumn("{task.description}"),
                  console=Console(stderr=True)) as bar:
        yield _Display(bar, n_parts)


#: parts that run in a second process while this one runs the other single-core parts (the
#: 2006 study: mostly numba compilation, one core)
SECOND_PROCESS_PARTS = ("shin2006",)
#: parts that use both cores themselves (a Dask cluster of one worker per core, and wall-time
#: budgets that another part's load would eat into): they run alone, after the others
SOLO_PARTS = ("thesis_optimization",)


@dataclass
class _Outcome:
    """What one part's run gives back to the build (picklable: it may come from the second process)."""

    status: str
    summary_html: str
    error: str
    notes: dict[str, FigureNote]
    timing: dict[str, Any]
    cached_from: str | None = None


def _load_avg() -> list[float] | None:
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:  # pragma: no cover - not on this platform
        return None


def _cpu_s() -> float:
    """CPU seconds of this process and of its finished children (a part's Dask workers end with it)."""
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _run_part(key: str, out_dir: Path, quick: bool, plotlyjs: Path, cache: bool,
              tick: Tick | None = None) -> _Outcome:
    """Run one part into ``out_dir/key`` (or copy it from the cache) and time it: wall, CPU, load."""
    from .cache import load_part, store_part

    fn = dict((k, f) for k, _, f in _PARTS)[key]
    sub = out_dir / key
    sub.mkdir(exist_ok=True)
    load0 = _load_avg()
    t0, c0 = time.perf_counter(), _cpu_s()
    hit = load_part(key, quick, sub, out_dir) if cache else None
    if hit is not None:
        timing = {"wall_s": time.perf_counter() - t0, "cpu_s": _cpu_s() - c0, "load_avg": load0, "computed": hit.computed}
        return _Outcome("ok", hit.summary_html, "", hit.notes, timing, str(hit.folder))
    ctx = PartContext(sub, out_dir, quick, plotlyjs, tick or (lambda done, total, label: None), cache)
    ctx.progress(0, None, "starting")
    try:
        summary, status, error = fn(ctx), "ok", ""
    except Exception as exc:  # a failing part is recorded, then re-raised as ReportError by build_report
        summary, status = "", "failed"
        error = f"{type(exc).__name__}: {exc}\n" + traceback.format_exc(limit=8)
    timing = {"wall_s": time.perf_counter() - t0, "cpu_s": _cpu_s() - c0, "load_avg": load0,
              "load_avg_end": _load_avg()}
    if status == "ok" and cache:
        store_part(key, quick, sub, summary, ctx.notes, {k: timing[k] for k in ("wall_s", "cpu_s", "load_avg")})
    return _Outcome(status, summary, error, ctx.notes, timing)


def _part_line(key: str, o: _Outcome) -> str:
    """One line per finished part on stderr: status, wall and CPU time, load average."""
    t = o.timing
    load = t.get("load_avg")
    how = (f"reused from the cache (computed {t['computed'].get('finished_utc', '?')} in "
           f"{t['computed'].get('wall_s', float('nan')):.1f} s wall)" if o.cached_from else "computed")
    return (f"report: {key}: {o.status}, {how}, {t['wall_s']:.1f} s wall, {t['cpu_s']:.1f} s CPU"
            + (f", load average {load[0]:.2f}" if load else ""))


def build_report(out_dir: str | Path, *, quick: bool = False, parts: list[str] | None = None,
                 progress: bool | None = None, cache: bool = True, concurrent: bool = True) -> list[ReportPart]:
    """Run every report part and write ``out_dir/index.html`` and ``out_dir/report.json``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if missing).
    quick : bool
        Shortened horizons, for tests and smoke runs.
    parts : list of str, optional
        Subset of part keys to run (default: all; see :func:`part_keys`).
    progress : bool, optional
        Show a progress display on stderr (default: when stderr is a terminal).
    cache : bool
        Reuse a part this very code has computed before (:mod:`allattitude.report.cache`; the page
        and ``report.json`` say so), and store each part that succeeds.  False: compute every part.
    concurrent : bool
        Run the single-core parts on two processes (this one and one more, started for the purpose);
        the parts of :data:`SOLO_PARTS` then run alone.  False: one after another, here.

    Returns
    -------
    list of ReportPart

    Raises
    ------
    UnknownNameError
        An unknown key in ``parts`` (before anything runs).
    ReportError
        After writing the report, if any part failed.
    """
    from .viewer import write_plotlyjs

    t_build, c_build, load_build = time.perf_counter(), _cpu_s(), _load_avg()
    out_dir = Path(out_dir)
    valid = part_keys()
    if parts is not None:
        from .._validate import choose

        for k in parts:
            choose("parts", k, valid, "report part")
    out_dir.mkdir(parents=True, exist_ok=True)
    plotlyjs = write_plotlyjs(out_dir)
    todo = [k for k in valid if parts is None or k in parts]
    outcomes: dict[str, _Outcome] = {}
    show = sys.stderr.isatty() if progress is None else bool(progress)
    with _progress_display(show, len(todo)) as display:
        def tick_for(key: str) -> Tick:
            def tick(done: int, total: int | None, label: str) -> None:
                if display is not None:
                    display.update(key, done, total, label)
            return tick

        def finished(key: str, o: _Outcome) -> None:
            outcomes[key] = o
            if display is not None:
                display.update(key, 0, None, o.status)
                display.finish(key, o.status)
            print(_part_line(key, o), file=sys.stderr, flush=True)

        here = [k for k in todo if k not in SOLO_PARTS]
        away: list[str] = []
        if concurrent and len(here) > 1:
            away = [k for k in here if k in SECOND_PROCESS_PARTS]
            here = [k for k in here if k not in away]
        pool = _second_process(away, out_dir, quick, plotlyjs, cache) if away else None
        if pool is None:
            here, away = here + away, []
        try:
            if pool is not None:
                for k in away:
                    tick_for(k)(0, None, "running in a second process")
            for key in here:
                finished(key, _run_part(key, out_dir, quick, plotlyjs, cache, tick_for(key)))
            if pool is not None:
                executor, futures = pool
                if "shin2006" in away and not futures[away.index("shin2006")].done():
                    # this core is free: compile the 2006 study's kernels from the other end
                    from ..studies.shin2006.warm import warm_kernels

                    t0, c0 = time.perf_counter(), _cpu_s()
                    fut = futures[away.index("shin2006")]
                    n = warm_kernels(stop=fut.done, quick=quick)
                    print(f"report: shin2006: {n} of its kernels compiled here meanwhile, "
                          f"{time.perf_counter() - t0:.1f} s wall, {_cpu_s() - c0:.1f} s CPU", file=sys.stderr,
                          flush=True)
                for key, fut in zip(away, futures):
                    try:
                        finished(key, fut.result())
                    except Exception as exc:  # noqa: BLE001 - the second process died: the part failed
                        finished(key, _Outcome("failed", "", f"{type(exc).__name__}: {exc} (in the second process)",
                                               {}, {"wall_s": 0.0, "cpu_s": 0.0, "load_avg": None}))
        finally:
            if pool is not None:
                pool[0].shutdown(wait=True)
        for key in todo:
            if key in SOLO_PARTS:
                finished(key, _run_part(key, out_dir, quick, plotlyjs, cache, tick_for(key)))
    titles = {k: t for k, t, _ in _PARTS}
    results: list[ReportPart] = []
    notes: dict[str, FigureNote] = {}
    for key in todo:  # the page's order, whichever process ran them when
        o = outcomes[key]
        mode = " --quick" if quick else ""
        part = ReportPart(key, titles[key], status=o.status, seconds=o.timing["wall_s"], summary_html=o.summary_html,
                          files=files_under(out_dir / key, out_dir), error=o.error,
                          command=f"allattitude report --part {key}{mode} --out DIR", timing=o.timing,
                          cached_from=o.cached_from)
        notes.update(o.notes)
        results.append(part)
    build_timing = {"wall_s": time.perf_counter() - t_build, "cpu_s": _cpu_s() - c_build, "load_avg": load_build,
                    "load_avg_end": _load_avg(), "concurrent": bool(concurrent), "cache": bool(cache)}
    write_html(out_dir, results, quick, notes, build_timing)
    (out_dir / "report.json").write_text(
        json.dumps(
            {
                "version": __version__,
                "quick": quick,
                "plotlyjs": plotlyjs.name,
                "timing": build_timing,
                "parts": [{k: getattr(p, k) for k in ("key", "title", "status", "seconds", "timing", "cached_from",
                                                      "files", "error", "command")}
                          for p in results],
                "figures": {f: {"data": list(n.data), "command": n.command} for f, n in sorted(notes.items())},
            },
            indent=2,
        )
    )
    print(f"report: {len(results)} parts in {build_timing['wall_s']:.1f} s wall, {build_timing['cpu_s']:.1f} s CPU "
          f"(this process and its finished children)", file=sys.stderr, flush=True)
    failed = [p for p in results if p.status != "ok"]
    if failed:
        first = failed[0].error.splitlines()[0] if failed[0].error else ""
        raise ReportError(
            f"report parts failed: {', '.join(p.key for p in failed)} (first: {first}); see {out_dir / 'index.html'}"
        )
    return results


def _second_process(keys: list[str], out_dir: Path, quick: bool, plotlyjs: Path,
                    cache: bool) -> tuple[Any, list[Any]] | None:
    """Start ``keys`` in one more process (spawned: a clean interpreter, no threads inherited), in order;
    None when no process can be started (the caller then runs them here)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    try:
        ex = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
        return ex, [ex.submit(_run_part, k, out_dir, quick, plotlyjs, cache) for k in keys]
    except OSError:  # pragma: no cover - no process to be had
        return None
