"""The benchmarks' in-run C baseline computes the same trajectory as the library.

Every benchmark figure is a ratio to this baseline, so it must integrate the same equations
(quaternion RK-4 on the 2006 study's profile, renormalized every step).  No timing is checked.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cbaseline(tmp_path_factory):
    if shutil.which("gcc") is None:
        pytest.skip("gcc not available")
    sys.path.insert(0, str(ROOT))
    try:
        from benchmarks import _cbaseline
    finally:
        sys.path.remove(str(ROOT))
    return _cbaseline, _cbaseline.build(out_dir=tmp_path_factory.mktemp("cbaseline"))


@pytest.mark.parametrize("nsteps,step", [(1000, 0.01), (200, 0.05)])
def test_c_baseline_matches_propagate(cbaseline, nsteps, step):
    import allattitude
    from allattitude.rotation import attitude_error

    mod, exe = cbaseline
    res = mod.run(exe, nsteps, step, 1)
    q_c = np.array(res["final_quat"])
    assert abs(np.linalg.norm(q_c) - 1.0) < 1e-14
    tr = allattitude.propagate("shin2006", nsteps * step, step, method="quaternion", integrator="rk4",
                               k=0.0, renormalize="every_step")
    # same algorithm, same arithmetic up to operation order: agreement at round-off level
    assert attitude_error(tr.quat[-1], q_c) < 1e-12
    # and it is not trivially the identity (the profile really rotates the body)
    assert attitude_error(q_c, [1.0, 0.0, 0.0, 0.0]) > 0.1
    assert res["ns_per_step_min"] > 0


def test_c_baseline_rejects_bad_arguments(cbaseline):
    mod, exe = cbaseline
    with pytest.raises(RuntimeError, match="failed"):
        mod.run(exe, 0, 0.01, 1)
