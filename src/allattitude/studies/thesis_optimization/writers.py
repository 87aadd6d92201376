"""The study's files: the JSON and the Markdown tables (the figure is drawn in ``report/``)."""

from __future__ import annotations

from typing import Any

__all__ = ["markdown", "write"]


def write(result: dict[str, Any], out_dir: Any) -> dict[str, Any]:
    """``thesis_optimization.json`` and ``thesis_optimization.md`` (the runs and claims as tables)."""
    import json
    from pathlib import Path

    from ..._jsonutil import to_jsonable

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "thesis_optimization.json").write_text(json.dumps(to_jsonable(result), indent=1, allow_nan=False),
                                                  encoding="utf-8")
    (out / "thesis_optimization.md").write_text(markdown(result), encoding="utf-8")
    return {"json": out / "thesis_optimization.json", "md": out / "thesis_optimization.md"}


def markdown(result: dict[str, Any]) -> str:
    """The claims and the runs as Markdown tables."""
    lines = ["| claim | reproduced | claim text |", "|---|---|---|"]
    for c in result["claims"]:
        lines.append(f"| ({c['id']}) | {c['reproduced']} | {c['claim']} |")
    lines += ["", ("| case | class | method | formulation | guess | status | t_f (s) | gap (%) | iterations | "
                   "evaluations | wall (s) | max penalty |"), "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["runs"]:
        def f(v: Any, fmt: str) -> str:
            return "" if v is None else format(v, fmt)
        lines.append(f"| {r['case']} | {r['trajectory_class']} | {r['method']} | {r['formulation']} | {r['guess']} | "
                     f"{r['status']} | {f(r['final_time_s'], '.3f')} | {f(r['gap_to_best_collocation_pct'], '+.2f')} | "
                     f"{r['iterations']} | {f(r['function_evaluations'], 'd')} | {f(r['wall_time_s'], '.1f')} | "
                     f"{f(r['max_final_penalty'], '.1e')} |")
    return "\n".join(lines) + "\n"
