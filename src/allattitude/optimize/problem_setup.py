"""What both transcriptions (collocation, shooting) need of a problem in one formulation.

:class:`ProblemSetup` checks that the formulation can state the problem (controls, terminal and
interior conditions, open initial bank), splits the controls into free and fixed ones, and
builds the pieces on the formulation's symbolic model: the parameter record ``p``, the
derivative function ``f`` (CasADi MX), the path-constraint function, control scales and the
fixed initial state.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..flight.eom import get_model
from .problem import Problem
from .quantities import has_quantity, path_quantities, quantity

__all__ = ["ProblemSetup", "CONTROL_KEYS_BY_ENTRY"]

_DEG = math.pi / 180.0
#: Problem key and factor to SI of each control-layout entry.
CONTROL_KEYS_BY_ENTRY = {"lift_coefficient": ("lift_coefficient", 1.0), "throttle": ("throttle", 1.0),
                         "bank_rad": ("bank_deg", _DEG), "roll_rate_rps": ("roll_rate_dps", _DEG)}
#: Problem key of a terminal condition -> (quantity, factor to SI).
_FINAL = {"h_m": ("h_m", 1.0), "speed_mps": ("speed_mps", 1.0), "mach": ("mach", 1.0),
          "heading_deg": ("heading_rad", _DEG), "flight_path_deg": ("flight_path_rad", _DEG),
          "x_m": ("x_m", 1.0), "y_m": ("y_m", 1.0)}
#: Scale of an unbounded control (SI): CL 1, throttle 1, bank pi rad, roll rate 100 deg/s.
_CONTROL_SCALE = {"lift_coefficient": 1.0, "throttle": 1.0, "bank_deg": math.pi, "roll_rate_dps": 100.0 * _DEG}
_SCALE_FLOOR = {"m": 1e3, "m/s": 1e2, "rad": 1.0, "kg": 1e3}


class ProblemSetup:
    """A problem in one formulation, checked; the parts every transcription shares.

    Attributes
    ----------
    model, st, ct : the formulation's model and its state and control layouts
    p : FlightParams
    f : casadi.Function (x, u) -> xdot (MX)
    free, fixed : indices of the optimized controls; {index: SI value} of the held ones
    control_bounds : the problem's bounds of this formulation's controls (user units)
    ignored : problem entries this formulation has no control for (another formulation's problem)
    open_bank : the initial bank is an optimization parameter (quaternion state)
    """

    def __init__(self, problem: Problem, formulation: str, method: str):
        import casadi as ca

        self.problem = problem
        self.formulation = formulation
        model = get_model(formulation)
        if model.independent != "time":
            raise ConfigError(f"formulation {formulation!r}: its independent variable is {model.independent}, "
                              f"not time; {method} needs a time formulation")
        from .hybrid import HYBRID_FORMULATIONS

        #: a mu-controlled formulation flown with the dummy control and located events (shooting only)
        self.hybrid = method == "shooting" and formulation in HYBRID_FORMULATIONS
        if len(model.sets) > 1 and not self.hybrid:
            raise ConfigError(f"formulation {formulation!r} switches between two equation sets during flight; "
                              f"{method} takes single-set formulations (quaternion, euler, vertical_plane, ...)"
                              + ("; shooting takes it with the dummy control" if method != "shooting" else ""))
        self.model = model
        self.st, self.ct = model.state, model.control
        #: the layout that terminal, interior and path conditions read: the formulation's own state,
        #: or for the hybrid formulations the set-1 view (x, y, h, V, chi, gamma, m) of their state
        self.qst = get_model("euler").state if self.hybrid else self.st
        heading = problem.initial.heading_rad if formulation == "vertical_plane" else 0.0
        self.p = problem.aircraft.params(plane_heading_rad=heading, wind=problem.wind)
        if problem.wind is not None:
            from ..errors import InputError
            from ..flight.eom.wind import check_wind_for

            try:
                check_wind_for(formulation, problem.wind, heading)
            except InputError as exc:
                raise ConfigError(f"problem {problem.name!r}: {exc}") from None
        self._check_problem()
        self._f: Any = None
        self._f_wind: Any = None
        ca.GlobalOptions.setNumpyMode(1)  # NumPy functions on CasADi symbols (the path and terminal conditions)
        self._ca = ca

    @property
    def f(self) -> Any:
        """The formulation's derivative function (x, u) -> xdot on MX, built when first asked for (a
        set-up made only to check the problem never builds it)."""
        if self._f is None:
            from .memo import MODELS, fingerprint

            self._f = MODELS.get(fingerprint("model", self.formulation, self.p),
                                 lambda: self.model.casadi_function(self.p, kind="MX"))
        return self._f

    @f.setter
    def f(self, fn: Any) -> None:
        self._f = fn

    @property
    def f_wind(self) -> Any:
        """``(x, u, t) -> xdot`` on MX in the problem's wind (:func:`~allattitude.flight.eom.wind.derivatives_in_wind`,
        B-spline tables as :attr:`f`); None in still air, where :attr:`f` is the dynamics."""
        if self.problem.wind is None:
            return None
        if self._f_wind is None:
            from .memo import MODELS, fingerprint

            self._f_wind = MODELS.get(fingerprint("model in wind", self.formulation, self.p), self._wind_function)
        return self._f_wind

    def _wind_function(self) -> Any:
        from ..flight.eom.wind import derivatives_in_wind
        from ..flight.model.tables import mx_lookup

        ca = self._ca
        fn = derivatives_in_wind(self.formulation)
        x, u, t = ca.MX.sym("x", len(self.st)), ca.MX.sym("u", len(self.ct)), ca.MX.sym("t")
        with mx_lookup("bspline"):
            out = fn([x[i] for i in range(len(self.st))], [u[i] for i in range(len(self.ct))], self.p, t)
        xdot = ca.vertcat(*[ca.MX(float(o)) if isinstance(o, (int, float)) else ca.MX(o) for o in out])
        return ca.Function(f"{self.formulation}_wind", [x, u, t], [xdot], ["x", "u", "t"], ["xdot"])

    @property
    def n_x(self) -> int:
        return len(self.st)

    # -- problem checks ------------------------------------------------------------------------
    def _check_problem(self) -> None:
        pr = self.problem
        where = f"problem {pr.name!r} in formulation {self.formulation!r}"
        own = self.formulation == pr.formulation
        have = {CONTROL_KEYS_BY_ENTRY[n][0] for n in self.ct.names}
        #: control bounds and fixed controls of the problem that this formulation has no control for
        #: (only when it is not the problem's own formulation; reported in the solution)
        self.ignored: list[str] = []
        self.control_bounds = {}
        for key in ("lift_coefficient", "throttle", "roll_rate_dps", "bank_deg"):
            if key in pr.controls and key not in have:
                # a control the problem holds fixed (e.g. wings level) cannot be dropped silently
                raise ConfigError(f"{where}: controls.{key} is held at {pr.controls[key]:g} by the problem, but this "
                                  f"formulation has no such control (controls: {', '.join(self.ct.names)})")
            if key in pr.bounds and key not in have:
                if own:
                    raise ConfigError(f"{where}: bounds.{key}: this formulation has no such control "
                                      f"(controls: {', '.join(self.ct.names)})")
                self.ignored.append(f"bounds.{key}")
            if key in pr.bounds and key in have:
                self.control_bounds[key] = pr.bounds[key]
        self.free: list[int] = []
        self.fixed: dict[int, float] = {}
        for i, name in enumerate(self.ct.names):
            key, fac = CONTROL_KEYS_BY_ENTRY[name]
            if key in pr.controls:
                self.fixed[i] = pr.controls[key] * fac
            else:
                self.free.append(i)
        quat = all(n in self.st.names for n in ("q0", "q1", "q2", "q3"))
        qst = self.qst
        for what, key in [("final", k) for k in pr.final] + [("interior", k) for k in pr.interior]:
            if key == "bank_deg":
                ok = quat or ("bank_rad" in self.ct.names and "flight_path_rad" in qst.names)
            elif key == "heading_deg":
                ok = quat or "heading_rad" in qst.names
            else:
                ok = has_quantity(qst, _FINAL[key][0])
            if not ok:
                raise ConfigError(f"{where}: {what}.{key}: the state ({', '.join(self.st.names)}) does not carry it")
        self.open_bank = "bank_deg" in pr.open_initial and quat
        if "bank_deg" in pr.open_initial and not quat:
            i_bank = self.ct.names.index("bank_rad") if "bank_rad" in self.ct.names else None
            if i_bank is None or i_bank in self.fixed:
                raise ConfigError(f"{where}: open_initial bank_deg: this formulation has no free bank to leave open")
            # a bank control is free at t = 0 already: nothing to add
        if self.formulation == "vertical_plane":
            mu = pr.controls.get("bank_deg")
            if mu is None or abs(math.sin(mu * _DEG)) > 1e-12:
                raise ConfigError(f"{where}: the vertical plane needs controls.bank_deg fixed at 0 or 180")

    def control_scales(self) -> np.ndarray:
        """SI scale of each free control: the larger end of its bound, else a typical size."""
        out = []
        for i in self.free:
            key, fac = CONTROL_KEYS_BY_ENTRY[self.ct.names[i]]
            if key in self.control_bounds:
                lo, hi = self.control_bounds[key]
                out.append(max(abs(lo), abs(hi), 1e-3) * fac)
            else:
                out.append(_CONTROL_SCALE[key])
        return np.array(out)

    def control_bounds_si(self) -> dict[str, tuple[float, float]]:
        """SI bounds of the free controls by layout entry (the problem's bounds; throttle [0, 1])."""
        out = {}
        for i in self.free:
            name = self.ct.names[i]
            key, fac = CONTROL_KEYS_BY_ENTRY[name]
            if key in self.control_bounds:
                out[name] = (self.control_bounds[key][0] * fac, self.control_bounds[key][1] * fac)
            elif key == "throttle":
                out[name] = (0.0, 1.0)
        return out

    def path_function(self, state_bounds: bool = False) -> tuple[Any, list[str], np.ndarray, np.ndarray, np.ndarray]:
        """``(casadi.Function (x, u) -> c, keys, lower, upper, scale)`` of the problem's path constraints.

        Angle of attack, Mach, load factor and dynamic pressure always; altitude and speed when
        the state does not carry them, or always with ``state_bounds`` (shooting, whose states
        are not variables that can be bounded).
        """
        ca = self._ca
        pr = self.problem
        keys = [k for k in ("alpha_deg", "mach", "load_factor", "dynamic_pressure_pa") if k in pr.bounds]
        for k in ("h_m", "speed_mps"):
            if k in pr.bounds and (state_bounds or k not in self.st.names):
                keys.append(k)
        qst = self.qst  # (the hybrid formulations' path function takes their set-1 view)
        x = ca.MX.sym("x", len(qst))
        u = ca.MX.sym("u", len(self.ct))
        xs = [x[i] for i in range(len(qst))]
        expr = path_quantities(quantity(qst, "h_m", xs, self.p), quantity(qst, "speed_mps", xs, self.p),
                               quantity(qst, "mass_kg", xs, self.p), u[self.ct.index("lift_coefficient")],
                               u[self.ct.index("throttle")], self.p)
        lo = np.array([pr.bounds[k][0] for k in keys])
        hi = np.array([pr.bounds[k][1] for k in keys])
        scale = np.array([max(abs(a), abs(b), 1e-6) for a, b in zip(lo, hi)])
        fn = ca.Function("path", [x, u], [ca.vertcat(*[expr[k] for k in keys])] if keys else [ca.MX(0, 1)])
        return fn, keys, lo, hi, scale

    def _initial_state(self) -> np.ndarray:
        """The fixed initial state vector (via the formulation's own initial-state code; with an
        open initial bank the quaternion entries are set by a constraint instead)."""
        from ..flight.controls import ControlSchedule
        from ..flight.eom import Env, get_formulation
        from ..flight.eom.two_system import SWITCH_TO_SET2_DEG

        pr = self.problem
        # initial() takes the run's Env; of a schedule only the bank at t0 is read (by a two-system
        # set-2 start, refused below), so one node holding the initial bank (lift, throttle unread)
        env = Env(aircraft=pr.aircraft, controls=ControlSchedule([0.0], [0.0], [1.0], bank_rad=[pr.initial.bank_rad]))
        if self.formulation.startswith("two_system"):
            # set 1 is the euler state (two_system_rpy: with its unused slot); a start in set 2
            # (|gamma| at or beyond the switch angle) would need the set-2 angles of the initial bank
            if abs(pr.initial.flight_path_rad) >= math.radians(SWITCH_TO_SET2_DEG):
                raise ConfigError(f"problem {pr.name!r} in formulation {self.formulation!r}: shooting starts the "
                                  f"two-system methods in set 1 (|flight path| < {SWITCH_TO_SET2_DEG:g} deg); the "
                                  "initial flight path is "
                                  f"{math.degrees(pr.initial.flight_path_rad):.6g} deg")
            y0, _ = get_formulation("euler").initial(pr.initial, pr.mass_kg, env, 0.0)
            y0 = np.asarray(y0, dtype=float)
            return np.insert(y0, 6, 0.0) if self.formulation == "two_system_rpy" else y0
        form = get_formulation(self.formulation)
        y0, _ = form.initial(pr.initial, pr.mass_kg, env, 0.0)
        return np.asarray(y0, dtype=float)

