"""A report part's output cached under the digest of the code that computed it.

A second ``make report`` of the same code reads each part from here instead of running it again:
the part's folder (every file), its summary HTML and its figure notes are stored under
``$ALLATTITUDE_CACHE_DIR/report`` (default ``~/.cache/allattitude/report``), keyed by
:func:`allattitude.studies.cache.source_digest` (the package's own files and the versions of the
libraries the numbers come from), the versions of the drawing libraries, the part and the mode.
Any edit of the package gives a new key, so a cached part is only ever the output of this very
code.  Only parts that succeeded are stored.  The page says for each reused part that it was
reused, when it was computed and how long it took then (``allattitude report --fresh`` computes
every part again).
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .context import FigureNote

__all__ = ["CachedPart", "load_part", "part_key", "store_part"]

#: the file beside a cached part's files that holds its summary and figure notes
_META = "part.meta.json"


@dataclass(frozen=True)
class CachedPart:
    """A part's output as stored: where, its summary HTML, figure notes and the run that made it."""

    folder: Path
    summary_html: str
    notes: dict[str, FigureNote]
    computed: dict[str, Any]  # seconds, cpu_s, load_avg, finished_utc of the run that computed it


def part_key(key: str, quick: bool) -> str:
    """The cache key of one part: the code's digest, the drawing libraries, the part and the mode."""
    import matplotlib
    import plotly

    from ..studies.cache import source_digest
    from ..sweep.engine import content_key

    return content_key("report-part", {"source": source_digest(), "part": key, "quick": bool(quick),
                                       "matplotlib": matplotlib.__version__, "plotly": plotly.__version__})


def _root() -> Path:
    from ..studies.cache import result_cache_dir

    return result_cache_dir() / "report"


def load_part(key: str, quick: bool, sub: Path, root: Path) -> CachedPart | None:
    """Copy a cached part's files into ``sub`` (the part's folder under the report folder ``root``);
    None when this code has not computed the part yet (or its cache entry is unreadable)."""
    folder = _root() / f"{key}_{part_key(key, quick)}"
    meta_path = folder / _META
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        notes = {f: FigureNote(tuple(n["data"]), n["command"]) for f, n in meta["notes"].items()}
        summary, computed = str(meta["summary_html"]), dict(meta["computed"])
    except (OSError, ValueError, KeyError, TypeError):
        return None  # not cached, or damaged: computed again
    for f in folder.rglob("*"):
        if f.is_file() and f != meta_path:
            dest = sub / f.relative_to(folder)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dest)
    return CachedPart(folder, summary, {k: v for k, v in notes.items()}, computed)


def store_part(key: str, quick: bool, sub: Path, summary_html: str, notes: dict[str, FigureNote],
               computed: dict[str, Any]) -> Path | None:
    """Store a part's folder ``sub``, summary and figure notes (paths relative to the report folder);
    returns the cache folder, or None when it cannot be written (the report does not depend on it)."""
    root = _root()
    final = root / f"{key}_{part_key(key, quick)}"
    tmp = root / f".{final.name}.tmp-{os.getpid()}"
    try:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(sub, tmp)
        meta = {"summary_html": summary_html, "computed": {**computed, "finished_utc": time.strftime(
                    "%Y-%m-%d %H:%M:%S UTC", time.gmtime())},
                "notes": {f: {"data": list(n.data), "command": n.command} for f, n in notes.items()}}
        (tmp / _META).write_text(json.dumps(meta, allow_nan=False), encoding="utf-8")
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)  # a reader sees the whole entry or none
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        return None
    return final
