"""KML export for Google Earth: the flight as a time-stamped ``gx:Track`` and a ``LineString``.

One ``Document`` with two placemarks, both at ``altitudeMode`` ``absolute`` (altitude = the flight's
``h_m``, metres above sea level):

* ``<Placemark><gx:Track>``: one ``<when>`` (ISO 8601 UTC: ``reference_time`` + ``t_s``) and one
  ``<gx:coord>lon lat alt</gx:coord>`` per sample, so Google Earth's time slider moves along it;
* ``<Placemark><LineString>``: the same points as ``lon,lat,alt`` tuples, the path drawn whole.

Longitude and latitude come from the flat frame's north/east metres through
:func:`allattitude.export.geo.ned_to_lonlat` (local equirectangular projection about a
:class:`~allattitude.export.geo.GeoReference` point).  KML carries the path, not the attitude: use
the ACMI export for that.  Written with :mod:`xml.etree.ElementTree`; namespaces
``http://www.opengis.net/kml/2.2`` and ``http://www.google.com/kml/ext/2.2`` (``gx``).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from datetime import datetime
from pathlib import Path
from typing import Any

from .acmi import DEFAULT_REFERENCE_TIME, format_reference_time, parse_reference_time
from .geo import DEFAULT_REFERENCE, GeoReference, check_track, ned_to_lonlat

__all__ = ["kml_tree", "write_kml", "KML_NS", "GX_NS"]

KML_NS = "http://www.opengis.net/kml/2.2"
GX_NS = "http://www.google.com/kml/ext/2.2"


def _k(tag: str) -> str:
    return f"{{{KML_NS}}}{tag}"


def _sub(parent: ET.Element, tag: str, text: str | None = None) -> ET.Element:
    el = ET.SubElement(parent, tag)
    if text is not None:
        el.text = text
    return el


def kml_tree(trajectory: Any, *, reference: GeoReference = DEFAULT_REFERENCE,
             reference_time: "str | datetime" = DEFAULT_REFERENCE_TIME, name: str | None = None) -> ET.ElementTree:
    """The KML document of ``trajectory`` (module docstring) as an ElementTree.

    Parameters
    ----------
    trajectory : FlightTrajectory
    reference : GeoReference
        Where the flat frame's origin is placed (default (0, 0)).
    reference_time : str or datetime
        UTC instant of ``t = 0`` (``YYYY-MM-DDTHH:MM:SSZ``).
    name : str, optional
        Document and placemark name (default ``"allattitude <formulation>"``).

    Raises
    ------
    InputError
        Empty trajectory, non-finite samples, a bad option (named in the message).
    """
    check_track(trajectory)
    t0 = parse_reference_time(reference_time)
    title = name if name is not None else f"allattitude {trajectory.formulation}"
    lon, lat = ned_to_lonlat(trajectory.x_m, trajectory.y_m, reference)
    alt = [float(h) for h in trajectory.h_m]
    coords = [f"{lo:.9f} {la:.9f} {h:.3f}" for lo, la, h in zip(lon, lat, alt)]

    ET.register_namespace("", KML_NS)
    ET.register_namespace("gx", GX_NS)
    root = ET.Element(_k("kml"))
    doc = _sub(root, _k("Document"))
    _sub(doc, _k("name"), title)
    _sub(doc, _k("description"), f"allattitude flight, formulation {trajectory.formulation}: {trajectory.status} "
                                 f"({trajectory.reason}); origin at latitude {reference.latitude_deg:g}, "
                                 f"longitude {reference.longitude_deg:g} deg")
    style = _sub(doc, _k("Style"))
    style.set("id", "flight")
    line_style = _sub(style, _k("LineStyle"))
    _sub(line_style, _k("color"), "ff00aaff")
    _sub(line_style, _k("width"), "3")

    track_pm = _sub(doc, _k("Placemark"))
    _sub(track_pm, _k("name"), title)
    _sub(track_pm, _k("styleUrl"), "#flight")
    track = _sub(track_pm, f"{{{GX_NS}}}Track")
    _sub(track, _k("altitudeMode"), "absolute")
    for t in trajectory.t_s:
        _sub(track, _k("when"), format_reference_time(t0, float(t)))
    for c in coords:
        _sub(track, f"{{{GX_NS}}}coord", c)

    path_pm = _sub(doc, _k("Placemark"))
    _sub(path_pm, _k("name"), f"{title} (path)")
    _sub(path_pm, _k("styleUrl"), "#flight")
    ls = _sub(path_pm, _k("LineString"))
    _sub(ls, _k("altitudeMode"), "absolute")
    _sub(ls, _k("coordinates"), " ".join(c.replace(" ", ",") for c in coords))
    return ET.ElementTree(root)


def write_kml(trajectory: Any, path: str | os.PathLike[str], **options: Any) -> Path:
    """Write :func:`kml_tree` (same keyword options) to ``path`` as UTF-8 with an XML declaration."""
    tree = kml_tree(trajectory, **options)
    ET.indent(tree, space=" ")
    p = Path(path)
    tree.write(p, encoding="UTF-8", xml_declaration=True)
    return p
