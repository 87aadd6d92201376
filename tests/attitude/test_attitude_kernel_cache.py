"""The on-disk numba cache serves the right kernel to a new process.

Kernels are closures specialised per (method, scheme) and share one source line, so a cache
that keyed them by function name alone would hand every pair the first pair's machine code.
Each pair is run here in this process (compiling or loading it), then in two fresh Python
processes that must find it in the cache: the results must be bit-identical to this
process's, and different pairs must give different results with the orders they should
(euler 1, rk4 4, buss2 2 on the coning problem).
"""

import json
import os
import subprocess
import sys

import numpy as np

import allattitude as aa

PAIRS = [("quaternion", "euler"), ("quaternion", "rk4"), ("dcm", "rk4"), ("quaternion", "buss2")]
STEPS = (0.02, 0.01)

SCRIPT = r"""
import json, sys
import allattitude as aa
from allattitude.attitude.rates import coning
from allattitude.rotation import attitude_error
pairs, steps = json.loads(sys.argv[1])
out = {}
for m, i in pairs:
    res = []
    for h in steps:
        tr = aa.propagate(coning(1.0, 2.0), 1.0, h, method=m, integrator=i, k=0.0) if m == "quaternion" and i == "euler" \
            else aa.propagate(coning(1.0, 2.0), 1.0, h, method=m, integrator=i)
        err = float(attitude_error(tr.quat[-1], coning(1.0, 2.0).closed_form(tr.t[-1])))
        res.append([tr.native_state[-1].tolist(), err])
    out[m + "/" + i] = res
print(json.dumps(out))
"""


def _run_here():
    ns = {}
    exec(compile(SCRIPT.replace("json.loads(sys.argv[1])", repr((PAIRS, STEPS))).replace(
        "print(json.dumps(out))", ""), "<cache-script>", "exec"), ns)
    return json.loads(json.dumps(ns["out"]))


def _run_fresh():
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps([PAIRS, STEPS])], capture_output=True, text=True,
                          env=env, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_fresh_processes_load_the_right_kernels():
    here = _run_here()
    first = _run_fresh()
    second = _run_fresh()
    assert first == here and second == here  # same machine code, bit for bit
    finals = {k: tuple(v[-1][0]) for k, v in here.items()}
    assert len(set(finals.values())) == len(PAIRS), finals
    for key, p in (("quaternion/euler", 1), ("quaternion/rk4", 4), ("dcm/rk4", 4), ("quaternion/buss2", 2)):
        e1, e2 = here[key][0][1], here[key][1][1]
        assert abs(np.log2(e1 / e2) - p) <= 0.3, (key, e1, e2)


EDIT_SCRIPT = r"""
import json
import numpy as np
import allattitude as aa
from allattitude.attitude.quaternion import quat_rate
w, h, n = (0.3, -0.2, 0.5), 0.1, 10
tr = aa.propagate(w, n * h, h, integrator="euler", k=0.0)
x = np.array([1.0, 0.0, 0.0, 0.0])
for _ in range(n):  # the same Euler steps with whatever quat_rate the source now says
    x = x + h * np.array(quat_rate(*x, *w, 0.0))
print(json.dumps([tr.native_state[-1].tolist(), x.tolist()]))
"""


def test_editing_a_physics_module_recompiles(tmp_path):
    """Numba watches only the defining file of a cached function.  Editing the physics in
    quaternion.py (not _kernels.py) must not leave a new process running the old machine
    code: its kernel must follow the edited source."""
    import shutil

    pkg = os.path.dirname(aa.__file__)
    src = tmp_path / "src"
    shutil.copytree(pkg, src / "allattitude", ignore=shutil.ignore_patterns("__pycache__"))
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(tmp_path / "numba_cache"))

    def run():
        proc = subprocess.run([sys.executable, "-c", EDIT_SCRIPT], capture_output=True, text=True, env=env,
                              timeout=600, check=False, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr[-2000:]
        kernel, python = json.loads(proc.stdout.strip().splitlines()[-1])
        return np.array(kernel), np.array(python)

    k0, p0 = run()  # compiles and fills the cache
    np.testing.assert_allclose(k0, p0, rtol=0, atol=1e-15)
    qfile = src / "allattitude" / "attitude" / "quaternion.py"
    text = qfile.read_text()
    old = "0.5 * (q0 * r + q1 * q - q2 * p),"  # in quat_kinematics, which the k = 0 kernels run alone
    assert old in text
    qfile.write_text(text.replace(old, "0.5 * (q0 * r - q1 * q - q2 * p),  # edited"))
    k1, p1 = run()
    assert np.max(np.abs(p1 - p0)) > 1e-3  # the edit matters
    np.testing.assert_allclose(k1, p1, rtol=0, atol=1e-15)  # and the kernel follows it
