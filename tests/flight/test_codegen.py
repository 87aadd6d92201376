"""Generated C step: compiled with the system compiler, called through ctypes, equal to the Python step."""

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

from allattitude.flight.aircraft import F4
from allattitude.flight.codegen import generate_c
from allattitude.flight.eom import get_model
from allattitude.integrate import get_tableau
from allattitude.integrate.explicit import rk_step

CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


class CStep:
    """ctypes wrapper of a generated ``<name>_step``."""

    def __init__(self, lib_path, name):
        self.lib = ctypes.CDLL(str(lib_path))
        ll = ctypes.c_longlong
        self.sz = [ll() for _ in range(4)]
        getattr(self.lib, f"{name}_step_work")(*[ctypes.byref(s) for s in self.sz])
        self.fn = getattr(self.lib, f"{name}_step")
        self.w = np.zeros(max(1, self.sz[3].value))
        self.iw = np.zeros(max(1, self.sz[2].value), dtype=np.int64)

    def __call__(self, x, u, h):
        D = ctypes.POINTER(ctypes.c_double)
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        hh = np.array([float(h)])
        out = np.zeros_like(x)
        arg = (D * self.sz[0].value)(x.ctypes.data_as(D), u.ctypes.data_as(D), hh.ctypes.data_as(D))
        res = (D * self.sz[1].value)(out.ctypes.data_as(D))
        rc = self.fn(arg, res, self.iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)), self.w.ctypes.data_as(D), 0)
        assert rc == 0
        return out


def _states(name, rng, n):
    model = get_model(name)
    x = np.empty((n, len(model.state)))
    x[:, 0:2] = rng.uniform(-1e4, 1e4, (n, 2))
    x[:, 2] = rng.uniform(-200, 22000, n)
    x[:, 3] = rng.uniform(60, 600, n)
    if name == "quaternion":
        q = rng.normal(size=(n, 4))
        x[:, 4:8] = q / np.linalg.norm(q, axis=1, keepdims=True)
    else:
        x[:, 4:-1] = rng.uniform(-1.4, 1.4, (n, len(model.state) - 5))
    x[:, -1] = rng.uniform(1.2e4, 2.1e4, n)
    u = np.column_stack([rng.uniform(-0.3, 1.2, n), rng.uniform(0, 1, n), rng.uniform(-2, 2, n)])
    return x, u


@pytest.mark.parametrize("formulation", ["quaternion", "vertical_plane"])
def test_generated_step_equals_the_python_step(formulation, tmp_path):
    f4 = F4()
    name = f"aa_{formulation}"
    paths = generate_c(formulation, f4, tmp_path, name=name)
    lib = tmp_path / f"lib{name}.so"
    subprocess.run([CC, "-O2", "-shared", "-fPIC", "-o", str(lib), str(paths["c"]), "-lm"], check=True)
    step = CStep(lib, name)
    model = get_model(formulation)
    p = f4.params()
    tab = get_tableau("rk4")
    x, u = _states(formulation, np.random.default_rng(1), 200)
    worst = 0.0
    for xi, ui in zip(x, u):
        ref = rk_step(lambda s, y: model.evaluate(y, ui, p), 0.0, xi, 0.02, tab)
        got = step(xi, ui, 0.02)
        worst = max(worst, float(np.max(np.abs(got - ref) / (1.0 + np.abs(ref)))))
    assert worst < 1e-12


def test_layout_header_and_simple_wrapper_compile_and_run(tmp_path):
    f4 = F4()
    paths = generate_c("quaternion", f4, tmp_path, name="qstep")
    text = paths["layout"].read_text()
    assert "#define QSTEP_X_Q0 4" in text and "#define QSTEP_U_ROLL_RATE_RPS 2" in text
    main = tmp_path / "main.c"
    main.write_text('#include <stdio.h>\n#include "qstep_layout.h"\n'
                    "int main(void) {\n"
                    "  double x[QSTEP_NX] = {0, 0, 3000, 250, 1, 0, 0, 0, 19000};\n"
                    "  double u[QSTEP_NU] = {0.3, 1.0, 0.0};\n  double xn[QSTEP_NX];\n"
                    "  for (int k = 0; k < 50; ++k) {\n"
                    "    if (qstep_step_simple(x, u, 0.02, xn)) return 1;\n"
                    "    for (int i = 0; i < QSTEP_NX; ++i) x[i] = xn[i];\n  }\n"
                    '  for (int i = 0; i < QSTEP_NX; ++i) printf("%.17g\\n", x[i]);\n  return 0;\n}\n')
    exe = tmp_path / "main"
    subprocess.run([CC, "-O2", "-o", str(exe), str(main), str(paths["c"]), "-lm", f"-I{tmp_path}"], check=True)
    out = np.array([float(v) for v in subprocess.run([str(exe)], check=True, capture_output=True,
                                                      text=True).stdout.split()])
    model = get_model("quaternion")
    p = f4.params()
    y = np.array([0, 0, 3000, 250, 1, 0, 0, 0, 19000.0])
    for _ in range(50):
        y = rk_step(lambda s, yy: model.evaluate(yy, np.array([0.3, 1.0, 0.0]), p), 0.0, y, 0.02, get_tableau("rk4"))
    np.testing.assert_allclose(out, y, rtol=1e-12, atol=1e-9)


def test_cli_codegen_writes_the_files(tmp_path):
    from allattitude.cli import main

    assert main(["codegen", "euler", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "aa_euler.c").exists() and (tmp_path / "aa_euler_layout.h").exists()
    assert main(["codegen", "euler", "--name", "9x", "--out", str(tmp_path)]) == 2
