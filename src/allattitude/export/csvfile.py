"""CSV export: ``trajectory.csv``, written by the trajectory's own writer (one CSV writer in the package)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from .geo import check_samples

__all__ = ["write_csv"]


def write_csv(trajectory: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``trajectory`` as CSV through :meth:`FlightTrajectory.to_csv`; return the path.

    The columns are :meth:`FlightTrajectory.columns`: ``t_s``, ``x_m``, ``y_m``, ``h_m``,
    ``speed_mps``, ``heading_rad``, ``flight_path_rad``, ``bank_rad``, ``q0``..``q3`` (wind attitude,
    scalar first), ``mass_kg``, ``epsilon`` (``|q|^2 - 1``, ``nan`` where not integrated), then the
    extras; values are written with ``repr`` (they read back bit for bit).
    """
    check_samples(trajectory)
    p = Path(path)
    trajectory.to_csv(p)
    return p
