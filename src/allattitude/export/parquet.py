"""Parquet export (pyarrow): the CSV's columns as float64, each with its unit in the schema.

Column names carry their unit as a suffix (the package's naming rule, ``t_s``, ``speed_mps``);
each field's metadata also holds it under ``unit`` (``"1"`` for a dimensionless column), and the
schema metadata holds ``allattitude.units`` (JSON, column -> unit) and ``allattitude.summary``
(JSON: :meth:`FlightTrajectory.summary`, i.e. formulation, status, reason, final state, events,
settings).  Read it with ``pyarrow.parquet.read_table(path)`` or ``pandas.read_parquet(path)``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .geo import check_samples

__all__ = ["write_parquet", "unit_of", "UNIT_SUFFIXES"]

#: Name suffix -> unit (SI; ``deg`` and ``dps`` only where a name says so).
UNIT_SUFFIXES = {"_s": "s", "_m": "m", "_mps": "m/s", "_rad": "rad", "_rps": "rad/s", "_kg": "kg", "_n": "N",
                 "_pa": "Pa", "_kgps": "kg/s", "_deg": "deg", "_dps": "deg/s"}


def unit_of(name: str) -> str:
    """The unit of column ``name`` from its suffix (:data:`UNIT_SUFFIXES`); ``"1"`` (dimensionless) without one."""
    for suffix in sorted(UNIT_SUFFIXES, key=len, reverse=True):
        if name.endswith(suffix):
            return UNIT_SUFFIXES[suffix]
    return "1"


def write_parquet(trajectory: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``trajectory``'s columns (those of ``trajectory.csv``) to a Parquet file; return the path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from .._jsonutil import to_jsonable

    check_samples(trajectory)
    cols = trajectory.columns()
    units = {k: unit_of(k) for k in cols}
    fields = [pa.field(k, pa.float64(), metadata={"unit": units[k]}) for k in cols]
    meta = {"allattitude.units": json.dumps(units),
            "allattitude.summary": json.dumps(to_jsonable(trajectory.summary()), ensure_ascii=False)}
    table = pa.Table.from_arrays([pa.array(v, type=pa.float64()) for v in cols.values()],
                                 schema=pa.schema(fields, metadata=meta))
    p = Path(path)
    pq.write_table(table, p)
    return p
