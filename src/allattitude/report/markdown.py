"""Markdown files of the studies shown as HTML in the report (tables as ``<table>``, not ``<pre>``)."""

from __future__ import annotations

import re

__all__ = ["markdown_html"]

_HEADING = re.compile(r"<(/?)h([1-6])>")


def markdown_html(text: str, *, heading_offset: int = 2) -> str:
    """Render Markdown (CommonMark plus pipe tables) to an HTML fragment.

    Raw HTML in the source is escaped, not passed through.

    Parameters
    ----------
    text : str
        Markdown source.
    heading_offset : int
        Added to every heading level (capped at 6), so a file's ``#`` title sits under the
        report's own section heading.

    Returns
    -------
    str
        The HTML fragment.

    Raises
    ------
    InputError
        If ``text`` is not a string or ``heading_offset`` is negative.
    """
    from markdown_it import MarkdownIt

    from ..errors import InputError

    if not isinstance(text, str):
        raise InputError(f"markdown_html: text must be a str, got {type(text).__name__}")
    if not isinstance(heading_offset, int) or heading_offset < 0:
        raise InputError(f"markdown_html: heading_offset must be a non-negative int, got {heading_offset!r}")
    out = MarkdownIt("commonmark", {"html": False}).enable("table").render(text)
    return _HEADING.sub(lambda m: f"<{m.group(1)}h{min(6, int(m.group(2)) + heading_offset)}>", out)
