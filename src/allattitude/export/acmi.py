"""Tacview ACMI 2.2 text export (``.txt.acmi``): the flight as one aircraft with its attitude.

The file (Tacview's "Technical Reference - ACMI flight recordings 2.2")::

    FileType=text/acmi/tacview
    FileVersion=2.2
    0,ReferenceTime=2000-01-01T12:00:00Z
    0,ReferenceLongitude=0
    0,ReferenceLatitude=0
    0,DataSource=allattitude 0.1.0
    0,DataRecorder=allattitude
    0,Title=Loop - quaternion
    0,Comments=formulation quaternion; completed (t_end reached); attitude wind axes
    #0
    100,T=0|0|3000|0|0|0,Name=Loop - quaternion,Type=Air+FixedWing,TAS=250
    #0.02
    100,T=0|0.000045|3000.012|0|0.1154|0,TAS=249.98
    ...

* ``#t``: a frame at ``t`` seconds after ``ReferenceTime`` (the trajectory's ``t_s``).
* ``T=Lon|Lat|Alt|Roll|Pitch|Yaw``: longitude and latitude as **offsets in degrees from**
  ``ReferenceLongitude`` / ``ReferenceLatitude`` (their sum is the longitude wrapped to [-180, 180),
  as in the KML; the flat frame's origin is placed by
  :class:`~allattitude.export.geo.GeoReference`, local equirectangular projection on the
  mean-radius sphere, :mod:`allattitude.export.geo`); altitude in metres above sea level (the
  flight's ``h_m``); roll, pitch, yaw in degrees, Tacview's conventions: roll positive right wing
  down, pitch positive nose up, yaw the heading clockwise from true north, in [0, 360).
  These are the package's 3-2-1 angles (:func:`allattitude.rotation.euler_from_quat`) of the
  attitude chosen by ``attitude`` (:func:`~allattitude.export.geo.attitude_quaternions`: the body
  axes when the trajectory records ``alpha_rad``, else the wind axes, i.e. the velocity vector).
* ``Name`` and ``Type`` on the first frame; ``TAS`` (true airspeed, m/s) on every frame and
  ``AOA`` (deg) when the angle of attack is known.
* Object id: hexadecimal, as Tacview reads them (default 0x100); text values have their commas
  escaped (``\\,``).

Positions are written to 1e-9 deg (0.1 mm), altitude to 1 mm, angles to 1e-6 deg.
"""

from __future__ import annotations

import os
import re
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .geo import (DEFAULT_REFERENCE, GeoReference, attitude_angles_deg, check_track, ned_offsets_deg,
                  wrap_longitude_deg)

__all__ = ["acmi_text", "write_acmi", "DEFAULT_REFERENCE_TIME", "DEFAULT_OBJECT_ID", "parse_reference_time",
           "format_reference_time"]

#: Default ``ReferenceTime``: a fixed instant, so the same flight always gives the same file; noon UTC
#: is daylight at the default reference point (0, 0).
DEFAULT_REFERENCE_TIME = "2000-01-01T12:00:00Z"
#: Default object id (hexadecimal in the file; 0 is the global object).
DEFAULT_OBJECT_ID = 0x100

_ISO_Z = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?Z$")


def parse_reference_time(value: "str | datetime") -> datetime:
    """A timezone-aware UTC datetime from an ISO 8601 ``YYYY-MM-DDTHH:MM:SS[.f]Z`` string or a datetime.

    A naive datetime is taken as UTC.  InputError naming ``reference_time`` otherwise.
    """
    if isinstance(value, datetime):
        return value.replace(tzinfo=timezone.utc) if value.tzinfo is None else value.astimezone(timezone.utc)
    if not isinstance(value, str) or not _ISO_Z.match(value):
        raise InputError(f"reference_time: expected UTC time as YYYY-MM-DDTHH:MM:SSZ (e.g. {DEFAULT_REFERENCE_TIME}), "
                         f"got {value!r}")
    try:
        return datetime.fromisoformat(value[:-1]).replace(tzinfo=timezone.utc)
    except ValueError as exc:
        raise InputError(f"reference_time: {value!r} is not a valid time ({exc})") from None


def format_reference_time(t: datetime, offset_s: float = 0.0) -> str:
    """``t + offset_s`` as ISO 8601 UTC with a ``Z`` (fractional seconds only when there are any)."""
    u = t.astimezone(timezone.utc) + timedelta(seconds=float(offset_s))
    text = u.replace(tzinfo=None).isoformat(timespec="microseconds")
    if text.endswith(".000000"):
        text = text[:-7]
    return text + "Z"


