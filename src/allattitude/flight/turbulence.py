"""Dryden turbulence in the simulator: the frozen field sampled along the flown path (docs/air.md).

A :class:`~allattitude.air.turbulence.DrydenTurbulence` is a field frozen in the air, a function
of the distance flown through the air s = integral of the airspeed.  The state has no distance
coordinate, so the field reaches the equations of motion as a time series
(:class:`~allattitude.air.series.WindSeries`, added to the base wind) built from a path:

1. pass 0 flies the same flight in the base wind without turbulence;
2. the field is sampled at that path's distance s(t) and rotated by its heading into NED; the
   flight is flown again in it; ``passes`` times, each pass sampling along the previous pass's
   path (a fixed-point iteration on the path).

The approximation: the field is sampled at the previous pass's distance and heading instead of
the flown ones.  Every run reports its size: ``settings["turbulence"]["path_change_mps"]``, the
largest change of the series when resampled along the flown path itself.

Axes: u along the horizontal air velocity (heading chi), v to its right, w down:
``W_n = u cos chi - v sin chi``, ``W_e = u sin chi + v cos chi``, ``W_d = w``.  chi is unwrapped by
half turns (the 180 deg jumps at vertical crossings removed), so the axes stay continuous through
a loop: past the vertical u points against the horizontal velocity and v to its left, which the
spectra (even in the field's sign) do not distinguish.  The Dryden parameters are held at the
start altitude (a stream holds one parameter set).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..air.series import WindSeries
from ..air.turbulence import DrydenTurbulence
from ..errors import InputError

__all__ = ["checked_turbulence", "series_along", "turbulence_settings", "path_of"]


def checked_turbulence(turbulence: Any, passes: Any) -> tuple[Any, int]:
    """``(turbulence, passes)`` checked: a DrydenTurbulence (or None) and an integer >= 1."""
    if turbulence is not None and not isinstance(turbulence, DrydenTurbulence):
        raise InputError(f"turbulence: expected allattitude.air.DrydenTurbulence or None, got "
                         f"{type(turbulence).__name__} {turbulence!r:.60}")
    if isinstance(passes, bool) or not isinstance(passes, (int, np.integer)) or passes < 1:
        raise InputError(f"turbulence_passes: must be an integer >= 1, got {passes!r}")
    return turbulence, int(passes)


def path_of(t_s: np.ndarray, speed_mps: np.ndarray, heading_rad: np.ndarray, t_end_s: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, s, chi)`` of a recorded path: distance through the air by the trapezoid rule of the
    airspeed and heading unwrapped by half turns, the valid samples only, extended to ``t_end_s`` at
    the last airspeed and heading (a run stopped early)."""
    from .conversions import unwrap_half_turns

    ok = np.isfinite(t_s) & np.isfinite(speed_mps) & np.isfinite(heading_rad)
    t, v, chi = t_s[ok], speed_mps[ok], unwrap_half_turns(heading_rad[ok])
    keep = np.concatenate([[True], np.diff(t) > 0.0])  # an event sample may repeat a time
    t, v, chi = t[keep], v[keep], chi[keep]
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    if t[-1] < t_end_s:
        t = np.append(t, t_end_s)
        s = np.append(s, s[-1] + abs(v[-1]) * (t_end_s - t[-2]))
        chi = np.append(chi, chi[-1])
    return t, s, chi


def series_along(turbulence: DrydenTurbulence, path: tuple[np.ndarray, np.ndarray, np.ndarray], h0_m: float,
                 t0_s: float, t_end_s: float, step_s: float, row: int = 0, start_m: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray]:
    """``(t, w_ned)``: the field of batch row ``row`` along ``path`` (:func:`path_of`) on a time grid.

    The grid runs from ``t0_s`` one node past ``t_end_s`` at ``step_s``: the nodes are the fixed-step
    driver's grid, so within each step the wind is linear in time and an explicit RK integrates its
    rate exactly (nodes inside a step would put kinks of the piecewise constant rate between the
    stages: measured, a random walk of the air velocity away from v - W).  The field is resolved up
    to the spatial frequency pi / (V step_s): keep V step_s well below L / 3 (Omega L = 10).
    ``start_m``: distance already flown through the field at ``t0_s`` (a flight continued in chunks).
    """
    t, s, chi = path
    stream = turbulence.stream(h0_m, row=row)
    dt = float(step_s)
    n = int(math.ceil((t_end_s - t0_s) / dt * (1.0 - 1e-12))) + 2
    tg = t0_s + dt * np.arange(n)
    sg = float(start_m) + np.interp(tg, t, s, right=s[-1])
    sg[tg > t[-1]] += (tg[tg > t[-1]] - t[-1]) * (s[-1] - s[-2]) / max(t[-1] - t[-2], 1e-300)
    sg = np.maximum.accumulate(sg)  # nondecreasing (a negative airspeed never occurs; rounding might)
    uvw = stream.sample(sg)
    c = np.interp(tg, t, chi)
    cc, sc = np.cos(c), np.sin(c)
    w = np.column_stack([uvw[:, 0] * cc - uvw[:, 1] * sc, uvw[:, 0] * sc + uvw[:, 1] * cc, uvw[:, 2]])
    return tg, w


def turbulence_settings(turbulence: DrydenTurbulence, h0_m: float, row: int, passes: int, change_mps: float
                        ) -> dict[str, Any]:
    """What a turbulent run records in ``settings["turbulence"]``."""
    p = turbulence.parameters(h0_m)
    return {"model": "dryden", "intensity": turbulence.intensity, "seed": int(turbulence.seed), "row": int(row),
            "sigma_uvw_mps": list(p.sigmas), "scale_uvw_m": list(p.scales), "at_h_m": float(h0_m),
            "passes": int(passes), "path_change_mps": float(change_mps)}


def series_wind(turbulence: DrydenTurbulence, base: Any, path: Any, h0_m: float, t0_s: float, t_end_s: float,
                step_s: float, row: int, start_m: float) -> WindSeries:
    """The base wind plus the field of ``row`` along ``path``: a :class:`WindSeries`."""
    tg, w = series_along(turbulence, path, h0_m, t0_s, t_end_s, step_s, row, start_m)
    return WindSeries(tg, w, base, label="dryden")
