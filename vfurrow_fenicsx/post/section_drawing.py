"""The drawn section: a run's cross-section as tissue coloured by region around the yolk.

Owns how a section is drawn wherever it is drawn (the run's ``section.png`` and the report's
figures 6 to 8): the region colours and the yolk's, the section at a written time in closed
(mirrored) order with the region of each segment (``DrawnSection``), the cells cut by the
observed section with their reference angle (``model.geometry.ventral_angle``) and their cell
fields, the filled drawing and the legend of regions. The sections are ``model.sections``'
material sections of a ``results.Solution``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..model.geometry import ventral_angle
from ..model.sections import NOT_TRUNK, Section, closed_order
from ..results import MissingData, Solution

REGIONS = {1: ("mesoderm", "#e6550d"), 2: ("ectoderm", "#9ecae1"), 3: ("anterior cap", "#d9d9d9"),
           4: ("posterior cap", "#bdbdbd")}
YOLK = "0.55"


def last_written(sol: Solution) -> int:
    """The index of the last written time of the solution."""
    return len(sol.times()) - 1


def _mirror(scene: dict) -> bool:
    return scene["geometry"]["symmetry"] != "full"


def ordered_section(section: Section, mirror: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions (current, reference) and circumferential index in closed order, mirrored at x = 0."""
    closed = closed_order(section, mirror)
    return closed.x, closed.X, closed.circ


def cell_corners(sol: Solution, dimension: int) -> np.ndarray:
    """The vertex nodes of every cell (the first 4 or 8 nodes, in dolfinx's and VTK's order alike)."""
    return sol.cells[:, : 4 if dimension == 2 else 8]


def cut_cells(sol: Solution, scene: dict) -> tuple[np.ndarray, np.ndarray]:
    """Cells cut by the observed section (2D: every cell) and their reference centroid angle (deg)."""
    dim = int(scene["geometry"]["dimension"])
    corners = cell_corners(sol, dim)
    cells = np.arange(len(corners))
    if dim == 3:
        if sol.structure is not None:
            cells = cells[np.all(sol.structure[corners, 1] != NOT_TRUNK, axis=1)]
        z = sol.X[corners[cells], 2]
        zs = float(scene["output"]["cross_section_z"]) - float(scene["geometry"]["length"]) / 2
        if scene["geometry"]["symmetry"] == "quarter" and zs < 0:
            zs = -zs
        lo, hi = z.min(axis=1), z.max(axis=1)
        cut = (lo <= zs) & (zs < hi)
        if not cut.any():
            cut = (lo <= zs) & (zs <= hi)
        cells = cells[cut]
    if not len(cells):
        raise MissingData("no cells at the section")
    centroids = sol.X[corners[cells]].mean(axis=1)
    return cells, np.degrees(ventral_angle(centroids[:, 0], centroids[:, 1]))


def cell_field(sol: Solution, name: str, i: int) -> np.ndarray:
    """The cell field ``name`` at written time i (its last one if it has fewer); MissingData if absent."""
    if name not in sol.fields:
        raise MissingData(f"no {name} in solution.xdmf")
    values = sol.values(name, min(i, len(sol.fields[name]) - 1))
    if values.ndim != 1 or len(values) != len(sol.cells):
        raise MissingData(f"{name} is not a cell field")
    return values


@dataclass
class DrawnSection:
    """A section at one written time: apical, basal (closed order), region per segment."""

    apical: np.ndarray
    basal: np.ndarray
    regions: np.ndarray
    reference: np.ndarray  # apical at tau = 0 (the membrane trace)
    circ: np.ndarray
    tau: float


def drawn_section(sol: Solution, scene: dict, i: int | None = None) -> DrawnSection:
    """The section of a run's solution at written time i (None: the last), its segments by region
    when the solution has the region field (else region 0)."""
    i = last_written(sol) if i is None else i
    mirror = _mirror(scene)
    apical, ref, circ = ordered_section(sol.section(scene, "apical", i), mirror)
    basal, _, _ = ordered_section(sol.section(scene, "basal", i), mirror)
    try:
        cells, angles = cut_cells(sol, scene)
        region = cell_field(sol, "region", i)[cells]
        regions = segment_regions(ref, angles, region, mirror)
    except MissingData:
        regions = np.zeros(len(apical), dtype=int)
    return DrawnSection(apical[:, :2], basal[:, :2], regions, ref[:, :2], circ, sol.times()[i])


