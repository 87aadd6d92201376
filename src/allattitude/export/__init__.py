"""Exports of a flight trajectory to formats other tools read: CSV, Parquet, Tacview ACMI, KML.

    >>> from allattitude.export import write_exports, GeoReference
    >>> paths = write_exports(traj, "out", "parquet,acmi,kml",
    ...                       reference=GeoReference(46.5, 6.6))   # doctest: +SKIP
    >>> paths["acmi"]                                               # doctest: +SKIP
    PosixPath('out/trajectory.txt.acmi')

Each format is a module with pure functions of a
:class:`~allattitude.flight.sim.trajectory.FlightTrajectory` (``fly``/``simulate``'s result, or
an optimizer's re-flight):

======== ========================= ===================================================
format   file                      module
======== ========================= ===================================================
csv      ``trajectory.csv``        :mod:`.csvfile` (the trajectory's own CSV writer)
parquet  ``trajectory.parquet``    :mod:`.parquet` (units in the schema)
acmi     ``trajectory.txt.acmi``   :mod:`.acmi` (Tacview 2.2 text, with attitude)
kml      ``trajectory.kml``        :mod:`.kml` (Google Earth ``gx:Track``)
======== ========================= ===================================================

Placing the flat-earth flight on the globe (ACMI, KML) and its attitude angles are in
:mod:`.geo`.  The formats are described for users in ``docs/formats.md``.
"""

from __future__ import annotations

import inspect
import os
from pathlib import Path
from typing import Any, Callable, Iterable

from ..errors import InputError
from .acmi import DEFAULT_REFERENCE_TIME, acmi_text, write_acmi
from .csvfile import write_csv
from .geo import DEFAULT_REFERENCE, GeoReference, check_samples, lonlat_to_ned, ned_to_lonlat
from .kml import kml_tree, write_kml
from .parquet import write_parquet

__all__ = ["FORMATS", "EXPORT_FILES", "write_exports", "parse_formats", "parse_reference", "GeoReference",
           "DEFAULT_REFERENCE", "DEFAULT_REFERENCE_TIME", "write_csv", "write_parquet", "write_acmi", "acmi_text",
           "write_kml", "kml_tree", "ned_to_lonlat", "lonlat_to_ned"]

#: Format name -> (file name, writer(trajectory, path, **options) -> Path).
FORMATS: dict[str, tuple[str, Callable[..., Path]]] = {
    "csv": ("trajectory.csv", write_csv),
    "parquet": ("trajectory.parquet", write_parquet),
    "acmi": ("trajectory.txt.acmi", write_acmi),
    "kml": ("trajectory.kml", write_kml),
}
#: Format name -> the file :func:`write_exports` writes.
EXPORT_FILES = {k: v[0] for k, v in FORMATS.items()}


def _writer_options(writer: Callable[..., Path]) -> set[str]:
    """Keyword options a writer takes (those of the function it forwards ``**options`` to)."""
    forwards: dict[Callable[..., Path], Callable[..., Any]] = {write_acmi: acmi_text, write_kml: kml_tree}
    target = forwards.get(writer, writer)
    return {n for n, p in inspect.signature(target).parameters.items() if p.kind is p.KEYWORD_ONLY}


def parse_formats(formats: "str | Iterable[str]", what: str = "formats") -> tuple[str, ...]:
    """Format names from ``"csv,parquet"`` or a sequence; duplicates dropped, order kept.

    Raises
    ------
    UnknownNameError
        A name not in :data:`FORMATS` (the message lists the valid ones).
    InputError
        No format at all.
    """
    from .._validate import choose

    items = formats.split(",") if isinstance(formats, str) else list(formats)
    out: list[str] = []
    for raw in items:
        name = raw.strip().lower() if isinstance(raw, str) else raw
        if name == "":
            continue
        choose(what, name, FORMATS, "export format")
        if name not in out:
            out.append(name)
    if not out:
        raise InputError(f"{what}: no export format given; valid: {', '.join(sorted(FORMATS))}")
    return tuple(out)


def parse_reference(text: str, what: str = "--origin") -> GeoReference:
    """A :class:`GeoReference` from ``"LAT,LON"`` (degrees); InputError naming ``what`` otherwise."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 2:
        raise InputError(f"{what}: expected LAT,LON in degrees (e.g. 46.5,6.6), got {text!r}")
    try:
        lat, lon = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"{what}: expected LAT,LON in degrees (e.g. 46.5,6.6), got {text!r}") from None
    try:
        return GeoReference(latitude_deg=lat, longitude_deg=lon)
    except InputError as exc:
        raise InputError(f"{what}: {exc}") from None


def write_exports(trajectory: Any, out_dir: str | os.PathLike[str], formats: "str | Iterable[str]",
                  **options: Any) -> dict[str, Path]:
    """Write ``trajectory`` in each of ``formats`` into ``out_dir`` (created); return {format: path}.

    Parameters
    ----------
    trajectory : FlightTrajectory
        The flight to export.
    out_dir : path
        Output directory; file names are :data:`EXPORT_FILES`.
    formats : str or iterable of str
        ``"csv,parquet,acmi,kml"`` or a list of those names.
    **options
        Passed to the writers that take them: ``reference`` (:class:`GeoReference`),
        ``reference_time`` (UTC ``YYYY-MM-DDTHH:MM:SSZ``), ``name`` (acmi, kml); ``aircraft_type``,
        ``object_id``, ``attitude`` (acmi).

    Raises
    ------
    UnknownNameError
        An unknown format (the message lists the valid ones).
    InputError
        An option no writer takes (listing those they do), or a writer's own input error.
    """
    names = parse_formats(formats)
    known = set().union(*(_writer_options(w) for _, w in FORMATS.values()))
    unknown = sorted(set(options) - known)
    if unknown:
        raise InputError(f"write_exports: unknown option {unknown[0]!r}; valid: {', '.join(sorted(known))}")
    check_samples(trajectory)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    for name in names:
        file_name, writer = FORMATS[name]
        accepted = _writer_options(writer)
        written[name] = writer(trajectory, out / file_name, **{k: v for k, v in options.items() if k in accepted})
    return written
