"""Suite-wide fixtures: results that several test modules read are computed once per session.

Under pytest-xdist each worker is its own process; :func:`once_per_session` lets the first
worker that needs a result compute it and the others load it (pickled in the session's base
directory), so e.g. the quick capability matrix is run once however the tests are spread.
"""

from __future__ import annotations

import copy
import os
import pickle
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest


def once_per_session(tmp_path_factory: pytest.TempPathFactory, name: str,
                     compute: Callable[[Path], Any], timeout_s: float = 900.0) -> tuple[Path, Any]:
    """``(folder, compute(folder))``, computed once per test session (shared by xdist workers)."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        out = tmp_path_factory.mktemp(name)
        return out, compute(out)
    root = tmp_path_factory.getbasetemp().parent  # this session's directory, shared by its workers
    out, blob, done = root / name, root / f"{name}.pickle", root / f"{name}.done"
    try:
        fd = os.open(root / f"{name}.lock", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:  # another worker computes it: wait for its marker
        deadline = time.monotonic() + timeout_s
        while not done.exists():
            if time.monotonic() > deadline:
                pytest.fail(f"the shared {name} run did not finish (other xdist worker)")
            time.sleep(0.2)
        if done.read_text() != "ok":
            pytest.fail(f"the shared {name} run failed in another xdist worker")
        return out, pickle.loads(blob.read_bytes())
    os.close(fd)
    try:
        out.mkdir()
        result = compute(out)
        blob.write_bytes(pickle.dumps(result))
    except BaseException:
        done.write_text("failed")
        raise
    done.write_text("ok")
    return out, result


@pytest.fixture(scope="session")
def quick_matrix(tmp_path_factory) -> tuple[Path, dict]:
    """``(folder, result)`` of ``run_matrix(folder, quick=True)``, run once per session.

    Tests must not modify ``result`` (copy it first); ``folder`` holds matrix.json and matrix.md.
    """
    from allattitude.maneuvers.matrix import run_matrix

    return once_per_session(tmp_path_factory, "quick_matrix", lambda out: run_matrix(out, quick=True))


def replay_quick_matrix(quick_matrix: tuple[Path, dict], real: Callable[..., dict]) -> Callable[..., dict]:
    """A stand-in for ``run_matrix`` that answers ``quick=True`` calls from the session's one quick run
    (its files copied into the caller's folder, a deep copy of its result) and passes others to ``real``."""
    src, result = quick_matrix

    def run_matrix(out_dir: Any, quick: bool = False) -> dict:
        if not quick:
            return real(out_dir, quick=quick)
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for f in ("matrix.json", "matrix.md"):
            shutil.copy2(src / f, out / f)
        return copy.deepcopy(result)

    return run_matrix


@pytest.fixture(scope="session")
def quick_matrix_replay(quick_matrix) -> Callable[[Callable[..., dict]], Callable[..., dict]]:
    """``replay(real_run_matrix)``: :func:`replay_quick_matrix` bound to the session's quick matrix
    (for session fixtures, which cannot use ``monkeypatch``: ``pytest.MonkeyPatch.context()``)."""
    return lambda real: replay_quick_matrix(quick_matrix, real)


@pytest.fixture
def shared_quick_matrix(quick_matrix, monkeypatch) -> tuple[Path, dict]:
    """``allattitude.maneuvers.matrix.run_matrix(..., quick=True)`` answered by :func:`quick_matrix`
    for this test (the CLI and the report look it up when called)."""
    import allattitude.maneuvers.matrix as matrix

    monkeypatch.setattr(matrix, "run_matrix", replay_quick_matrix(quick_matrix, matrix.run_matrix))
    return quick_matrix
