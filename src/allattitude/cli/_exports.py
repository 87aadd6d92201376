"""``--format`` / ``--origin`` of ``allattitude fly`` and ``allattitude optimize``: trajectory exports.

The CLI glue of :mod:`allattitude.export` (parsing happens before any flight or solve, so a bad
value is one stderr line and exit 2 without work lost).  ``trajectory.csv`` is written by each
command anyway; ``--format`` adds the other formats beside it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

__all__ = ["FORMAT_HELP", "ORIGIN_HELP", "parse_exports", "write_exports_of", "echo_exports"]

FORMAT_HELP = ("Trajectory files, comma-separated: csv (trajectory.csv, always written), parquet, "
               "acmi (Tacview trajectory.txt.acmi), kml (Google Earth); see docs/formats.md.")
ORIGIN_HELP = "acmi, kml: latitude,longitude (deg) where the flight's origin is placed (default 0,0)."


def parse_exports(formats: str, origin: Optional[str]) -> tuple[tuple[str, ...], dict[str, Any]]:
    """The ``--format`` names besides csv (written anyway) and the writers' options.

    Raises
    ------
    UnknownNameError, InputError
        An unknown format (the valid ones listed) or a bad ``--origin``.
    """
    from ..export import parse_formats, parse_reference

    names = tuple(f for f in parse_formats(formats, "--format") if f != "csv")
    return names, ({} if origin is None else {"reference": parse_reference(origin, "--origin")})


def write_exports_of(trajectory: Any, directory: Path, names: tuple[str, ...], options: dict[str, Any],
                     title: str) -> list[str]:
    """Write ``trajectory`` in the formats ``names`` into ``directory``; return the file names written."""
    if not names or trajectory is None:
        return []
    from ..export import write_exports

    return [p.name for p in write_exports(trajectory, directory, names, name=title, **options).values()]


def echo_exports(out: Path, files: list[str]) -> None:
    """Say which export files are in ``out`` (nothing when there are none)."""
    if files:
        typer.echo("wrote " + ", ".join(str(out / f) for f in files))