def _num(x: float, digits: int) -> str:
    """``x`` with at most ``digits`` decimals, trailing zeros dropped, never ``-0``."""
    s = f"{float(x):.{digits}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _text(value: str) -> str:
    """An ACMI text value: one line, commas escaped."""
    return " ".join(str(value).split()).replace(",", "\\,")


def acmi_text(trajectory: Any, *, reference: GeoReference = DEFAULT_REFERENCE,
              reference_time: "str | datetime" = DEFAULT_REFERENCE_TIME, name: str | None = None,
              aircraft_type: str = "Air+FixedWing", object_id: int = DEFAULT_OBJECT_ID,
              attitude: str = "auto") -> str:
    """The ACMI 2.2 text of ``trajectory`` (format in the module docstring).

    Parameters
    ----------
    trajectory : FlightTrajectory
        The flight (SI, rad; positions north/east of the origin, ``h_m`` above sea level).
    reference : GeoReference
        Where the origin is placed (default (0, 0), over open sea).
    reference_time : str or datetime
        ``ReferenceTime``, the instant of ``t = 0`` (UTC, ``YYYY-MM-DDTHH:MM:SSZ``).
    name : str, optional
        The aircraft's ``Name`` (default ``"allattitude <formulation>"``); also the ``Title``.
    aircraft_type : str
        Tacview ``Type`` tags.
    object_id : int
        The aircraft's object id (> 0, below 2**64).
    attitude : {"auto", "body", "wind"}
        Which axes are drawn (:func:`~allattitude.export.geo.attitude_quaternions`).

    Returns
    -------
    str
        The file's text, ``\\n`` line ends.

    Raises
    ------
    InputError
        Empty trajectory, non-finite samples (NonFiniteError), a bad option (named).
    """
    from .. import __version__

    check_track(trajectory)
    t0 = parse_reference_time(reference_time)
    if isinstance(object_id, bool) or not isinstance(object_id, (int, np.integer)) or not 0 < int(object_id) < 2**64:
        raise InputError(f"object_id: expected an integer in [1, 2**64), got {object_id!r}")
    oid = f"{int(object_id):x}"
    title = name if name is not None else f"allattitude {trajectory.formulation}"
    dlon, dlat = ned_offsets_deg(trajectory.x_m, trajectory.y_m, reference)
    # past the date line, whole turns off the offset: reference + offset is the KML's wrapped longitude
    lon = reference.longitude_deg + dlon
    dlon = dlon + 360.0 * np.round((wrap_longitude_deg(lon) - lon) / 360.0)
    roll, pitch, yaw, which = attitude_angles_deg(trajectory, attitude)
    alpha = trajectory.extras.get("alpha_rad") if which == "body" else None
    lines = [
        "FileType=text/acmi/tacview",
        "FileVersion=2.2",
        f"0,ReferenceTime={format_reference_time(t0)}",
        f"0,ReferenceLongitude={_num(reference.longitude_deg, 9)}",
        f"0,ReferenceLatitude={_num(reference.latitude_deg, 9)}",
        f"0,DataSource={_text('allattitude ' + __version__)}",
        "0,DataRecorder=allattitude",
        f"0,Title={_text(title)}",
        "0,Comments=" + _text(f"formulation {trajectory.formulation}; {trajectory.status} ({trajectory.reason}); "
                              f"attitude {which} axes"),
    ]
    tas = np.asarray(trajectory.speed_mps, dtype=float)
    for i in range(len(trajectory)):
        lines.append(f"#{_num(trajectory.t_s[i], 6)}")
        obj = (f"{oid},T={_num(dlon[i], 9)}|{_num(dlat[i], 9)}|{_num(trajectory.h_m[i], 3)}"
               f"|{_num(roll[i], 6)}|{_num(pitch[i], 6)}|{_num(yaw[i], 6)}")
        if i == 0:
            obj += f",Name={_text(title)},Type={_text(aircraft_type)}"
        if np.isfinite(tas[i]):
            obj += f",TAS={_num(tas[i], 3)}"
        if alpha is not None and np.isfinite(alpha[i]):
            obj += f",AOA={_num(np.degrees(alpha[i]), 6)}"
        lines.append(obj)
    return "\n".join(lines) + "\n"


def write_acmi(trajectory: Any, path: str | os.PathLike[str], **options: Any) -> Path:
    """Write :func:`acmi_text` (same keyword options) to ``path`` (UTF-8); return the path.

    Tacview recognises the text form by the ``.txt.acmi`` extension.
    """
    text = acmi_text(trajectory, **options)
    p = Path(path)
    p.write_text(text, encoding="utf-8")
    return p
