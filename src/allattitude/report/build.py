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
import sys
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import ReportError
from .context import FigureNote, PartContext, ReportPart, Tick  # noqa: F401  (re-exported)
from .page import write_html
from .parts import PARTS as _PARTS
from .parts import files_under

__all__ = ["FigureNote", "PartContext", "ReportError", "ReportPart", "build_report", "part_keys"]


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


def build_report(out_dir: str | Path, *, quick: bool = False, parts: list[str] | None = None,
                 progress: bool | None = None) -> list[ReportPart]:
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

    out_dir = Path(out_dir)
    valid = part_keys()
    if parts is not None:
        from .._validate import choose

        for k in parts:
            choose("parts", k, valid, "report part")
    out_dir.mkdir(parents=True, exist_ok=True)
    plotlyjs = write_plotlyjs(out_dir)
    todo = [(k, t, fn) for k, t, fn in _PARTS if parts is None or k in parts]
    results: list[ReportPart] = []
    notes: dict[str, FigureNote] = {}
    show = sys.stderr.isatty() if progress is None else bool(progress)
    with _progress_display(show, len(todo)) as display:
        for key, title, fn in todo:
            mode = " --quick" if quick else ""
            part = ReportPart(key, title, command=f"allattitude report --part {key}{mode} --out DIR")
            sub = out_dir / key
            sub.mkdir(exist_ok=True)

            def tick(done: int, total: int | None, label: str, _key: str = key) -> None:
                if display is not None:
                    display.update(_key, done, total, label)

            ctx = PartContext(sub, out_dir, quick, plotlyjs, tick)
            t0 = time.perf_counter()
            tick(0, None, "starting")
            try:
                part.summary_html = fn(ctx)
                part.status = "ok"
            except Exception as exc:  # a failing part is recorded, then re-raised as ReportError below
                part.status = "failed"
                part.error = f"{type(exc).__name__}: {exc}\n" + traceback.format_exc(limit=8)
            part.seconds = time.perf_counter() - t0
            part.files = files_under(sub, out_dir)
            notes.update(ctx.notes)
            if display is not None:
                display.finish(key, part.status)
            results.append(part)
    write_html(out_dir, results, quick, notes)
    (out_dir / "report.json").write_text(
        json.dumps(
            {
                "version": __version__,
                "quick": quick,
                "plotlyjs": plotlyjs.name,
                "parts": [{k: getattr(p, k) for k in ("key", "title", "status", "seconds", "files", "error", "command")}
                          for p in results],
                "figures": {f: {"data": list(n.data), "command": n.command} for f, n in sorted(notes.items())},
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
