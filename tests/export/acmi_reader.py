"""A small reader of the ACMI 2.2 text the exporter writes (tests only; not a general Tacview parser)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field


@dataclass
class Acmi:
    header: list[str]
    globals: dict[str, str]
    times: list[float] = field(default_factory=list)
    #: one dict per frame: property -> raw value (the object's line at that frame)
    frames: list[dict[str, str]] = field(default_factory=list)
    object_ids: set[str] = field(default_factory=set)


_SPLIT = re.compile(r"(?<!\\),")  # commas not escaped with a backslash


def _props(text: str) -> dict[str, str]:
    out = {}
    for part in _SPLIT.split(text):
        k, _, v = part.partition("=")
        out[k] = v.replace("\\,", ",")
    return out


def read_acmi(text: str) -> Acmi:
    lines = text.split("\n")
    assert lines[-1] == "", "the file ends with a newline"
    lines = lines[:-1]
    doc = Acmi(header=lines[:2], globals={})
    for line in lines[2:]:
        if line.startswith("#"):
            doc.times.append(float(line[1:]))
            doc.frames.append({})
            continue
        oid, _, rest = line.partition(",")
        props = _props(rest)
        if oid == "0":
            assert not doc.frames, f"global property after the first frame: {line}"
            doc.globals.update(props)
            continue
        assert doc.frames, f"object line before any frame: {line}"
        assert not doc.frames[-1], "one object line per frame"
        int(oid, 16)  # object ids are hexadecimal
        doc.object_ids.add(oid)
        doc.frames[-1].update(props)
    return doc


def transform(frame: dict[str, str]) -> tuple[float, float, float, float, float, float]:
    """(dlon, dlat, alt, roll, pitch, yaw) of a frame's ``T=Lon|Lat|Alt|Roll|Pitch|Yaw``."""
    parts = frame["T"].split("|")
    assert len(parts) == 6, frame["T"]
    return tuple(float(p) for p in parts)  # type: ignore[return-value]
