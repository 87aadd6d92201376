"""The NLP's functions compiled to machine code, cached on disk.

CasADi evaluates an NLP's constraint Jacobian and Lagrangian Hessian with its virtual machine;
generated C code compiled by the system C compiler runs them several times faster (measured on
min-time-climb, 18 intervals: Hessian 80 -> 11 ms, Jacobian 62 -> 11 ms over a solve).  Compiling
takes seconds, so the shared object is cached: the key is a hash of the serialized NLP graph
(every constant in it: tables, mesh, scales, initial conditions built into the graph) and of the
CasADi version, so a cached object is only ever used for the very same NLP.

Cache directory: ``$ALLATTITUDE_CACHE_DIR/nlp`` or ``~/.cache/allattitude/nlp``.  Compiler:
``$CC`` or ``gcc``, with ``-O1`` (``-O2`` and ``-O3`` took longer to compile for no measured gain).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from ..errors import AllAttitudeError

__all__ = ["cache_dir", "compiled_nlp_path", "CompileError"]


class CompileError(AllAttitudeError):
    """The C compiler is missing or failed on the generated NLP code."""


def cache_dir() -> Path:
    root = os.environ.get("ALLATTITUDE_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "allattitude"
    return base / "nlp"


def compiled_nlp_path(nlp: dict[str, Any], make_solver: Any) -> tuple[Path, bool]:
    """Path of the shared object of the NLP's functions, compiling it if it is not cached.

    ``make_solver()`` returns the (virtual-machine) ``nlpsol`` whose functions are generated; it
    is only called on a cache miss.  Returns ``(path, was_cached)``.  Raises
    :class:`CompileError` with the compiler's message.
    """
    import casadi as ca

    graph = ca.Function("nlp_key", [nlp["x"]], [nlp["f"], nlp["g"]]).serialize()
    key = hashlib.sha256((ca.__version__ + "\0" + graph).encode()).hexdigest()[:24]
    out_dir = cache_dir()
    target = out_dir / f"nlp_{key}.so"
    if target.exists():
        return target, True
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        raise CompileError(f"compiled NLP: no C compiler {cc!r} on PATH (set CC, or solve without compile)")
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out_dir) as tmp:
        cwd = os.getcwd()
        try:
            os.chdir(tmp)  # generate_dependencies writes into the working directory
            make_solver().generate_dependencies("nlp.c")
        finally:
            os.chdir(cwd)
        so = Path(tmp) / "nlp.so"
        proc = subprocess.run([cc, "-fPIC", "-shared", "-O1", str(Path(tmp) / "nlp.c"), "-o", str(so), "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            first = (proc.stderr.strip().splitlines() or ["(no message)"])[0]
            raise CompileError(f"compiled NLP: {cc} failed ({first})")
        os.replace(so, target)  # atomic: a concurrent solve sees either nothing or the whole file
    return target, False
