"""The structure of ``shin2006.json``, checked."""

from __future__ import annotations

import math
from typing import Any

from ...errors import AllAttitudeError
from .config import STUDY_INTEGRATORS, STUDY_METHODS

__all__ = ["validate_result"]


def validate_result(res: dict[str, Any]) -> None:
    """Check the structure of a study result (required keys, types, finite numbers, claims).

    Raises
    ------
    AllAttitudeError
        Naming the first offending key.
    """

    def bad(msg: str) -> None:
        raise AllAttitudeError(f"shin2006.json: {msg}")

    def num(v: Any, where: str, *, allow_none: bool = False) -> None:
        if v is None and allow_none:
            return
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            bad(f"{where}: expected a finite number, got {v!r}")

    for key in ("study", "config", "reference", "runs", "table1", "switchover", "claims", "files", "notes"):
        if key not in res:
            bad(f"missing key {key!r}")
    if not isinstance(res["runs"], list) or not res["runs"]:
        bad("runs: expected a non-empty list")
    req = ("method", "integrator", "step_s", "options", "status", "max_error_rad", "final_error_rad", "norm_error_max",
           "failures", "ns_per_step", "relative_cost", "position_error_m")
    for i, r in enumerate(res["runs"]):
        w = f"runs[{i}] ({r.get('id')})"
        for k in req:
            if k not in r:
                bad(f"{w}: missing key {k!r}")
        if not isinstance(r["method"], str) or not isinstance(r["integrator"], str) or not isinstance(r["options"], dict):
            bad(f"{w}: method/integrator must be str and options a dict")
        num(r["step_s"], f"{w}.step_s")
        if r["status"] not in ("ok", "stopped", "refused", "error"):
            bad(f"{w}.status: unexpected {r['status']!r}")
        if not isinstance(r["failures"], list):
            bad(f"{w}.failures: expected a list")
        for j, f in enumerate(r["failures"]):
            if not isinstance(f, dict) or "time_s" not in f or "reason" not in f:
                bad(f"{w}.failures[{j}]: expected {{time_s, reason}}")
            num(f["time_s"], f"{w}.failures[{j}].time_s")
        if r["status"] in ("ok", "stopped"):
            for blk in ("max_error_rad", "final_error_rad"):
                d = r[blk]
                if not isinstance(d, dict):
                    bad(f"{w}.{blk}: expected a dict")
                for k in ("attitude", "pitch", "yaw", "roll"):
                    num(d.get(k), f"{w}.{blk}.{k}")
            num(r["ns_per_step"], f"{w}.ns_per_step")
            num(r["relative_cost"], f"{w}.relative_cost")
            if r["ns_per_step"] <= 0 or r["relative_cost"] <= 0:
                bad(f"{w}: ns_per_step and relative_cost must be > 0")
            pe = r["position_error_m"]
            if pe is not None:
                num(pe.get("max"), f"{w}.position_error_m.max")
            ne = r["norm_error_max"]
            if not isinstance(ne, dict):
                bad(f"{w}.norm_error_max: expected a dict")
            for k, v in ne.items():
                num(v, f"{w}.norm_error_max.{k}", allow_none=True)
            if r["method"] == "quaternion" and ne.get("quaternion_norm") is None:
                bad(f"{w}.norm_error_max.quaternion_norm missing for a quaternion run")
    t1 = res["table1"]
    for integ in STUDY_INTEGRATORS:
        for m in STUDY_METHODS:
            num(t1["ours"][integ][m], f"table1.ours.{integ}.{m}")
            num(t1["study"][integ][m], f"table1.study.{integ}.{m}")
    if not isinstance(res["claims"], list) or not res["claims"]:
        bad("claims: expected a non-empty list")
    for i, c in enumerate(res["claims"]):
        for k in ("id", "claim", "criterion", "reproduced", "evidence", "evidence_data"):
            if k not in c:
                bad(f"claims[{i}]: missing key {k!r}")
        if not isinstance(c["reproduced"], bool):
            bad(f"claims[{i}].reproduced: expected true/false, got {c['reproduced']!r}")
        if not isinstance(c["evidence"], str) or not c["evidence"]:
            bad(f"claims[{i}].evidence: expected a non-empty string")
    for i, s in enumerate(res["switchover"]):
        num(s.get("threshold_deg"), f"switchover[{i}].threshold_deg")
        num(s.get("max_attitude_error_rad"), f"switchover[{i}].max_attitude_error_rad", allow_none=s.get("status") not in ("ok",))
