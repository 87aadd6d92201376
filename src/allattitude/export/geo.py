"""Placing a flight on the Earth: local north/east metres <-> longitude/latitude, and its attitude angles.

The simulations fly over a flat, non-rotating earth (``docs/`` conventions: x north, y east,
altitude h = -z).  Viewers that draw on a globe (Tacview, Google Earth) need longitude and
latitude, so the exports place the flat frame's origin at a :class:`GeoReference` point and map
north/east metres onto a sphere of radius :data:`~allattitude.constants.EARTH_RADIUS_M` with a
**local equirectangular projection** about that point::

    latitude  = lat0 + degrees(north / R)
    longitude = lon0 + degrees(east / (R cos lat0))

It is exactly invertible (:func:`lonlat_to_ned`), keeps distances true along the reference
meridian and along the reference parallel, and elsewhere scales east distances by
``cos(lat0) / cos(lat)``: 1 + tan(lat0) * north / R to first order (3.1e-3 at 20 km north of a
45 deg reference, nothing at the equator).  That is the price of drawing a flat-earth flight on a
round one, not an error of the flight.  Altitude is passed through: the flight's ``h_m`` is
written as metres above sea level.

Attitude: :func:`attitude_quaternions` gives the attitude the viewers draw, and
:func:`attitude_angles_deg` its 3-2-1 angles through the package's one Euler extraction
(:func:`allattitude.rotation.euler_from_quat`).  Those angles already follow Tacview's conventions:
roll positive right wing down, pitch positive nose up, yaw the heading clockwise from true north.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import EARTH_RADIUS_M
from ..errors import InputError, NonFiniteError

__all__ = ["GeoReference", "DEFAULT_REFERENCE", "MAX_REFERENCE_LATITUDE_DEG", "ATTITUDES", "ned_to_lonlat",
           "lonlat_to_ned", "ned_offsets_deg", "wrap_longitude_deg", "attitude_quaternions", "attitude_angles_deg",
           "check_track", "check_samples"]

#: Largest |latitude| of a reference point: the projection divides by cos(lat0).
MAX_REFERENCE_LATITUDE_DEG = 85.0
#: What :func:`attitude_quaternions` can give: "body" (needs an ``alpha_rad`` column), "wind"
#: (the velocity's attitude, heading/flight path/bank) or "auto" (body when alpha is known).
ATTITUDES = ("auto", "body", "wind")


@dataclass(frozen=True)
class GeoReference:
    """Where the flat frame's origin (x = y = 0) is placed on the Earth.

    Parameters
    ----------
    latitude_deg : float
        Latitude of the origin, deg north, ``|latitude_deg| <= MAX_REFERENCE_LATITUDE_DEG``.
    longitude_deg : float
        Longitude of the origin, deg east, in [-180, 180].

    The default, (0, 0), lies over open sea (the Gulf of Guinea): altitude above sea level is
    then height above the surface, so a viewer never draws a low flight underground.

    Raises
    ------
    InputError
        Non-numeric or out-of-range values (the message names the field).
    """

    latitude_deg: float = 0.0
    longitude_deg: float = 0.0

    def __post_init__(self) -> None:
        for name, lim in (("latitude_deg", MAX_REFERENCE_LATITUDE_DEG), ("longitude_deg", 180.0)):
            v = getattr(self, name)
            try:
                f = float(v)
            except (TypeError, ValueError):
                raise InputError(f"reference {name}: expected a number, got {v!r}") from None
            if isinstance(v, bool) or not math.isfinite(f) or abs(f) > lim:
                raise InputError(f"reference {name}: must be a finite number in [-{lim:g}, {lim:g}], got {v!r}")
            object.__setattr__(self, name, f)


DEFAULT_REFERENCE = GeoReference()


def ned_offsets_deg(north_m: Any, east_m: Any, reference: GeoReference = DEFAULT_REFERENCE
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Longitude and latitude offsets (deg) from the reference point of points ``north_m``, ``east_m``.

    Local equirectangular projection on the sphere of radius ``EARTH_RADIUS_M`` (module notes):
    ``dlat = degrees(north / R)``, ``dlon = degrees(east / (R cos lat0))``, not wrapped.

    Raises
    ------
    InputError
        If a point lies beyond a pole (|lat0 + dlat| > 90 deg).
    """
    n = np.asarray(north_m, dtype=float)
    e = np.asarray(east_m, dtype=float)
    dlat = np.degrees(n / EARTH_RADIUS_M)
    lat = reference.latitude_deg + dlat
    if np.any(np.abs(lat) > 90.0):
        raise InputError(f"position: the flight reaches latitude {float(np.max(np.abs(lat))):.3f} deg, beyond a pole "
                         f"(reference latitude {reference.latitude_deg:g} deg)")
    dlon = np.degrees(e / (EARTH_RADIUS_M * math.cos(math.radians(reference.latitude_deg))))
    return dlon, dlat


