"""Still-air runs whose outputs were recorded before wind entered the equations of motion (issue 21).

``tests/flight/data/still_air_reference.npz`` holds, per case, every output column of
:meth:`FlightTrajectory.columns` (the contract columns and the extras) and the raw states,
recorded from main at 5bcee44 (before the wind terms).  ``test_wind_still_air.py`` flies the
same cases with ``wind=None`` and with ``NoWind()`` and compares bit for bit.

Run this file as a script only to re-record (it overwrites the reference).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from allattitude.flight.aircraft import get_aircraft
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.state import InitialState

DATA = Path(__file__).resolve().parent / "data" / "still_air_reference.npz"

#: name -> (formulation, simulate keyword arguments besides the aircraft, initial, controls)
LOOP = dict(t=[0.0, 1.0, 14.0, 15.0], cl=[0.2, 0.5, 0.5, 0.2], thr=[1.0, 1.0, 1.0, 1.0], bank=[0.0] * 4)


def _initial(**kw):
    base = dict(x_m=10.0, y_m=-20.0, h_m=4000.0, speed_mps=230.0, heading_rad=0.3, flight_path_rad=0.05,
                bank_rad=0.0, mass_kg=None)
    base.update(kw)
    return InitialState(**base)


def cases():
    """(name, formulation, initial, controls, simulate kwargs)."""
    loop = ControlSchedule(LOOP["t"], LOOP["cl"], LOOP["thr"], bank_rad=LOOP["bank"])
    turn = ControlSchedule([0.0, 2.0, 10.0], [0.3, 0.45, 0.45], [0.9, 0.9, 0.9], bank_rad=[0.0, 1.0, 1.2])
    roll = ControlSchedule([0.0, 1.0, 1.1, 4.0, 4.1, 8.0], [0.3] * 6, [1.0] * 6,
                           roll_rate_rps=[0.0, 0.0, 1.5, 1.5, 0.0, 0.0])
    out = []
    for f in ("euler", "regularized", "inertial", "two_system", "two_system_phi", "two_system_rpy"):
        out.append((f"turn_{f}", f, _initial(), turn, dict(duration_s=10.0, step_s=0.02)))
    low = _initial(h_m=1000.0, speed_mps=220.0, heading_rad=0.3, flight_path_rad=0.0)
    for f in ("inertial", "two_system", "two_system_phi", "two_system_rpy", "regularized", "vertical_plane"):
        out.append((f"loop_{f}", f, low, loop, dict(duration_s=15.0, step_s=0.02)))
    out.append(("roll_quaternion", "quaternion", _initial(), roll, dict(duration_s=8.0, step_s=0.01)))
    out.append(("loop_quaternion", "quaternion", low,
                ControlSchedule(LOOP["t"], LOOP["cl"], LOOP["thr"], roll_rate_rps=[0.0] * 4),
                dict(duration_s=15.0, step_s=0.02)))
    out.append(("turn_euler_python", "euler", _initial(), turn, dict(duration_s=10.0, step_s=0.02, backend="python")))
    out.append(("roll_quaternion_python", "quaternion", _initial(), roll,
                dict(duration_s=8.0, step_s=0.01, backend="python")))
    out.append(("turn_euler_adaptive", "euler", _initial(), turn,
                dict(duration_s=10.0, step_s=0.1, adaptive=True, integrator="rk45", rtol=1e-8, atol=1e-8)))
    out.append(("dive_euler_ground", "euler", _initial(h_m=300.0, flight_path_rad=-0.4),
                ControlSchedule([0.0, 10.0], [0.05, 0.05], [0.5, 0.5], bank_rad=[0.0, 0.0]),
                dict(duration_s=10.0, step_s=0.02)))
    return out


def fly(name, formulation, initial, controls, kw, **extra):
    from allattitude.flight.simulate import simulate

    return simulate(formulation, get_aircraft("f4"), initial, controls, **kw, **extra)


def thin(a: np.ndarray) -> np.ndarray:
    """Every 40th sample and the last (keeps the file small; any change shows in them)."""
    idx = np.unique(np.r_[np.arange(0, len(a), 40), len(a) - 1])
    return np.asarray(a)[idx]


def record() -> None:
    arrays = {}
    for name, f, ini, ctl, kw in cases():
        tr = fly(name, f, ini, ctl, kw)
        for col, v in tr.columns().items():
            arrays[f"{name}/{col}"] = thin(v)
        arrays[f"{name}/states"] = thin(tr.states)
        arrays[f"{name}/status"] = np.array(tr.status)
        arrays[f"{name}/n"] = np.array(len(tr))
        print(name, tr.status, tr.reason, len(tr), [e.kind for e in tr.events][:6])
    np.savez_compressed(DATA, **arrays)


if __name__ == "__main__":
    record()
    print(DATA, DATA.stat().st_size, "bytes")
