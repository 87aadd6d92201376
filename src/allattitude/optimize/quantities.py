"""Flight quantities (h, V, gamma, heading, Mach, ...) of a formulation's state vector, and back.

Read from the formulation's :class:`~allattitude.flight.eom._layout.Layout` by entry name, so
that the transcription needs no per-formulation code: a state with an entry ``h_m`` gives the
altitude, ``flight_path_rad`` the flight-path angle, and so on.  The functions use NumPy
operations only and run unchanged on floats, arrays and CasADi expressions.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..errors import ConfigError
from ..flight.model.atmosphere import atmosphere_from_tables

__all__ = ["STATE_QUANTITIES", "has_quantity", "quantity", "state_from_quantities", "attitude_parts",
           "terminal_constraints", "path_quantities"]

_Q = ("q0", "q1", "q2", "q3")

#: Quantities a state may carry directly (layout entry name -> quantity name).
STATE_QUANTITIES = ("x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "mass_kg")


def _is_quaternion(layout: Any) -> bool:
    return all(n in layout.names for n in _Q)


def has_quantity(layout: Any, name: str) -> bool:
    """True when ``quantity(layout, name, ...)`` is defined for this state layout."""
    if name == "mach":
        return "speed_mps" in layout.names and "h_m" in layout.names
    if name in ("heading_rad", "flight_path_rad") and _is_quaternion(layout):
        return True
    return name in layout.names


def path_quantities(h_m: Any, speed_mps: Any, mass_kg: Any, lift_coefficient: Any, throttle: Any,
                    p: Any) -> dict[str, Any]:
    """The path-constrained quantities, on NumPy arrays and CasADi expressions alike (one source for
    the NLP's constraints and the re-simulation's check): ``alpha_deg``, ``mach``, ``load_factor``
    (L / (m g0)), ``dynamic_pressure_pa``, ``h_m``, ``speed_mps``."""
    from ..constants import G0_MPS2
    from ..flight.model.forces import aero_forces

    _, _, lift, _, _, _, alpha, mach = aero_forces(h_m, speed_mps, lift_coefficient, throttle, p)
    rho, *_ = atmosphere_from_tables(h_m, p.data, p.atm_t_at, p.atm_lnp_at)
    return {"alpha_deg": alpha * (180.0 / np.pi), "mach": mach, "load_factor": lift / (mass_kg * G0_MPS2),
            "dynamic_pressure_pa": 0.5 * rho * speed_mps * speed_mps, "h_m": h_m, "speed_mps": speed_mps}


def attitude_parts(layout: Any, x: Any, bank: Any = None) -> dict[str, Any]:
    """Direction cosines of the wind axes that the terminal conditions use, sign-invariantly.

    Returns ``cg_cchi`` = cos(gamma) cos(chi), ``cg_schi`` = cos(gamma) sin(chi) (the horizontal
    velocity direction), ``sin_gamma``, and when a bank is defined ``cg_smu`` = cos(gamma) sin(mu),
    ``cg_cmu`` = cos(gamma) cos(mu).  From a quaternion (thesis eq. 4.26) these are the entries
    C11, C12, -C13, C23, C33 of C_wind<-ref divided by |q|^2: quadratic forms, so q and -q give
    the same values, and a drifting norm does not bias them.  From Euler angles they are computed
    from heading, flight path and ``bank`` (a control there).
    """
    if _is_quaternion(layout):
        q0, q1, q2, q3 = (x[layout.index(n)] for n in _Q)
        n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
        return {"cg_cchi": (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3) / n2, "cg_schi": 2 * (q1 * q2 + q0 * q3) / n2,
                "sin_gamma": 2 * (q0 * q2 - q1 * q3) / n2, "cg_smu": 2 * (q2 * q3 + q0 * q1) / n2,
                "cg_cmu": (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) / n2}
    out: dict[str, Any] = {}
    gam = x[layout.index("flight_path_rad")] if "flight_path_rad" in layout.names else None
    if gam is not None:
        out["sin_gamma"] = np.sin(gam)
        if "heading_rad" in layout.names:
            chi = x[layout.index("heading_rad")]
            out["cg_cchi"] = np.cos(gam) * np.cos(chi)
            out["cg_schi"] = np.cos(gam) * np.sin(chi)
        if bank is not None:
            out["cg_smu"] = np.cos(gam) * np.sin(bank)
            out["cg_cmu"] = np.cos(gam) * np.cos(bank)
    return out


def terminal_constraints(layout: Any, key: str, lo: float, hi: float, x: Any, p: Any,
                         bank: Any = None) -> list[tuple[Any, float, float, float]]:
    """Constraints ``(expression, lower, upper, scale)`` that state the terminal condition ``key``.

    ``key`` is a :data:`~allattitude.optimize.problem.FINAL_KEYS` entry with its range in user
    units (deg, m, m/s).  Headings and banks are written as directions, not angles (no wrap at
    180 deg, no heading state needed): heading chi_f is ``cos(g) sin(chi) cos(chi_f) - cos(g)
    cos(chi) sin(chi_f) = 0`` with the velocity pointing along chi_f
    (``cos(g) cos(chi - chi_f) >= 0``), and likewise for the bank; these must be single values.
    The flight path is ``sin(gamma)`` in ``[sin lo, sin hi]`` (gamma within +/-90 deg) where the
    state carries no gamma of its own.
    """
    rad = np.pi / 180.0
    if key in ("heading_deg", "bank_deg"):
        if lo != hi:
            raise ConfigError(f"final.{key}: give one value (a direction), not a range")
        a = attitude_parts(layout, x, bank)
        c_, s_ = ("cg_cchi", "cg_schi") if key == "heading_deg" else ("cg_cmu", "cg_smu")
        if c_ not in a:
            raise ConfigError(f"final.{key}: the state ({', '.join(layout.names)}) does not define it")
        ca_, sa_ = float(np.cos(lo * rad)), float(np.sin(lo * rad))
        return [(a[s_] * ca_ - a[c_] * sa_, 0.0, 0.0, 1.0), (a[c_] * ca_ + a[s_] * sa_, 0.0, np.inf, 1.0)]
    if key == "flight_path_deg" and lo == hi and abs(lo) == 90.0:
        # the vertical: no horizontal velocity component (two equations with full-rank gradients;
        # sin(gamma) = 1 would be a maximum, with a zero gradient at the solution)
        a = attitude_parts(layout, x)
        if "cg_cchi" in a:
            return [(a["cg_cchi"], 0.0, 0.0, 1.0), (a["cg_schi"], 0.0, 0.0, 1.0),
                    (a["sin_gamma"] * np.sign(lo), 0.0, np.inf, 1.0)]
    if key == "flight_path_deg":
        if "flight_path_rad" in layout.names:
            return [(x[layout.index("flight_path_rad")], lo * rad, hi * rad, 1.0)]
        if not -90.0 <= lo <= hi <= 90.0:
            raise ConfigError(f"final.flight_path_deg: must lie within [-90, 90] for this state, got [{lo:g}, {hi:g}]")
        return [(attitude_parts(layout, x)["sin_gamma"], float(np.sin(lo * rad)), float(np.sin(hi * rad)), 1.0)]
    name = {"h_m": "h_m", "speed_mps": "speed_mps", "mach": "mach", "x_m": "x_m", "y_m": "y_m"}[key]
    scale = {"h_m": 1e4, "x_m": 1e4, "y_m": 1e4, "speed_mps": 1e2, "mach": 1.0}[key]
    return [(quantity(layout, name, x, p), lo, hi, scale)]


def quantity(layout: Any, name: str, x: Any, p: Any) -> Any:
    """Quantity ``name`` (SI: m, m/s, rad, kg; ``mach``) of the state ``x`` (indexable by entry).

    Raises
    ------
    ConfigError
        The formulation's state does not carry it.
    """
    if name == "mach":
        _, a, _, _ = atmosphere_from_tables(x[layout.index("h_m")], p.data, p.atm_t_at, p.atm_lnp_at)
        return x[layout.index("speed_mps")] / a
    if name not in layout.names:
        raise ConfigError(f"the state ({', '.join(layout.names)}) has no {name!r}; choose a formulation that carries it")
    return x[layout.index(name)]


def state_from_quantities(layout: Any, q: Mapping[str, Any]) -> np.ndarray:
    """State rows ``(N, n)`` from quantity arrays (each ``(N,)``), for initial guesses.

    Every layout entry must be given by name.
    """
    q = dict(q)
    if _is_quaternion(layout) and not all(n in q for n in _Q):
        from ..rotation.euler import quat_parts_from_euler

        parts = np.array(quat_parts_from_euler(q["heading_rad"], q["flight_path_rad"], q["bank_rad"]), dtype=float)
        parts = np.atleast_2d(parts.T)
        for i in range(1, parts.shape[0]):  # sign-continuous along the guess
            if parts[i] @ parts[i - 1] < 0:
                parts[i] = -parts[i]
        if parts[0, 0] < 0:
            parts = -parts
        q.update({n: parts[:, i] for i, n in enumerate(_Q)})
    missing = [n for n in layout.names if n not in q]
    if missing:
        raise ConfigError(f"cannot build a guess for the state entries {', '.join(missing)} "
                          f"(state: {', '.join(layout.names)})")
    cols = np.broadcast_arrays(*[np.asarray(q[n], dtype=float) for n in layout.names])
    return np.stack(cols, axis=-1)
