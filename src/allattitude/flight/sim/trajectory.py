"""The result of a flight simulation: :class:`FlightTrajectory` and its :class:`Event` list."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Event", "FlightTrajectory", "CSV_COLUMNS"]

CSV_COLUMNS = ("t_s", "x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad",
               "q0", "q1", "q2", "q3", "mass_kg", "epsilon")


@dataclass(frozen=True)
class Event:
    """Something that happened during a run: time [s], kind, human-readable detail."""

    time_s: float
    kind: str
    detail: str

    def as_dict(self) -> dict[str, Any]:
        return {"time_s": self.time_s, "kind": self.kind, "detail": self.detail}


@dataclass
class FlightTrajectory:
    """Result of :func:`simulate` (all arrays of length N, SI units, rad).

    ``quat`` (N, 4) is the wind attitude C_wind<-ref (scalar first); for the
    Euler-angle formulations it is computed from (heading, flight path, bank)
    and kept sign-continuous. ``epsilon`` = |q|^2 - 1 of the integrated
    quaternion before normalization (quaternion formulation only, else None).
    ``bank_rad`` is the true bank (the schedule value plus any dummy-control
    offset). ``extras`` holds further per-sample columns (lift_coefficient,
    throttle, load_factor, the attitude control, set_index). ``states`` is
    the raw formulation state (N, n) named by ``state_names``.
    """

    formulation: str
    status: str
    reason: str
    t_end_s: float
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    h_m: np.ndarray
    speed_mps: np.ndarray
    heading_rad: np.ndarray
    flight_path_rad: np.ndarray
    bank_rad: np.ndarray
    quat: np.ndarray
    mass_kg: np.ndarray
    epsilon: np.ndarray | None
    events: list[Event]
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    states: np.ndarray | None = None
    state_names: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t_s.size)

    def final(self) -> dict[str, float]:
        """Final state as a dict (SI, rad, plus degree copies of the angles)."""
        i = -1
        d = {
            "t_s": float(self.t_s[i]), "x_m": float(self.x_m[i]), "y_m": float(self.y_m[i]),
            "h_m": float(self.h_m[i]), "speed_mps": float(self.speed_mps[i]),
            "heading_rad": float(self.heading_rad[i]), "flight_path_rad": float(self.flight_path_rad[i]),
            "bank_rad": float(self.bank_rad[i]), "mass_kg": float(self.mass_kg[i]),
            "q0": float(self.quat[i, 0]), "q1": float(self.quat[i, 1]), "q2": float(self.quat[i, 2]),
            "q3": float(self.quat[i, 3]),
        }
        for k in ("heading", "flight_path", "bank"):
            d[f"{k}_deg"] = math.degrees(d[f"{k}_rad"])
        return d

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: formulation, status, reason, final state, epsilon max, events."""
        out: dict[str, Any] = {
            "formulation": self.formulation,
            "status": self.status,
            "reason": self.reason,
            "t_end_s": float(self.t_end_s),
            "n_samples": len(self),
            "final": self.final(),
            "epsilon_max_abs": (float(np.max(np.abs(self.epsilon))) if self.epsilon is not None
                                and self.epsilon.size else None),
            "events": [e.as_dict() for e in self.events],
            "settings": {k: (v if isinstance(v, (int, float, str, bool, type(None))) else repr(v))
                         for k, v in self.settings.items()},
        }
        return out

    def columns(self) -> dict[str, np.ndarray]:
        """The per-sample columns, in file order: :data:`CSV_COLUMNS`, then the extras (``nan`` where
        undefined); float arrays of length N.  What ``trajectory.csv`` and the exports write."""
        eps = self.epsilon if self.epsilon is not None else np.full(len(self), np.nan)
        cols = [self.t_s, self.x_m, self.y_m, self.h_m, self.speed_mps, self.heading_rad,
                self.flight_path_rad, self.bank_rad, self.quat[:, 0], self.quat[:, 1], self.quat[:, 2],
                self.quat[:, 3], self.mass_kg, eps]
        out = {n: np.asarray(c, dtype=float) for n, c in zip(CSV_COLUMNS, cols)}
        for k, v in self.extras.items():
            out[k] = np.asarray(v, dtype=float)
        return out

    def to_csv(self, path: Any) -> None:
        """Write the samples: the contract columns, then the extras (``nan`` where undefined)."""
        table = self.columns()
        names = list(table)
        data = np.column_stack(list(table.values()))
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for row in data:
                w.writerow([repr(float(v)) for v in row])

    def summary_json(self) -> str:
        return json.dumps(self.summary(), indent=2)


