"""A study result cached under the digest of the code that computed it."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import study

__all__ = ["cached_run", "source_digest"]


def source_digest() -> str:
    """SHA-256 of the package's own source and data files and of the versions of the libraries the
    results depend on: a cached study result is only ever reused for the very same code."""
    import hashlib
    from pathlib import Path

    import casadi
    import numba
    import scipy

    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml", ".csv", ".json") and p.is_file()
                    and "__pycache__" not in p.parts):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    for mod in (np, scipy, casadi, numba):
        h.update(f"{mod.__name__}={mod.__version__};".encode())
    return h.hexdigest()[:24]


def cached_run(**kw: Any) -> tuple[dict[str, Any], str | None]:
    """:func:`run`, reusing the result of an earlier run of the same code and settings.

    The result is stored in ``$ALLATTITUDE_CACHE_DIR/studies`` (default ``~/.cache/allattitude``)
    under :func:`source_digest` and the settings (``cases`` must be None, the default study);
    returns ``(result, path of the cached file it came from, or None when it ran)``.
    ``progress`` is not part of the key.
    """
    import json

    from ...optimize.compiled import cache_dir
    from ...sweep.engine import content_key, write_atomic

    if kw.get("cases") is not None:
        return study.run(**kw), None
    settings = {k: v for k, v in kw.items() if k not in ("progress", "client", "scheduler", "workers")}
    key = content_key("thesis-optimization", {"source": source_digest(), "settings": settings})
    path = cache_dir().parent / "studies" / f"thesis_optimization_{key}.json"
    if path.is_file():
        try:
            return json.loads(path.read_text(encoding="utf-8")), str(path)
        except (OSError, ValueError):
            pass  # a damaged cache file is recomputed
    result = study.run(**kw)
    from ..._jsonutil import to_jsonable

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(str(path), json.dumps(to_jsonable(result), allow_nan=False))
    return result, None


