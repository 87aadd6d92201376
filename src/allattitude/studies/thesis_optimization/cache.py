"""A study result cached under the digest of the code that computed it."""

from __future__ import annotations

from typing import Any

from ..cache import result_cache_dir, source_digest
from . import study

__all__ = ["cached_run", "source_digest"]


def cached_run(**kw: Any) -> tuple[dict[str, Any], str | None]:
    """:func:`run`, reusing the result of an earlier run of the same code and settings.

    The result is stored in ``$ALLATTITUDE_CACHE_DIR/studies`` (default ``~/.cache/allattitude``)
    under :func:`source_digest` and the settings (``cases`` must be None, the default study);
    returns ``(result, path of the cached file it came from, or None when it ran)``.
    ``progress`` is not part of the key.
    """
    import json

    from ...sweep.engine import content_key, write_atomic

    if kw.get("cases") is not None:
        return study.run(**kw), None
    settings = {k: v for k, v in kw.items() if k not in ("progress", "client", "scheduler", "workers")}
    key = content_key("thesis-optimization", {"source": source_digest(), "settings": settings})
    path = result_cache_dir() / "studies" / f"thesis_optimization_{key}.json"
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


