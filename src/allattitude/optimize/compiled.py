"""The NLP's functions (and the shooting map) compiled to machine code, cached on disk.

CasADi evaluates an NLP's constraint Jacobian and Lagrangian Hessian with its virtual machine;
generated C code compiled by the system C compiler runs them several times faster (measured on
min-time-climb, 18 intervals: Hessian 80 -> 11 ms, Jacobian 62 -> 11 ms over a solve).  Compiling
takes seconds, so the shared object is cached: the key is a hash of the serialized NLP graph
(every constant in it: tables, mesh, scales, initial conditions built into the graph) and of the
CasADi version, so a cached object is only ever used for the very same NLP.

The shooting map's values-and-Jacobian function compiles the same way
(:func:`compiled_function`; measured on the vertical roll, 17 nodal points, 400 RK4 steps:
quaternion 173 -> 21 ms per evaluation after 7 s of compiling, two_system 244 -> 43 ms after 37 s).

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

from ..errors import CompileError

__all__ = ["cache_dir", "compiled_nlp_path", "compiled_function", "compiled_with_derivatives", "compiler", "CompileError"]


def cache_dir() -> Path:
    root = os.environ.get("ALLATTITUDE_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "allattitude"
    return base / "nlp"


def compiled_nlp_path(nlp: dict[str, Any], make_solver: Any) -> tuple[Path, bool]:
    """Path of the shared object of the NLP's functions (of ``x`` and, when given, the parameters
    ``p``), compiling it if it is not cached.

    ``make_solver()`` returns the (virtual-machine) ``nlpsol`` whose functions are generated; it
    is only called on a cache miss.  Returns ``(path, was_cached)``.  Raises
    :class:`CompileError` with the compiler's message.
    """
    import casadi as ca

    # an NLP with parameters (``nlp["p"]``, e.g. guidance's measured state) keys on them as inputs too
    inputs = [nlp["x"]] + ([nlp["p"]] if "p" in nlp else [])
    graph = ca.Function("nlp_key", inputs, [nlp["f"], nlp["g"]]).serialize()
    version = ca.__version__  # type: ignore[attr-defined]  # set by casadi's SWIG module at import; not in its hints
    key = hashlib.sha256((version + "\0" + graph).encode()).hexdigest()[:24]
    out_dir = cache_dir()
    target = out_dir / f"nlp_{key}.so"
    if target.exists():
        return target, True
    _build(target, lambda: make_solver().generate_dependencies("nlp.c"), "compiled NLP")
    return target, False


def compiler() -> str:
    """The C compiler used: ``$CC``, else ``gcc``."""
    return os.environ.get("CC", "gcc")


def _build(target: Path, generate: Any, what: str) -> None:
    """Run ``generate()`` (it writes ``nlp.c`` into the working directory), compile it, and move the
    shared object to ``target``."""
    cc = compiler()
    if shutil.which(cc) is None:
        raise CompileError(f"{what}: no C compiler {cc!r} on PATH (set CC, or solve without compile)")
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        cwd = os.getcwd()
        try:
            os.chdir(tmp)  # CasADi's generators write into the working directory
            generate()
        finally:
            os.chdir(cwd)
        so = Path(tmp) / "nlp.so"
        proc = subprocess.run([cc, "-fPIC", "-shared", "-O1", str(Path(tmp) / "nlp.c"), "-o", str(so), "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            first = (proc.stderr.strip().splitlines() or ["(no message)"])[0]
            raise CompileError(f"{what}: {cc} failed ({first})")
        os.replace(so, target)  # atomic: a concurrent solve sees either nothing or the whole file


def compiled_function(fn: Any) -> tuple[Any, Path, bool]:
    """``fn`` (a ``casadi.Function``) as compiled C, cached like the NLPs (key: its serialized graph
    and the CasADi version).  Returns ``(function, shared object, was_cached)``; the compiled
    function computes the same numbers (tested to 0 difference on the shooting map)."""
    import casadi as ca

    version = ca.__version__  # type: ignore[attr-defined]  # set by casadi's SWIG module at import; not in its hints
    key = hashlib.sha256((version + "\0" + fn.serialize()).encode()).hexdigest()[:24]
    target = cache_dir() / f"fn_{key}.so"
    cached = target.exists()
    if not cached:
        _build(target, lambda: fn.generate("nlp.c"), f"compiled function {fn.name()!r}")
    return ca.external(fn.name(), str(target)), target, cached


def compiled_with_derivatives(fn: Any, n_reverse: tuple[int, ...],
                              second_order: bool = False) -> tuple[Any, Path, bool]:
    """``fn`` compiled with its reverse derivatives for ``n_reverse`` adjoint directions, in one
    cached shared object (key: every serialized graph and the CasADi version).

    The returned ``casadi.external`` carries them: a graph that calls it (e.g. a ``mapaccum`` of a
    shooting step) differentiates by calling the compiled ``adj<n>_<name>`` functions, the same
    numbers as the virtual machine's.  ``n_reverse`` must include 1 (CasADi needs it to know the
    function is differentiable); another count that a Jacobian asks for falls back to repeated
    single directions (slower, the same numbers).  ``second_order``: also the forward derivative
    and the forward-over-reverse one (``fwd1_adj1_<name>``), so that a graph calling it has an
    exact Hessian by AD (multiple shooting's Lagrangian Hessian; measured on the zoom climb, 8
    segments: 0.87 s against 2.0 s on the virtual machine, the same to 2e-16).
    Returns ``(function, shared object, was_cached)``.
    """
    import casadi as ca

    fns = [fn] + [fn.reverse(int(n)) for n in sorted(set(n_reverse))]
    if second_order:
        fns += [fn.forward(1), fn.reverse(1).forward(1)]
    version = ca.__version__  # type: ignore[attr-defined]  # set by casadi's SWIG module at import; not in its hints
    text = "\0".join([version] + [f.serialize() for f in fns])
    key = hashlib.sha256(text.encode()).hexdigest()[:24]
    target = cache_dir() / f"fn_{key}.so"
    cached = target.exists()
    if not cached:
        def generate() -> None:
            cg = ca.CodeGenerator("nlp.c")
            for f in fns:
                cg.add(f)
            cg.generate()

        _build(target, generate, f"compiled function {fn.name()!r}")
    return ca.external(fn.name(), str(target)), target, cached