def ned_to_lonlat(north_m: Any, east_m: Any, reference: GeoReference = DEFAULT_REFERENCE
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Longitude (wrapped to [-180, 180)) and latitude (deg) of points ``north_m``, ``east_m`` metres from
    the reference point (:func:`ned_offsets_deg` added to it).

    Raises
    ------
    InputError
        If a point lies beyond a pole.
    """
    dlon, dlat = ned_offsets_deg(north_m, east_m, reference)
    return wrap_longitude_deg(reference.longitude_deg + dlon), reference.latitude_deg + dlat


def wrap_longitude_deg(lon_deg: Any) -> np.ndarray:
    """Longitudes (deg) wrapped to [-180, 180)."""
    return (np.asarray(lon_deg, dtype=float) + 180.0) % 360.0 - 180.0


def lonlat_to_ned(lon_deg: Any, lat_deg: Any, reference: GeoReference = DEFAULT_REFERENCE
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`ned_to_lonlat`: north and east metres of longitude/latitude points (deg)."""
    dlon = wrap_longitude_deg(np.asarray(lon_deg, dtype=float) - reference.longitude_deg)
    north = np.radians(np.asarray(lat_deg, dtype=float) - reference.latitude_deg) * EARTH_RADIUS_M
    east = np.radians(dlon) * EARTH_RADIUS_M * math.cos(math.radians(reference.latitude_deg))
    return north, east


def check_samples(trajectory: Any) -> None:
    """InputError if ``trajectory`` has no samples."""
    if len(trajectory) == 0:
        raise InputError("trajectory: has no samples, nothing to export")


def check_track(trajectory: Any, columns: tuple[str, ...] = ("t_s", "x_m", "y_m", "h_m")) -> None:
    """InputError unless ``trajectory`` has samples and finite ``columns`` and quaternions (named in the message)."""
    check_samples(trajectory)
    for name in columns + ("quat",):
        v = np.asarray(getattr(trajectory, name), dtype=float)
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            raise NonFiniteError(f"trajectory.{name}: NaN or infinity at sample {i} "
                                 f"(t = {float(trajectory.t_s[i]):g} s)")


def attitude_quaternions(trajectory: Any, attitude: str = "auto") -> tuple[np.ndarray, str]:
    """The attitude quaternions (N, 4) a viewer should draw, and which attitude they are.

    Parameters
    ----------
    trajectory : FlightTrajectory
        Its ``quat`` is the wind attitude C_wind<-ref (scalar first).
    attitude : {"auto", "body", "wind"}
        "wind": the velocity vector's attitude (heading, flight path, bank).  "body": the wind
        attitude pitched up by the angle of attack, ``q_body = q_wind ⊗ q(0, alpha, 0)`` (point-mass
        flight has no sideslip), from the ``alpha_rad`` column (optimizer re-flights record it;
        ``allattitude fly`` trajectories do not).  "auto": body when ``alpha_rad`` is there, else wind.

    Returns
    -------
    q : numpy.ndarray, shape (N, 4)
        Unit quaternions (reference -> drawn axes).
    which : str
        "body" or "wind".

    Raises
    ------
    UnknownNameError
        ``attitude`` not one of :data:`ATTITUDES`.
    InputError
        "body" asked for a trajectory without ``alpha_rad``.
    """
    from .._validate import choose
    from ..rotation import quat_from_euler, quat_mul, quat_normalize

    choose("attitude", attitude, ATTITUDES, "attitude")
    q = quat_normalize(np.asarray(trajectory.quat, dtype=float))
    alpha = trajectory.extras.get("alpha_rad")
    if attitude == "body" and alpha is None:
        raise InputError("attitude: 'body' needs the angle of attack (an 'alpha_rad' column); this trajectory has "
                         "none - use 'wind' or 'auto'")
    if attitude == "wind" or alpha is None:
        return q, "wind"
    a = np.asarray(alpha, dtype=float)
    z = np.zeros_like(a)
    return quat_mul(q, quat_from_euler(z, a, z)), "body"


def attitude_angles_deg(trajectory: Any, attitude: str = "auto") -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """Roll, pitch and yaw (deg) of :func:`attitude_quaternions`, and which attitude they are.

    Roll in (-180, 180] (positive right wing down), pitch in [-90, 90] (positive nose up), yaw in
    [0, 360) (heading, clockwise from true north).  At pitch = +-90 deg roll is 0 and the heading
    carries the combination (:func:`allattitude.rotation.euler_from_quat`).
    """
    from ..rotation import euler_from_quat

    q, which = attitude_quaternions(trajectory, attitude)
    yaw, pitch, roll = euler_from_quat(q)
    yaw_deg = np.degrees(np.atleast_1d(yaw)) % 360.0
    yaw_deg[yaw_deg >= 360.0] = 0.0  # -1e-17 % 360 is 360.0 in floating point
    return np.degrees(np.atleast_1d(roll)), np.degrees(np.atleast_1d(pitch)), yaw_deg, which
