"""warm_kernels: the 2006 study's kernels compiled from the other end, once each, until the two processes meet."""

import time

from allattitude.studies.shin2006 import warm
from allattitude.studies.shin2006.runs import _specs


def test_warm_runs_each_kernel_once_from_the_end_and_stops_where_the_study_was(monkeypatch):
    calls = []
    loaded_after = 5

    def fake(duration, step, method, integrator, options):
        calls.append((method, integrator, dict(options)))
        if len(calls) <= loaded_after:  # "compiling": burns CPU
            t0 = time.process_time()
            while time.process_time() - t0 < warm.LOADED_CPU_S + 0.05:
                pass

    monkeypatch.setattr(warm, "_propagate", fake)
    n = warm.warm_kernels()
    assert n == loaded_after and len(calls) == loaded_after + 1  # the sixth came from the cache: stop
    last = _specs(False)[-1]
    assert calls[0] == (last.method, last.integrator, last.options)
    kernels = [(m, i, o.get("startup"), m == "quaternion" and o.get("k") == 0) for m, i, o in calls]
    assert len(set(kernels)) == len(kernels), "a kernel was run twice"


def test_warm_stops_when_told(monkeypatch):
    monkeypatch.setattr(warm, "_propagate", lambda *a: None)
    assert warm.warm_kernels(stop=lambda: True) == 0