def segment_regions(ref: np.ndarray, angles: np.ndarray, region: np.ndarray, mirror: bool) -> np.ndarray:
    """The region of each section segment (point k to k + 1): that of the cut cell nearest in angle."""
    mid = 0.5 * (ref + np.roll(ref, -1, axis=0))
    mid = np.degrees(ventral_angle(mid[:, 0], mid[:, 1]))
    if mirror:  # the mirror image of a half body's segment lies in the same cell
        mid = np.abs(mid)
    k = np.argsort(angles)
    a = angles[k]
    pos = np.clip(np.searchsorted(a, mid), 1, max(len(k) - 1, 1))
    nearer = np.where(np.abs(a[pos - 1] - mid) <= np.abs(a[np.minimum(pos, len(k) - 1)] - mid), pos - 1,
                      np.minimum(pos, len(k) - 1))
    return region[k][nearer].astype(int)


def draw_section(ax, d: DrawnSection, membrane: bool, colour: str | None = None, fill: bool = True, lw: float = 0.8,
                  label: str | None = None) -> list:
    """Tissue quads by region and the yolk (fill), apical and basal lines; returns the line handles."""
    a, b = d.apical, d.basal
    if fill:
        ax.fill(b[:, 0], b[:, 1], color=YOLK, alpha=0.55, lw=0, zorder=1)
        quads = np.stack([a, np.roll(a, -1, axis=0), np.roll(b, -1, axis=0), b], axis=1)
        colours = [REGIONS.get(int(r), ("", "#cccccc"))[1] for r in d.regions]
        ax.add_collection(PolyCollection(quads, facecolors=colours, edgecolors=colours, linewidths=0.3, zorder=2))
    c = colour or "k"
    closed_a, closed_b = np.vstack([a, a[:1]]), np.vstack([b, b[:1]])
    lines = ax.plot(closed_a[:, 0], closed_a[:, 1], "-", color=c, lw=lw, zorder=3, label=label)
    ax.plot(closed_b[:, 0], closed_b[:, 1], "-", color=c, lw=lw, zorder=3)
    if membrane:
        r = np.vstack([d.reference, d.reference[:1]])
        ax.plot(r[:, 0], r[:, 1], "--", color="0.25", lw=0.9, zorder=4)
    return lines


def closure_points(d: DrawnSection) -> np.ndarray:
    """Apical flank points of the ventral half on the mirror plane (x = 0), the midline node left out."""
    on = (np.abs(d.apical[:, 0]) < 1e-6) & (d.circ != 0) & (d.reference[:, 1] < 0)
    return d.apical[on]



def region_legend(fig, regions: set[int], membrane: bool, closed: bool) -> None:
    """The figure's legend below the panels: the regions drawn, the yolk, and the membrane and closure marks."""
    handles = [Patch(color=REGIONS[r][1], label=REGIONS[r][0]) for r in sorted(regions) if r in REGIONS]
    handles.append(Patch(color=YOLK, alpha=0.55, label="yolk"))
    if membrane:
        handles.append(Line2D([], [], ls="--", color="0.25", label="membrane (apical surface at tau = 0)"))
    if closed:
        handles.append(Line2D([], [], ls="", marker="o", color="C3", label="flanks on the mirror plane (closed)"))
    width = fig.get_size_inches()[0]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), max(2, int(width / 2.6))),
               fontsize="small", frameon=False)


def axes_grid(n: int, aspect: float = 1.0, size: float = 3.0, cols: int | None = None):
    """n panels of width ``size`` (inches) and height ``aspect * size`` plus their two-line titles."""
    cols = cols or min(n, 5 if n > 8 else 4)
    rows = math.ceil(n / cols)
    size = max(size, 6.5 / cols)  # room for the title and the legend
    fig = Figure(figsize=(size * cols + 0.4, (aspect * size + 0.9) * rows + 1.0), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=True).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    for k, ax in enumerate(axes[:n]):  # shared axes: tick labels on the outer panels only
        bottom = k + cols >= n
        ax.tick_params(labelbottom=bottom, labelleft=k % cols == 0, labelsize="x-small")
        if bottom:
            ax.set_xlabel("x (um)", fontsize="small")
        if k % cols == 0:
            ax.set_ylabel("y (um), ventral at -y", fontsize="small")
    return fig, axes[:n]
