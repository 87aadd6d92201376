"""Figures of the thesis-optimization study: each case's shooting optima beside collocation (files only)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .flight_figures import _plt

__all__ = ["draw_thesis_optimization", "plot_gaps"]

_COLOURS = {"solved": "#2a7", "re-simulation mismatch": "#e90", "not set up": "#bbb"}


def plot_gaps(result: dict[str, Any], path: str | Path) -> Path:
    """One panel per case: each formulation's shooting t_f against the best collocation optimum
    (bar: the gap in %, solved runs; a grey or red mark with the status for the others)."""
    plt = _plt()
    cases = [c["case"] for c in result["setup"]["cases"]]
    forms = result["setup"]["formulations"]
    fig, axes = plt.subplots(1, len(cases), figsize=(3.6 * len(cases), 3.8), sharey=True, squeeze=False)
    for ax, case in zip(axes[0], cases):
        best = result["best_collocation_s"].get(case)
        for i, form in enumerate(forms):
            runs = [r for r in result["runs"] if r["case"] == case and r["formulation"] == form
                    and r["method"] == "shooting" and r["guess"] != "default"]
            if not runs:
                continue
            r = runs[0]
            gap = r.get("gap_to_best_collocation_pct")
            if r["status"] == "solved" and gap is not None:
                ax.barh(i, gap, color=_COLOURS["solved"])
                ax.text(max(gap, 0.0), i, f" {gap:+.2f} %", va="center", fontsize=7)
            else:
                ax.barh(i, 0.0)
                ax.text(0.0, i, f" {r['status']}", va="center", fontsize=7,
                        color="#888" if r["status"] == "not set up" else "#b00")
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_title(f"{case}\nbest collocation {best:.2f} s" if best else case, fontsize=9)
        ax.set_xlabel("shooting t_f above it (%)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_xlim(left=min(-0.5, ax.get_xlim()[0]), right=max(3.0, ax.get_xlim()[1] * 1.6))
    axes[0][0].set_yticks(range(len(forms)))
    axes[0][0].set_yticklabels(forms, fontsize=8)
    axes[0][0].invert_yaxis()
    fig.suptitle("Thesis parameter optimization (shooting, SLSQP) from the collocation optimum", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_thesis_optimization(result: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Every figure of the study into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [plot_gaps(result, out / "thesis_optimization_gaps.png")]
