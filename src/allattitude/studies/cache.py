"""Where study and report results are cached, and the digest of the code that computed them."""

from __future__ import annotations

import functools
from pathlib import Path

__all__ = ["result_cache_dir", "source_digest"]


def result_cache_dir() -> Path:
    """``$ALLATTITUDE_CACHE_DIR`` (default ``~/.cache/allattitude``): the root of the caches."""
    from ..optimize.compiled import cache_dir

    return cache_dir().parent


@functools.lru_cache(maxsize=1)
def source_digest() -> str:
    """SHA-256 of the package's own source and data files and of the versions of the libraries the
    results depend on: a cached result is only ever reused for the very same code.

    Computed once per process (the files of a running process do not change under it)."""
    import hashlib

    import casadi
    import numba
    import numpy as np
    import scipy

    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml", ".csv", ".json") and p.is_file()
                    and "__pycache__" not in p.parts):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    for mod in (np, scipy, casadi, numba):
        h.update(f"{mod.__name__}={mod.__version__};".encode())
    return h.hexdigest()[:24]
