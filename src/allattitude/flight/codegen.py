"""Self-contained C code for a formulation's integration step (CasADi code generation).

:func:`generate_c` writes ``<name>.c`` and ``<name>.h``: the CasADi-generated functions

* ``<name>_step(x, u, h) -> x_next`` -- one explicit Runge-Kutta step (default RK4) of the
  formulation's ``state_derivatives`` with the controls ``u`` held over the step (zero-order
  hold, as a real-time loop applies its inputs), and
* ``<name>_deriv(x, u) -> xdot`` -- the derivatives themselves,

with the aircraft's tables, the atmosphere and the constants compiled in (no other file or
library is needed; ``-lm`` only), plus ``<name>_layout.h``: the state and control layouts
(index macros, names, units) and the calling convention.  The quaternion formulation's
step does not renormalize; a real-time loop divides q by |q| after each step as
:func:`~allattitude.flight.simulate.simulate` does.

Calling convention (CasADi's): ``int f(const double** arg, double** res, long long* iw,
double* w, int mem)`` with work sizes from ``f_work``; the ``_layout.h`` header wraps it in
``int <name>_step_simple(const double* x, const double* u, double h, double* x_next)``.

With a wind (``wind=``, a :mod:`allattitude.air` model, its parameters compiled in) the functions
take the time as well, since a gust is W(t): ``<name>_step(x, u, t, h)`` (the stages at t + c_i h)
and ``<name>_deriv(x, u, t)``; ``_step_simple`` gains ``double t`` before ``h``.  Regularized: t is
the state's own x[7] and the argument is ignored.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["generate_c", "step_function"]


def step_function(formulation: str, aircraft: Any, integrator: str = "rk4", set_index: int = 1, kind: str = "MX",
                  wind: Any = None, **params: Any) -> Any:
    """``casadi.Function`` ``(x, u, h) -> x_next`` of one explicit RK step with ``u`` held.

    ``kind="MX"`` (default) keeps each table lookup one node (compact C code); ``"SX"`` expands
    them into if-else chains (faster in CasADi's virtual machine, ~30x larger C code).  With a
    ``wind`` the function is ``(x, u, t, h) -> x_next`` (module docstring).
    """
    if wind is not None and wind.name != "none":
        return _wind_functions(formulation, aircraft, integrator, set_index, kind, wind, **params)[0]
    import casadi as ca

    from ..integrate import get_tableau
    from ..integrate.explicit import explicit_rk
    from .eom import get_model

    ca.GlobalOptions.setNumpyMode(1)
    model = get_model(formulation)
    # tables as a search and gathers: a plain step generates ~6x faster C than with B-spline nodes
    f = model.casadi_function(aircraft.params(**params), set_index, kind=kind, tables="gather")
    st, ct, _ = model.sets[set_index]
    tab = get_tableau(integrator)
    sym: Any = {"SX": ca.SX, "MX": ca.MX}[kind]  # the CasADi symbol class
    x = sym.sym("x", len(st))
    u = sym.sym("u", len(ct))
    h = sym.sym("h")
    x_next = explicit_rk(lambda i, ci, xi: f(xi, u), x, h, tab)  # the package's one RK step, u held
    return ca.Function("step", [x, u, h], [x_next], ["x", "u", "h"], ["x_next"])


def _wind_functions(formulation: str, aircraft: Any, integrator: str, set_index: int, kind: str, wind: Any,
                    **params: Any) -> tuple[Any, Any]:
    """``(step (x, u, t, h) -> x_next, deriv (x, u, t) -> xdot)`` in the wind (tables as gathers)."""
    import casadi as ca

    from ..integrate import get_tableau
    from ..integrate.explicit import explicit_rk
    from .eom import get_model
    from .eom.wind import checked_wind, derivatives_in_wind
    from .model.tables import mx_lookup

    ca.GlobalOptions.setNumpyMode(1)
    wind = checked_wind(wind)
    p = aircraft.params(wind=wind, **params)
    st, ct, _ = get_model(formulation).sets[set_index]
    f = derivatives_in_wind(formulation, set_index)
    sym: Any = {"SX": ca.SX, "MX": ca.MX}[kind]
    x, u, t, h = sym.sym("x", len(st)), sym.sym("u", len(ct)), sym.sym("t"), sym.sym("h")

    def rhs(xi: Any, ti: Any) -> Any:
        xs = [xi[i] for i in range(len(st))]
        return ca.vertcat(*[sym(o) if not isinstance(o, (int, float)) else sym(float(o))
                            for o in f(xs, [u[i] for i in range(len(ct))], p, xs[7] if formulation == "regularized"
                                       else ti)])

    tab = get_tableau(integrator)
    with mx_lookup("gather"):
        x_next = explicit_rk(lambda i, ci, xi: rhs(xi, t + ci * h), x, h, tab)
        xdot = rhs(x, t)
    return (ca.Function("step", [x, u, t, h], [x_next], ["x", "u", "t", "h"], ["x_next"]),
            ca.Function("deriv", [x, u, t], [xdot], ["x", "u", "t"], ["xdot"]))


def _c_name(name: str) -> str:
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise InputError(f"name: {name!r} is not a C identifier")
    return name


def generate_c(formulation: str, aircraft: Any, out_dir: str | Path, *, name: str | None = None,
               integrator: str = "rk4", wind: Any = None, **params: Any) -> dict[str, Path]:
    """Write ``<name>.c``, ``<name>.h`` and ``<name>_layout.h`` into ``out_dir``.

    Parameters
    ----------
    formulation : str
        A formulation name (two-system formulations: set 1).
    aircraft : Aircraft
        A library aircraft (its tables are compiled in).
    out_dir : path
        Created if missing.
    name : str, optional
        C prefix (default ``aa_<formulation>``).
    integrator : {"euler", "rk2", "heun", "rk4"}
    wind : WindModel, optional
        Compiled in; the functions then take the time t (module docstring).
    **params
        ``g``, ``thrust_sideslip_rad``, ``plane_heading_rad`` for :meth:`Aircraft.params`.

    Returns
    -------
    dict with keys ``c``, ``h``, ``layout`` (paths).
    """
    import casadi as ca

    from .eom import get_model

    name = _c_name(name or f"aa_{formulation}")
    model = get_model(formulation)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    windy = wind is not None and wind.name != "none"
    if windy:
        step, deriv = _wind_functions(formulation, aircraft, integrator, 1, "MX", wind, **params)
    else:
        step = step_function(formulation, aircraft, integrator, **params)
        deriv = model.casadi_function(aircraft.params(**params), kind="MX", tables="gather")
    step = ca.Function(f"{name}_step", step.mx_in(), step.call(step.mx_in()), step.name_in(), ["x_next"])
    deriv = ca.Function(f"{name}_deriv", deriv.mx_in(), deriv.call(deriv.mx_in()), deriv.name_in(), ["xdot"])
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long"})
    gen.add(step)
    gen.add(deriv)
    gen.generate(str(out) + "/")
    layout = out / f"{name}_layout.h"
    layout.write_text(_layout_header(name, formulation, model, aircraft, integrator, wind if windy else None),
                      encoding="utf-8")
    return {"c": out / f"{name}.c", "h": out / f"{name}.h", "layout": layout}


def _layout_header(name: str, formulation: str, model: Any, aircraft: Any, integrator: str, wind: Any = None) -> str:
    guard = f"{name.upper()}_LAYOUT_H"
    t_arg, t_c, t_set = ((", t", "double t, ", " arg[2] = &t; arg[3] = &h;") if wind is not None
                         else ("", "", " arg[2] = &h;"))
    lines = [f"/* {name}: allattitude '{formulation}' formulation, aircraft '{aircraft.name}', {integrator} step.",
             " *",
             f" * {name}_step(x, u{t_arg}, h) -> x_next   one {integrator} step, u held over the step (zero-order hold)",
             f" * {name}_deriv(x, u{t_arg}) -> xdot       the state derivatives",
             " * SI units, NED reference frame (x north, y east, h up = -z), wind axes; see the layouts below.",
             *([f" * In a {wind.name!r} wind (compiled in): t is the time [s]; speed and angles are air-relative,",
                " * positions over the ground."] if wind is not None else []),
             " */",
             f"#ifndef {guard}", f"#define {guard}", f'#include "{name}.h"', "",
             f"#define {name.upper()}_NX {len(model.state)}", f"#define {name.upper()}_NU {len(model.control)}", ""]
    lines.append("/* state x */")
    for i, e in enumerate(model.state):
        lines.append(f"#define {name.upper()}_X_{e.name.upper()} {i}  /* [{e.unit}] {e.description} */")
    lines.append("/* control u */")
    for i, e in enumerate(model.control):
        lines.append(f"#define {name.upper()}_U_{e.name.upper()} {i}  /* [{e.unit}] {e.description} */")
    lines += ["",
              "/* Convenience wrapper: returns 0 on success. */",
              "/* (work arrays on the stack; CasADi uses arg/res beyond the inputs/outputs as workspace) */",
              f"static inline int {name}_step_simple(const double* x, const double* u, {t_c}double h, double* x_next) {{",
              "  const double* arg[32]; double* res[32]; long long iw[64]; double w[8192];",
              "  long long sz_arg, sz_res, sz_iw, sz_w;",
              f"  if ({name}_step_work(&sz_arg, &sz_res, &sz_iw, &sz_w)) return 1;",
              "  if (sz_arg > 32 || sz_res > 32 || sz_iw > 64 || sz_w > 8192) return 2;",
              f"  arg[0] = x; arg[1] = u;{t_set} res[0] = x_next;",
              f"  return {name}_step(arg, res, iw, w, 0);",
              "}", "", f"#endif /* {guard} */", ""]
    return "\n".join(lines)
