"""Describing optimal paths by measured numbers: which shape a reversal takes."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["path_shape", "REVERSAL_SHAPES"]

REVERSAL_SHAPES = ("level turn", "Split-S-like", "Immelmann-like", "descending oblique turn",
                   "climbing oblique turn", "oblique loop")

#: |gamma| below this throughout is a level turn; beyond the steep limit a vertical maneuver (deg).
LEVEL_DEG = 10.0
STEEP_DEG = 60.0


def path_shape(traj: Any) -> dict[str, Any]:
    """Shape of a flown reversal from its flight-path range and altitude change.

    Rules (on the re-simulated trajectory): all |gamma| < 10 deg: "level turn"; gamma below
    -60 deg and a net altitude loss: "Split-S-like"; gamma above +60 deg and a net gain:
    "Immelmann-like"; otherwise an oblique turn, descending or climbing by the sign of the
    steepest flight path, or an "oblique loop" when it both climbs and dives by more than 10 deg.

    Returns
    -------
    dict
        ``shape``, ``gamma_min_deg``, ``gamma_max_deg``, ``altitude_change_m`` (end - start),
        ``altitude_min_change_m``, ``altitude_max_change_m``, ``bank_start_deg``,
        ``max_abs_bank_deg``.
    """
    g = np.degrees(np.asarray(traj.flight_path_rad, float))
    h = np.asarray(traj.h_m, float)
    mu = np.degrees(np.asarray(traj.bank_rad, float))
    gmin, gmax = float(np.min(g)), float(np.max(g))
    dh = float(h[-1] - h[0])
    if max(abs(gmin), abs(gmax)) < LEVEL_DEG:
        shape = "level turn"
    elif gmin < -STEEP_DEG and dh < 0:
        shape = "Split-S-like"
    elif gmax > STEEP_DEG and dh > 0:
        shape = "Immelmann-like"
    elif gmin < -LEVEL_DEG and gmax > LEVEL_DEG:
        shape = "oblique loop"
    elif -gmin >= gmax:
        shape = "descending oblique turn"
    else:
        shape = "climbing oblique turn"
    return {"shape": shape, "gamma_min_deg": gmin, "gamma_max_deg": gmax, "altitude_change_m": dh,
            "altitude_min_change_m": float(np.min(h) - h[0]), "altitude_max_change_m": float(np.max(h) - h[0]),
            "bank_start_deg": float(mu[0]), "max_abs_bank_deg": float(np.max(np.abs(mu)))}
