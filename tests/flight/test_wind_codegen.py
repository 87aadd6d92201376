"""Generated C in wind (issue 21): the step and derivatives take the time, agree with the Python wind terms."""

import ctypes
import math
import shutil
import subprocess

import numpy as np
import pytest

from allattitude.air import DiscreteGust, TabulatedWind
from allattitude.flight.aircraft import F4
from allattitude.flight.codegen import generate_c, step_function
from allattitude.flight.eom.wind import derivatives_in_wind
from allattitude.integrate import get_tableau
from allattitude.integrate.explicit import rk_step

CC = shutil.which("cc") or shutil.which("gcc")
WINDS = {
    "table": TabulatedWind((0.0, 400.0, 1200.0, 3000.0), (5.0, 25.0, 35.0, 10.0),
                           tuple(math.radians(a) for a in (270.0, 240.0, 300.0, 330.0))),
    "gust": DiscreteGust(1.0, 250.0, 15.0, 200.0, speed_mps=8.0, from_rad=math.radians(60.0), up_rad=0.5,
                         shape="pulse"),
}


def _python_step(name, p, x, u, t, h):
    f = derivatives_in_wind(name)
    return rk_step(lambda s, y: np.array(f(y, u, p, s)), t, x, h, get_tableau("rk4"))


@pytest.mark.parametrize("wind", list(WINDS))
def test_casadi_step_in_wind_equals_the_python_step(wind):
    model = WINDS[wind]
    p = F4().params(wind=model)
    step = step_function("euler", F4(), wind=model)
    assert step.name_in() == ["x", "u", "t", "h"]
    x = np.array([10.0, -20.0, 600.0, 210.0, 0.4, 0.3, 18000.0])
    u = np.array([0.3, 0.9, 0.5])
    for t in (0.5, 1.3, 2.2):
        a = np.array(step(x, u, t, 0.01)).ravel()
        b = _python_step("euler", p, x, u, t, 0.01)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_generated_c_in_wind(tmp_path):
    model = WINDS["gust"]
    files = generate_c("quaternion", F4(), tmp_path, name="qw", wind=model)
    text = files["layout"].read_text()
    assert "double t, double h" in text and "'gust' wind" in text
    lib = tmp_path / "qw.so"
    subprocess.run([CC, "-O2", "-shared", "-fPIC", str(files["c"]), "-o", str(lib), "-lm"], check=True)
    so = ctypes.CDLL(str(lib))
    ll, D = ctypes.c_longlong, ctypes.POINTER(ctypes.c_double)
    sz = [ll() for _ in range(4)]
    so.qw_step_work(*[ctypes.byref(s) for s in sz])
    w = np.zeros(max(1, sz[3].value))
    iw = np.zeros(max(1, sz[2].value), dtype=np.int64)
    q = np.array([0.9, 0.1, 0.3, -0.2])
    x = np.r_[0.0, 0.0, 800.0, 200.0, q / np.linalg.norm(q), 18000.0]
    u = np.array([0.3, 0.9, 0.4])
    p = F4().params(wind=model)
    for t in (0.9, 1.4, 2.0):
        tt, hh = np.array([t]), np.array([0.01])
        out = np.zeros_like(x)
        arg = (D * sz[0].value)(x.ctypes.data_as(D), u.ctypes.data_as(D), tt.ctypes.data_as(D), hh.ctypes.data_as(D))
        res = (D * sz[1].value)(out.ctypes.data_as(D))
        assert so.qw_step(arg, res, iw.ctypes.data_as(ctypes.POINTER(ll)), w.ctypes.data_as(D), 0) == 0
        np.testing.assert_allclose(out, _python_step("quaternion", p, x, u, t, 0.01), rtol=1e-12, atol=1e-9)
