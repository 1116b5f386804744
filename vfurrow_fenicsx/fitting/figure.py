"""The figure of a fit with a measured outline: the fitted run's sections beside the targets.

Owns ``fit_outline.png``: a panel per target tau with outlines, in it for each measured outline the
computed section of the best forward run (its section file, ``outline@<tau>.csv`` for an apical
one, mirrored about the ventral midline for a half or quarter body) and the measured points.
Reads the fit's folder only (no solver).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

FIT_OUTLINE_PNG = "fit_outline.png"


def draw_outlines(outlines: dict, run_folder: Path, mirrored: bool, out: Path, section_file) -> Path | None:
    """``fit_outline.png`` in ``out``: a panel per target tau of ``outlines`` (tau -> the measured
    outlines: ``points``, ``surface``, ``z``), each beside its section ``section_file(tau, outline)`` of
    ``run_folder``; None where no panel has a section."""
    panels = []
    for tau, measured in sorted(outlines.items()):
        drawn = [(m, run_folder / section_file(tau, m)) for m in measured]
        drawn = [(m, path) for m, path in drawn if path.is_file()]
        if drawn:
            panels.append((tau, drawn))
    if not panels:
        return None
    fig = Figure(figsize=(5.0 * len(panels), 4.6))
    FigureCanvasAgg(fig)
    for ax, (tau, drawn) in zip(np.atleast_1d(fig.subplots(1, len(panels))), panels):
        for j, (m, path) in enumerate(drawn):
            where = f"{m.surface}" + ("" if m.z is None else f" at z {m.z:g} um")
            section = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
            ax.plot(section[:, 0], section[:, 1], "-", color=f"C{2 * j}", lw=1.5, label=f"fitted {where} section")
            if mirrored:
                ax.plot(-section[:, 0], section[:, 1], "-", color=f"C{2 * j}", lw=1.5)
            ax.plot(m.points[:, 0], m.points[:, 1], "o", color=f"C{2 * j + 1}", ms=4, label=f"measured {where}")
        ax.set(title=f"tau {tau:g}", xlabel="x (um)", ylabel="y (um)", aspect="equal")
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    png = out / FIT_OUTLINE_PNG
    fig.savefig(png, dpi=110)
    return png
