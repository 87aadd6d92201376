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
