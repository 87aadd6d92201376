"""Glue between the Python fixed-step driver and the compiled kernel (:mod:`allattitude.flight._kernel`).

:meth:`FastForward.build` decides whether a run can use the kernel (formulation, aircraft,
controls and integrator it knows) and prepares its inputs once: the packed parameter vector,
the control tables, the event thresholds.  :meth:`FastForward.advance` runs the kernel from
the driver's loop state and records the accepted steps in bulk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _kernel as K
from .atmosphere import H_MAX_M, H_MIN_M

__all__ = ["FastForward"]

_ROWS = 4096  # output block per kernel call


def _limit(limits: Any, name: str, enabled: bool) -> float:
    if not enabled or limits is None:
        return math.nan
    v = getattr(limits, name, None)
    if v is None or not math.isfinite(float(v)):
        return math.nan
    return float(v)


@dataclass
class FastForward:
    driver: Any
    kernel: Any
    p: Any
    cdata: np.ndarray
    co: np.ndarray
    ev: np.ndarray
    flags: np.ndarray

    @classmethod
    def build(cls, driver: Any) -> "FastForward | None":
        """A fast-forward for ``driver``'s run, or None when the run needs the Python loop throughout."""
        from .aircraft import Aircraft
        from .controls import ControlSchedule

        form, env = driver.form, driver.env
        if form.name not in K.KERNEL_FORMULATIONS or driver.integrator not in ("rk4", "euler", "rk2", "heun"):
            return None
        if not isinstance(env.aircraft, Aircraft) or not isinstance(env.controls, ControlSchedule):
            return None
        ac, ctl = env.aircraft, env.controls
        attitude = "roll_rate_rps" if form.control == "roll_rate" else "bank_rad"
        p = ac.params(g=env.g, thrust_sideslip_rad=env.thrust_sideslip_rad,
                      plane_heading_rad=float(getattr(form, "chi0", 0.0)))
        from .model.tables import pack_records

        cdata, co = pack_records([ctl.table(name) for name in ("lift_coefficient", "throttle", attitude)])
        lim = getattr(ac, "limits", None)
        en = driver.enabled
        ev = np.full(K.EV_SIZE, math.nan)
        ev[K.EV_GROUND] = 1.0 if "ground" in en else 0.0
        ev[K.EV_NMAX] = _limit(lim, "load_factor_max", "load_factor" in en)
        ev[K.EV_CLMAX] = _limit(lim, "cl_max", "lift_coefficient" in en)
        ev[K.EV_AMAX] = _limit(lim, "alpha_max_rad", "alpha" in en)
        ev[K.EV_VMIN] = _limit(lim, "speed_min_mps", "speed_min" in en)
        if form.name == "euler":
            ev[K.EV_FORM] = float(form.options["singular_cos_tol"])
        elif form.name == "vertical_plane":
            ev[K.EV_FORM] = float(form.options["bank_sin_tol"])
        ev[K.EV_HLO], ev[K.EV_HHI] = H_MIN_M, H_MAX_M
        if ac.beyond_table == "raise":
            if ac.mach_range is not None:
                ev[K.EV_MLO], ev[K.EV_MHI] = ac.mach_range
            if ac.altitude_range_m is not None:
                ev[K.EV_TLO], ev[K.EV_THI] = ac.altitude_range_m
        flags = np.array([bool(form.options.get("normalize", False)),
                          bool(form.options.get("positive_quaternion", False))])
        return cls(driver, K.get_advance(form.name, driver.integrator), p, cdata, np.array(co, dtype=np.int64), ev,
                   flags)

    def advance(self, s: float, y: np.ndarray, k_grid: int, n: int, mode: Any) -> tuple[bool, float, np.ndarray,
                                                                                         int, int]:
        """Compiled steps from the loop state; returns (moved, s, y, k_grid, n) for the Python loop."""
        d = self.driver
        end = d.t_end
        y = np.array(y, dtype=np.float64)
        moved = False
        out_s = np.empty(_ROWS)
        out_y = np.empty((_ROWS, y.size))
        out_e = np.empty(_ROWS)
        while True:
            code, s, k_grid, n, rows = self.kernel(
                y, float(s), int(k_grid), int(n), float(d.t0_s), float(end), float(d.step_s), int(d.max_steps),
                self.p, self.cdata, self.co, float(mode.bank_offset_rad), self.ev, self.flags, out_s, out_y, out_e, 0)
            if rows:
                moved = True
                eps = out_e[:rows] if d.form.name == "quaternion" else None
                d.rec.add_many(out_s[:rows].copy(), out_y[:rows].copy(), mode, None if eps is None else eps.copy())
            if code != K.FULL:
                return moved, float(s), y, int(k_grid), int(n)
