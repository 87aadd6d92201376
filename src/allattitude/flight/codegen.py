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
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["generate_c", "step_function"]


def step_function(formulation: str, aircraft: Any, integrator: str = "rk4", set_index: int = 1, kind: str = "MX",
                  **params: Any) -> Any:
    """``casadi.Function`` ``(x, u, h) -> x_next`` of one explicit RK step with ``u`` held.

    ``kind="MX"`` (default) keeps each table lookup one node (compact C code); ``"SX"`` expands
    them into if-else chains (faster in CasADi's virtual machine, ~30x larger C code).
    """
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


def _c_name(name: str) -> str:
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise InputError(f"name: {name!r} is not a C identifier")
    return name


def generate_c(formulation: str, aircraft: Any, out_dir: str | Path, *, name: str | None = None,
               integrator: str = "rk4", **params: Any) -> dict[str, Path]:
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
    step = step_function(formulation, aircraft, integrator, **params)
    step = ca.Function(f"{name}_step", step.mx_in(), step.call(step.mx_in()), ["x", "u", "h"], ["x_next"])
    deriv = model.casadi_function(aircraft.params(**params), kind="MX", tables="gather")
    deriv = ca.Function(f"{name}_deriv", deriv.mx_in(), deriv.call(deriv.mx_in()), ["x", "u"], ["xdot"])
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long"})
    gen.add(step)
    gen.add(deriv)
    gen.generate(str(out) + "/")
    layout = out / f"{name}_layout.h"
    layout.write_text(_layout_header(name, formulation, model, aircraft, integrator), encoding="utf-8")
    return {"c": out / f"{name}.c", "h": out / f"{name}.h", "layout": layout}


def _layout_header(name: str, formulation: str, model: Any, aircraft: Any, integrator: str) -> str:
    guard = f"{name.upper()}_LAYOUT_H"
    lines = [f"/* {name}: allattitude '{formulation}' formulation, aircraft '{aircraft.name}', {integrator} step.",
             " *",
             f" * {name}_step(x, u, h) -> x_next   one {integrator} step, u held over the step (zero-order hold)",
             f" * {name}_deriv(x, u) -> xdot       the state derivatives",
             " * SI units, NED reference frame (x north, y east, h up = -z), wind axes; see the layouts below.",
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
              f"static inline int {name}_step_simple(const double* x, const double* u, double h, double* x_next) {{",
              "  const double* arg[32]; double* res[32]; long long iw[64]; double w[8192];",
              "  long long sz_arg, sz_res, sz_iw, sz_w;",
              f"  if ({name}_step_work(&sz_arg, &sz_res, &sz_iw, &sz_w)) return 1;",
              "  if (sz_arg > 32 || sz_res > 32 || sz_iw > 64 || sz_w > 8192) return 2;",
              "  arg[0] = x; arg[1] = u; arg[2] = &h; res[0] = x_next;",
              f"  return {name}_step(arg, res, iw, w, 0);",
              "}", "", f"#endif /* {guard} */", ""]
    return "\n".join(lines)
