"""Glue between the Python fixed-step driver and the compiled kernel (:mod:`allattitude.flight._kernel`).

:func:`kernel_inputs` prepares what the kernel reads for one run (formulation id, tableau,
parameter record, control records, event thresholds, flags); :class:`FastForward` runs the
kernel from the Python driver's loop state, records the accepted steps in bulk and returns a
located event for the driver to apply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _kernel as K
from .atmosphere import H_MAX_M, H_MIN_M

__all__ = ["FastForward", "kernel_inputs", "KernelInputs", "EVENT_KINDS"]

_ROWS = 4096  # output block per kernel call
#: The kernel's event indices 0-5 (index 6 is the formulation's own event, 7 regularized's "duration").
EVENT_KINDS = ("ground", "load_factor", "lift_coefficient", "alpha", "speed_min", "mass")


def _limit(limits: Any, name: str, enabled: bool) -> float:
    if not enabled or limits is None:
        return math.nan
    v = getattr(limits, name, None)
    if v is None or not math.isfinite(float(v)):
        return math.nan
    return float(v)


@dataclass(frozen=True)
class KernelInputs:
    form_id: int
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    p: Any
    ev: np.ndarray
    flags: np.ndarray
    attitude: str
    windy: int | None = None  # the kernel's wind switch: None in still air (its own compiled variant)


def supported(form: Any, integrator: str, aircraft: Any, controls: Any) -> bool:
    """True when the compiled kernel can fly this run."""
    from .aircraft import Aircraft
    from .controls import ControlSchedule

    return (form.name in K.KERNEL_FORMULATIONS and integrator in ("rk4", "euler", "rk2", "heun")
            and isinstance(aircraft, Aircraft) and isinstance(controls, ControlSchedule)
            and form.options.get("phi_schedule") is None)  # a Python phi(t) stays in the Python loop


def kernel_inputs(form: Any, integrator: str, aircraft: Any, enabled: Any, g: float, thrust_sideslip_rad: float,
                  wind: Any = None) -> KernelInputs:
    """Everything but the controls and the state that the kernel needs for one formulation/aircraft
    (``wind``, a :mod:`allattitude.air` model or None, rides in the parameter record)."""
    from ..integrate import get_tableau

    tab = get_tableau(integrator)
    p = aircraft.params(g=g, thrust_sideslip_rad=thrust_sideslip_rad,
                        plane_heading_rad=float(getattr(form, "chi0", 0.0)), wind=wind)
    lim = getattr(aircraft, "limits", None)
    ev = np.full(K.EV_SIZE, math.nan)
    ev[K.EV_GROUND] = 1.0 if "ground" in enabled else 0.0
    ev[K.EV_NMAX] = _limit(lim, "load_factor_max", "load_factor" in enabled)
    ev[K.EV_CLMAX] = _limit(lim, "cl_max", "lift_coefficient" in enabled)
    ev[K.EV_AMAX] = _limit(lim, "alpha_max_rad", "alpha" in enabled)
    ev[K.EV_VMIN] = _limit(lim, "speed_min_mps", "speed_min" in enabled)
    if "mass" in enabled:
        from .sim.events import mass_floor_kg

        ev[K.EV_MASS] = mass_floor_kg(aircraft)
    if form.name == "euler":
        ev[K.EV_FORM] = float(form.options["singular_cos_tol"])
    elif form.name == "vertical_plane":
        ev[K.EV_FORM] = float(form.options["bank_sin_tol"])
    elif form.name == "regularized":
        ev[K.EV_FORM] = float(form.options["cross_cos_tol"])
    elif form.name == "inertial" and form.options["vertical_handling"] == "flip":
        ev[K.EV_FORM] = float(form.options["vertical_cos_tol"])
        ev[K.EV_STEPC] = float(form.options["step_reduction_constant"])
    elif form.name in ("two_system_rpy", "two_system", "two_system_phi"):
        ev[K.EV_FORM], ev[K.EV_FORM2] = float(form.sin2), float(form.sin1)
    if form.name == "two_system":
        ev[K.EV_TEND] = float(form.options["vertical_cos_tol"])  # the crossing tolerance (no duration here)
    ev[K.EV_HLO], ev[K.EV_HHI] = H_MIN_M, H_MAX_M
    if aircraft.beyond_table == "raise":
        if aircraft.mach_range is not None:
            ev[K.EV_MLO], ev[K.EV_MHI] = aircraft.mach_range
        if aircraft.altitude_range_m is not None:
            ev[K.EV_TLO], ev[K.EV_THI] = aircraft.altitude_range_m
    vertical = (form.options.get("vertical_handling") == "flip" if form.name == "inertial"
                else bool(form.options.get("cross_vertical", False)))
    flags = np.array([bool(form.options.get("normalize", False)), bool(form.options.get("positive_quaternion", False)),
                      form.independent == "time", vertical])
    c = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return KernelInputs(K.KERNEL_FORMULATIONS.index(form.name), c(tab.A), c(tab.b), c(tab.c), p, ev, flags,
                        "roll_rate_rps" if form.control == "roll_rate" else "bank_rad",
                        None if p.wind_at < 0 else 1)


def control_records(controls: Any, attitude: str) -> tuple[np.ndarray, np.ndarray]:
    """(records, offsets) of the CL, throttle and attitude-control tables of a ControlSchedule."""
    from .model.tables import pack_records

    data, offs = pack_records([controls.table(n) for n in ("lift_coefficient", "throttle", attitude)])
    return data, np.array(offs, dtype=np.int64)


@dataclass
class FastForward:
    driver: Any
    inputs: KernelInputs
    cdata: np.ndarray
    co: np.ndarray
    thrust_factor: float
    _buffers: tuple | None = None

    @classmethod
    def build(cls, driver: Any) -> "FastForward | None":
        """A fast-forward for ``driver``'s run, or None when the run needs the Python loop throughout."""
        form, env = driver.form, driver.env
        if not supported(form, driver.integrator, env.aircraft, env.controls):
            return None
        inp = kernel_inputs(form, driver.integrator, env.aircraft, driver.enabled, env.g, env.thrust_sideslip_rad,
                            env.wind)
        if form.name == "regularized":
            inp.ev[K.EV_TEND] = driver.t_end
        cdata, co = control_records(env.controls, inp.attitude)
        return cls(driver, inp, cdata, co, float(env.thrust_factor))

    def advance(self, s: float, y: np.ndarray, k_grid: int, n: int, mode: Any
                ) -> tuple[bool, float, np.ndarray, int, int, Any, tuple[int, float, np.ndarray] | None]:
        """Compiled steps from the loop state.

        Returns ``(moved, s, y, k_grid, n, mode, event)``; ``mode`` carries the step-rule memory
        the kernel kept; ``event`` = (kernel event index, sub-step length, located state) when an
        event was located in the step from ``s``, else None.
        """
        d, inp = self.driver, self.inputs
        advance = K.kernels()[0]
        y = np.array(y, dtype=np.float64)
        moved = False
        if self._buffers is None:  # reused by every call: near the vertical the loop hands over often
            self._buffers = (np.empty(_ROWS), np.empty((_ROWS, y.size)), np.empty(_ROWS), np.empty(y.size))
        out_s, out_y, out_e, loc = self._buffers
        prev = mode.memo_prev
        memo = np.array([np.nan if mode.memo_value is None else mode.memo_value,
                         np.nan if prev is None else prev[0], np.nan if prev is None else prev[1]])
        ev = inp.ev
        if d.form.name in ("two_system", "two_system_phi"):  # this mode's set-2 references
            ev = ev.copy()
            ev[K.EV_PHIREF], ev[K.EV_MUREF] = mode.phi_ref_rad, mode.mu_star_ref_rad
            ev[K.EV_APPN], ev[K.EV_APPE] = mode.approach_n, mode.approach_e
        while True:
            code, s, k_grid, n, rows, why, ev_i, h_e = advance(
                inp.form_id, int(mode.set_index), inp.A, inp.B, inp.C, y, float(s), int(k_grid), int(n), float(d.t0_s), float(d.t_end),
                float(d.step_s), int(d.max_steps), inp.p, self.cdata, self.co, float(mode.bank_offset_rad),
                self.thrust_factor, ev, inp.flags, out_s, out_y, out_e, 0, loc, memo, inp.windy)
            if rows:
                moved = True
                eps = out_e[:rows].copy() if d.form.name == "quaternion" else None
                d.rec.add_many(out_s[:rows].copy(), out_y[:rows].copy(), mode, eps)
            if code == K.FULL:
                continue
            if d.form.name in ("inertial", "two_system"):
                mode = mode.with_(memo_value=None if np.isnan(memo[0]) else float(memo[0]),
                                  memo_prev=None if np.isnan(memo[1]) else (float(memo[1]), float(memo[2])))
            event = (int(ev_i), float(h_e), loc.copy()) if code == K.EVENT else None
            return moved, float(s), y, int(k_grid), int(n), mode, event
