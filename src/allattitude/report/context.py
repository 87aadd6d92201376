"""What the report's parts are given and give back: :class:`PartContext`, :class:`ReportPart`, :class:`FigureNote`.

Shared by the parts (:mod:`.parts`), the page (:mod:`.page`) and the build (:mod:`.build`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["FigureNote", "PartContext", "ReportPart", "Tick"]

#: ``progress(done, total, label)`` of one stage; ``total`` None while it is not known.
Tick = Callable[[int, "int | None", str], None]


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
    command: str = ""
    #: how long it took here: wall_s, cpu_s (this process and its finished children), load_avg
    #: (1, 5, 15 min) at its start; for a part reused from the cache also ``computed`` (the same
    #: figures of the run that computed it)
    timing: dict[str, Any] = field(default_factory=dict)
    #: the cache folder it was copied from (None: computed by this run)
    cached_from: str | None = None


@dataclass(frozen=True)
class FigureNote:
    """What the page says under one figure: the data files beside it and the command that reruns it
    (paths relative to the report folder)."""

    data: tuple[str, ...]
    command: str


@dataclass
class PartContext:
    """What a part's function gets: its folder, the mode, a progress hook and a place to note figures.

    Attributes
    ----------
    out : Path
        The part's own folder (``root / key``).
    root : Path
        The report folder.
    quick : bool
        Shortened horizons.
    plotlyjs : Path
        The report's one shared copy of plotly.js (for :func:`~allattitude.report.viewer.write_viewer_html`).
    progress : callable
        ``progress(done, total, label)`` for this stage.
    cache : bool
        Whether a study may reuse its cached result of this very code.
    notes : dict
        :class:`FigureNote` per figure path (relative to ``root``), filled by :meth:`note`.
    """

    out: Path
    root: Path
    quick: bool
    plotlyjs: Path
    progress: Tick = lambda done, total, label: None
    #: reuse results this very code computed before (``allattitude report --fresh``: False)
    cache: bool = True
    notes: dict[str, FigureNote] = field(default_factory=dict)

    def rel(self, path: str | Path) -> str:
        """``path`` (absolute, or relative to :attr:`out`) relative to the report folder."""
        p = Path(path)
        return (p if p.is_absolute() else self.out / p).resolve().relative_to(self.root.resolve()).as_posix()

    def note(self, figure: str | Path, *, data: Sequence[str | Path], command: str) -> None:
        """Record the data beside ``figure`` and the command that reruns it (paths relative to :attr:`out`)."""
        self.notes[self.rel(figure)] = FigureNote(tuple(self.rel(d) for d in data), command)
