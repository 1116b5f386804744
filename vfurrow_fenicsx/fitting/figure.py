"""The figure of a fit with a measured outline: the fitted run's sections beside the targets.

Owns ``fit_outline.png``: for each target tau with an outline, the computed section of the best
forward run (its ``outline@<tau>.csv``, mirrored about the ventral midline for a half or quarter
body) and the measured points, with each point's distance. Reads the fit's folder only (no solver).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

FIT_OUTLINE_PNG = "fit_outline.png"


def draw_outlines(outlines: dict[float, tuple[np.ndarray, str]], run_folder: Path, mirrored: bool,
                  out: Path, section_file) -> Path | None:
    """``fit_outline.png`` in ``out``: a panel per target tau of ``outlines`` (points, surface), the
    section ``section_file(tau)`` of ``run_folder``; None where no panel has its section."""
    panels = [(tau, pts, surface, run_folder / section_file(tau)) for tau, (pts, surface) in sorted(outlines.items())]
    panels = [p for p in panels if p[3].is_file()]
    if not panels:
        return None
    fig = Figure(figsize=(5.0 * len(panels), 4.6))
    FigureCanvasAgg(fig)
    for ax, (tau, pts, surface, path) in zip(np.atleast_1d(fig.subplots(1, len(panels))), panels):
        section = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        ax.plot(section[:, 0], section[:, 1], "-", color="C0", lw=1.5, label=f"fitted {surface} section")
        if mirrored:
            ax.plot(-section[:, 0], section[:, 1], "-", color="C0", lw=1.5)
        ax.plot(pts[:, 0], pts[:, 1], "o", color="C3", ms=4, label="measured outline")
        ax.set(title=f"tau {tau:g}", xlabel="x (um)", ylabel="y (um)", aspect="equal")
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    png = out / FIT_OUTLINE_PNG
    fig.savefig(png, dpi=110)
    return png
