"""Figures of the thesis-optimization study: each case's shooting optima beside collocation (files only)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .flight_figures import _plt

__all__ = ["draw_thesis_optimization", "plot_gaps"]

_COLOURS = {"solved": "#2a7", "re-simulation mismatch": "#e90", "not set up": "#bbb"}


def plot_gaps(result: dict[str, Any], path: str | Path) -> Path:
    """One panel per case: each formulation's shooting t_f against the best collocation optimum,
    from both guesses (bar: the gap in %, solved runs; the status, in grey or red, for the others)."""
    plt = _plt()
    cases = [c["case"] for c in result["setup"]["cases"]]
    forms = result["setup"]["formulations"]
    fig, axes = plt.subplots(1, len(cases), figsize=(3.6 * len(cases), 3.8), sharey=True, squeeze=False)
    for ax, case in zip(axes[0], cases):
        best = result["best_collocation_s"].get(case)
        for i, form in enumerate(forms):
            for guess, dy, colour in (("collocation optimum", -0.2, "#2a7"), ("neighbouring optimum", 0.2, "#58c")):
                runs = [r for r in result["runs"] if r["case"] == case and r["formulation"] == form
                        and r["method"] == "shooting" and r["guess"] == guess]
                if not runs:
                    continue
                r = runs[0]
                gap = r.get("gap_to_best_collocation_pct")
                if r["status"] == "solved" and gap is not None:
                    ax.barh(i + dy, gap, height=0.38, color=colour)
                    ax.text(max(gap, 0.0), i + dy, f" {gap:+.2f} %", va="center", fontsize=6)
                else:
                    ax.text(0.0, i + dy, f" {r['status']}", va="center", fontsize=6,
                            color="#888" if r["status"] == "not set up" else "#b00")
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_title(f"{case}\nbest collocation {best:.2f} s" if best else case, fontsize=9)
        ax.set_xlabel("shooting t_f above it (%)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_xlim(left=min(-0.5, ax.get_xlim()[0]), right=max(3.0, ax.get_xlim()[1] * 1.6))
    axes[0][0].set_yticks(range(len(forms)))
    axes[0][0].set_yticklabels(forms, fontsize=8)
    axes[0][0].invert_yaxis()
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(color="#2a7", label="from the case's collocation optimum"),
                        Patch(color="#58c", label="from a neighbouring problem's optimum")],
               loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("The thesis's parameter optimization (shooting, SLSQP): t_f of each solved run", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_thesis_optimization(result: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Every figure of the study into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [plot_gaps(result, out / "thesis_optimization_gaps.png")]
