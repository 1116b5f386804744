"""Report figures of sections and fields: the paper's figures 6 to 8 and 10 and the yolk-volume stress.

Owns ``figure_sections`` (the final section of every case), ``figure_2d_3d`` (a 2D ring
against the 3D section), ``figure_yolk`` (where the material sections lie, with their yolk
areas and distances against tau drawn by ``post.plots.draw_yolk_sections``) and
``figure_stress`` (the circumferential stress of the cases that differ only in
``yolk.volume_fraction``). Sections are ``model.sections``' material sections of the
``results`` solution.
"""

from __future__ import annotations

import logging
import math
import textwrap

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ...model.geometry import ventral_angle
from ...model.sections import SectionError, enclosed_area, material_section
from ...results import MissingData, Solution, yolk_sections
from ...runs.statuses import COMPLETED
from ..plots import TAU_LABEL, draw_yolk_sections
from ..section_drawing import (
    YOLK,
    DrawnSection,
    axes_grid,
    cell_corners,
    cell_field,
    closure_points,
    cut_cells,
    draw_section,
    drawn_section,
    last_written,
    region_legend,
)
from .cases import Case, CaseSet
from .drawing import MAX_PANELS, alpha_text

logger = logging.getLogger(__name__)



def figure_sections(study: CaseSet) -> tuple[Figure, str]:
    """Paper figures 6 and 7: the final section of every case, one panel each."""
    drawn: list[tuple[Case, DrawnSection]] = []
    for case in study.cases:
        try:
            drawn.append((case, drawn_section(case.solution(), case.scene)))
        except MissingData as why:
            logger.info("sections: case %s left out: %s", case.id, why)
    if not drawn:
        raise MissingData("no case has a solution with its section")
    if len(drawn) > MAX_PANELS:
        logger.info("sections: the first %d of %d cases drawn", MAX_PANELS, len(drawn))
        drawn = drawn[:MAX_PANELS]
    pts = np.vstack([np.vstack([d.apical, d.basal, d.reference]) for _, d in drawn])
    lo, hi = pts.min(axis=0) - 5, pts.max(axis=0) + 5
    fig, axes = axes_grid(len(drawn), aspect=float(np.clip((hi[1] - lo[1]) / (hi[0] - lo[0]), 0.4, 1.6)))
    membranes = any(bool(c.scene.get("vitelline", {}).get("enabled")) for c, _ in drawn)
    any_closed = False
    for ax, (case, d) in zip(axes, drawn):
        membrane = bool(case.scene.get("vitelline", {}).get("enabled"))
        draw_section(ax, d, membrane)
        closed = case.closed
        marks = closure_points(d)
        if len(marks):
            ax.plot(marks[:, 0], marks[:, 1], "o", color="C3", ms=3.5, zorder=5)
            any_closed = True
        state = f"closed at tau = {case.closure_tau:.3g}" if closed and math.isfinite(case.closure_tau) else (
            "closed" if closed else "open")
        # three short lines: one line of h, g and the state ran into the next panel's title
        ax.set_title(f"{textwrap.fill(study.label(case), 44)}\n{_hg_text(case)}\n{state}", fontsize="small",
                     color="C3" if closed else "k", fontweight="bold" if closed else "normal")
        if case.status != COMPLETED:  # "closed, then stopped: <limit>" for a run that closed, then stopped
            ax.text(0.02, 0.02, textwrap.fill(f"{case.status_text} at tau = {d.tau:.3g}", 48), transform=ax.transAxes,
                    fontsize="x-small", color="C3")
        for spine in ax.spines.values():
            spine.set_color("C3" if closed else "0.6")
            spine.set_linewidth(1.6 if closed else 0.8)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
    regions = {int(r) for _, d in drawn for r in np.unique(d.regions)}
    region_legend(fig, regions, membranes, any_closed)
    taus = sorted({round(d.tau, 6) for _, d in drawn})
    when = f"tau = {taus[0]:g}" if len(taus) == 1 else "the last written time of each case"
    fig.suptitle(f"{study.title}: final cross-sections\n({_where(drawn[0][0])}, {when})")
    caption = (f"The apical and basal material lines at the observed section ({_where(drawn[0][0])}) at {when}, "
               "a half body mirrored at x = 0; mesoderm orange, ectoderm blue, yolk grey, the membrane trace dashed. "
               "Closed furrows have a red frame and red dots where the flanks lie on the mirror plane "
               "(paper figures 6 and 7).")
    return fig, caption


def _where(case: Case) -> str:
    if case.dimension == 2:
        return "2D ring"
    return f"{float(case.scene['output']['cross_section_z']):g} um from the posterior pole"


def _hg_text(case: Case) -> str:
    h, g = case.final("h"), case.final("g")
    return f"h = {h:.3g} um, g = {g:.3g} um" if math.isfinite(h) and math.isfinite(g) else "h, g: n/a"


def figure_2d_3d(study: CaseSet) -> tuple[Figure, str]:
    """Paper figure 8: a 2D ring and the 3D section at the same alpha on one axes."""
    by_alpha: dict[float, dict[int, Case]] = {}
    for case in study.cases:
        if case.dimension in (2, 3) and not math.isnan(case.alpha):
            try:
                case.solution()
            except MissingData:
                continue
            by_alpha.setdefault(case.alpha, {}).setdefault(case.dimension, case)
    both = [a for a, d in by_alpha.items() if len(d) == 2]
    if not both:
        raise MissingData("no 2D and 3D case with the same alpha")
    alpha = min(both, key=lambda a: (abs(a - 4.0) if math.isfinite(a) else math.inf))
    pair = by_alpha[alpha]
    fig = Figure(figsize=(7.5, 7.8), layout="constrained")
    ax = fig.subplots()
    handles = []
    for dim, colour, fill in ((3, "k", True), (2, "C3", False)):
        case = pair[dim]
        d = drawn_section(case.solution(), case.scene)
        what = "2D ring" if dim == 2 else f"3D section at {float(case.scene['output']['cross_section_z']):g} um"
        handles += draw_section(ax, d, membrane=False, colour=colour, fill=fill, lw=1.4 if dim == 2 else 1.0,
                                 label=f"{what} ({study.case_title(case)}), tau = {d.tau:.3g}: {_hg_text(case)}, "
                                       f"{'closed' if case.closed else 'open'}")
        if dim == 3 and case.scene.get("vitelline", {}).get("enabled"):
            r = np.vstack([d.reference, d.reference[:1]])
            handles += ax.plot(r[:, 0], r[:, 1], "--", color="0.25", lw=0.9, label="membrane (3D apical surface at tau = 0)")
    handles.append(Patch(color=YOLK, alpha=0.55, label="3D yolk"))
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um), ventral midline at -y")
    ax.grid(alpha=0.3)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), fontsize="small", ncols=1)
    fig.suptitle(f"2D model against the 3D section, alpha = {alpha_text(alpha)} (paper figure 8)")
    caption = (f"The 3D section (black, tissue coloured by region, yolk grey) and the 2D ring (red lines) at alpha = "
               f"{alpha_text(alpha)}, each at its last written time, on the same axes (paper figure 8).")
    return fig, caption


def figure_yolk(case: Case, title: str | None = None) -> tuple[Figure, str]:
    """Paper figure 10: section locations, yolk areas and section distances against tau; ``title``
    names the case (``CaseSet.case_title``), else its id."""
    obs = case.obs
    sections = yolk_sections(obs) if obs is not None else []
    if not sections:
        raise MissingData(f"case {case.id} has no yolk_area_<s> columns (2D, or no output.yolk_sections)")
    reference = {s: math.nan for s in sections}
    outline = None
    try:
        sol, scene = case.solution(), case.scene
        geo = scene["geometry"]
        half = geo["symmetry"] != "full"
        for s in sections:
            sec = material_section(sol.X, sol.X, sol.structure, "basal", float(s), float(geo["length"]) / 2, 3,
                                   int(scene["mesh"]["degree"]))
            reference[s] = enclosed_area(sec, half)
        outline = _outline(sol)
    except (MissingData, SectionError, KeyError, TypeError) as why:
        logger.info("yolk_sections: no reference areas or outline for %s: %s", case.id, why)
    fig = Figure(figsize=(13, 8.2), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=[0.8, 1])
    ax_o = fig.add_subplot(grid[0, :])
    ax_a, ax_d = fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
    L2 = float(case.scene.get("geometry", {}).get("length", 500.0)) / 2
    if outline is not None:
        z, r = outline
        ax_o.fill_between(z + L2, -r, r, color="0.9", lw=0)
        ax_o.plot(z + L2, r, "k-", lw=1)
        ax_o.plot(z + L2, -r, "k-", lw=1)
    # (b) and (c) as post.plots draws them (the areas relative to tau = 0 where known); each
    # section's line in (a) takes the colour of its area curve in (b), one curve per section
    draw_yolk_sections(ax_a, ax_d, obs, reference=reference, legend=("S{s}", "S{lo} to S{hi}"), ms=3)
    # each line spans the body, its label above the outline centred on it: labels beside full-height
    # lines were crossed by the next line (30 um on)
    radius = float(outline[1].max()) if outline is not None else 90.0
    for s, line in zip(sections, ax_a.get_lines()):
        colour = line.get_color()
        ax_o.plot([float(s)] * 2, [-radius, radius], color=colour, lw=2)
        ax_o.text(float(s), 1.05 * radius, f"S{s}", color=colour, fontsize="small", ha="center", va="bottom")
    ax_o.set_ylim(-1.08 * radius, 1.3 * radius)
    ax_o.set_aspect("equal")
    ax_o.set_xlabel("reference distance from the posterior pole (um)")
    ax_o.set_ylabel("radius (um)")
    ax_o.set_title("(a) material sections S<s> on the embryo (reference outline, posterior pole at 0)", fontsize="medium")
    relative = all(math.isfinite(v) for v in reference.values())
    ax_a.set_ylabel("yolk area change from tau = 0 (%)" if relative else "yolk area in the section (um^2)")
    ax_a.set_title("(b) yolk area at each section", fontsize="medium")
    ax_d.set_ylabel("axial distance between the sections (um)")
    ax_d.set_title("(c) distance between neighbouring sections (tau = 0: reference)", fontsize="medium")
    for ax in (ax_a, ax_d):
        ax.set_xlabel(TAU_LABEL)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", ncols=2)
    title = title or case.id
    fig.suptitle(f"Yolk along the body, {title} (paper figure 10)")
    caption = (f"{title}: (a) where the material sections lie; (b) the yolk area in each section "
               f"{'as the change from tau = 0' if relative else ''}; (c) the axial distances between neighbouring "
               "sections, against tau (paper figure 10).")
    return fig, caption


def _outline(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """Reference apical outline: the largest radius of the apical nodes in z bins."""
    if sol.structure is None:
        raise MissingData("no solution_structure.npy")
    apical = sol.X[sol.structure[:, 2] == 0]
    r = np.hypot(apical[:, 0], apical[:, 1])
    edges = np.linspace(apical[:, 2].min(), apical[:, 2].max(), 80)
    which = np.clip(np.digitize(apical[:, 2], edges) - 1, 0, len(edges) - 2)
    rmax = np.full(len(edges) - 1, np.nan)
    np.fmax.at(rmax, which, r)
    z = 0.5 * (edges[1:] + edges[:-1])
    good = np.isfinite(rmax)
    z, rmax = z[good], rmax[good]
    return np.r_[apical[:, 2].min(), z, apical[:, 2].max()], np.r_[0.0, rmax, 0.0]


# --------------------------------------------------------------------------- stress
def _without(scene: dict, drop: set[str], prefix: str = "") -> tuple:
    items = []
    for k, v in sorted(scene.items()):
        key = f"{prefix}{k}"
        if key in drop:
            continue
        items.append((key, _without(v, drop, key + ".") if isinstance(v, dict) else repr(v)))
    return tuple(items)


def yolk_fraction_group(study: CaseSet) -> list[Case]:
    """The largest set of cases alike but for ``yolk.volume_fraction`` (with f = 0 if there is one)."""
    groups: dict[tuple, list[Case]] = {}
    for case in study.cases:
        if case.scene and case.scene.get("yolk", {}).get("enabled"):
            key = _without(case.scene, {"yolk.volume_fraction", "name", "output.dir"})
            groups.setdefault(key, []).append(case)
    best: list[Case] = []
    for cases in groups.values():
        by_f = {}
        for c in cases:
            by_f.setdefault(float(c.scene["yolk"]["volume_fraction"]), c)
        if len(by_f) > 1 and (0.0 in by_f, len(by_f)) > (0.0 in {_f(c) for c in best}, len(best)):
            best = [by_f[f] for f in sorted(by_f)]
    return best


def _f(case: Case) -> float:
    return float(case.scene["yolk"]["volume_fraction"])


def _f_text(case: Case) -> str:
    return f"{_f(case):+g}" if _f(case) else "0"


def figure_stress(study: CaseSet) -> tuple[Figure, str]:
    """Section 3.2: circumferential stress along the section for each yolk volume fraction f."""
    group = yolk_fraction_group(study)
    if not group:
        raise MissingData("no cases that differ only in yolk.volume_fraction")
    data = []
    for case in group:
        try:
            sol = case.solution()
            cells, angles = cut_cells(sol, case.scene)
            sigma = cell_field(sol, "sigma_circumferential", last_written(sol))
        except MissingData as why:
            logger.info("stress: case %s left out: %s", case.id, why)
            continue
        data.append((case, sol, cells, angles, sigma))
    if len(data) < 2:
        raise MissingData("fewer than two yolk-fraction cases with sigma_circumferential")
    base = min(data, key=lambda d: abs(_f(d[0])))
    comparable = all(len(d[4]) == len(base[4]) and np.array_equal(d[2], base[2]) for d in data)
    fig = Figure(figsize=(12, 5.6 if comparable else 5.2), layout="constrained")
    axes = fig.subplots(1, 2 if comparable else 1, squeeze=False)[0]
    lines = []
    dim = int(base[0].scene["geometry"]["dimension"])
    for k, (case, sol, cells, _, sigma) in enumerate(data):
        # a cell field jumps by about 150 Pa between neighbouring mesoderm cells: drawn averaged to the nodes
        ang, val = section_nodal_mean(sol, dim, cells, sigma[cells])
        lines.append(axes[0].plot(ang, val, "-", color=f"C{k}", lw=1.4,
                                  label=f"f = {_f_text(case)}, tau = {sol.times()[-1]:.3g}")[0])  # f names the case
        if comparable and case is not base[0]:
            ang, diff = section_nodal_mean(base[1], dim, base[2], (sigma - base[4])[base[2]])
            axes[1].plot(ang, diff, "-", color=f"C{k}", lw=1.4, label=f"f = {_f_text(case)}")
    axes[0].axhline(0, color="0.5", lw=0.6)
    axes[0].set_ylabel("sigma_tt (Pa), cell values averaged to the section's nodes")
    axes[0].set_title(f"Along the section ({_where(base[0])}), last written time", fontsize="medium")
    if comparable:
        axes[1].axhline(0, color="0.5", lw=0.6)
        axes[1].set_ylabel(f"sigma_tt(f) - sigma_tt(f = {_f(base[0]):g}) (Pa), node-averaged")
        axes[1].set_title("Change against the reference volume", fontsize="medium")
    # one legend below both panels (a curve's colour is its f in each): inside, it covered the curves
    fig.legend(handles=lines, loc="outside lower center", ncols=min(len(lines), 3), fontsize="small", frameon=False)
    for ax in axes:
        ax.set_xlabel("reference angle from the ventral midline (deg)")
        ax.grid(alpha=0.3)
    fig.suptitle("Circumferential stress for yolk volume (1 + f) V0 (paper section 3.2)")
    text = stress_changes(data, base, comparable)
    caption = ("The circumferential Cauchy stress sigma_tt in the cells cut by the section, smoothed: the cell "
               "field (one value per element, which jumps between neighbouring elements: by about 150 Pa in the "
               "mesoderm of the reference scene) averaged to the cells' nodes, each node the mean of the cut cells "
               "around it, then over the nodes at one reference angle from the ventral midline (the layers, the "
               "cut's two faces); one "
               f"line per yolk volume fraction f; right: its change against f = {_f(base[0]):g}.\n\n{text}")
    return fig, caption


def _thickness_mean(angles: np.ndarray, values: np.ndarray, decimals: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Average the values at the same angle (the layers of one column), by increasing angle."""
    keys, inverse = np.unique(np.round(angles, decimals), return_inverse=True)
    return keys, np.bincount(inverse, values) / np.bincount(inverse)


def section_nodal_mean(sol: Solution, dimension: int, cells: np.ndarray,
                       values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell values (one per cut cell, ``values[k]`` of ``cells[k]``) smoothed for drawing: averaged
    to the cells' corner nodes (each node the mean of the cut cells that hold it), then over the
    nodes at one reference angle from the ventral midline (through the thickness, and the two faces
    of a 3D cut). (angles in degrees, increasing; values)."""
    corners = cell_corners(sol, dimension)[cells]
    nodes, inverse = np.unique(corners, return_inverse=True)
    inverse = inverse.reshape(corners.shape).ravel()
    nodal = (np.bincount(inverse, np.repeat(np.asarray(values, dtype=float), corners.shape[1]), len(nodes))
             / np.bincount(inverse, minlength=len(nodes)))
    X = sol.X[nodes]
    return _thickness_mean(np.degrees(ventral_angle(X[:, 0], X[:, 1])), nodal, decimals=3)


def stress_changes(data, base, comparable: bool) -> str:
    """The report's sentences on the stress (and shape) change against the reference volume fraction."""
    ref = f"f = {_f_text(base[0])}"
    shape = "; ".join(f"f = {_f_text(d[0])}: h = {d[0].final('h'):.3g} um, g = {d[0].final('g'):.3g} um" for d in data)
    lines = [f"The furrow at the last step, {shape}."]
    if not comparable:
        return lines[0] + " The cases have different meshes, so their stresses are not compared cell by cell."
    s0_all = base[4]
    s0 = s0_all[base[2]]
    big = np.abs(s0) > 0.1 * np.max(np.abs(s0))
    for case, _, cells, _, sigma in data:
        if case is base[0]:
            continue
        d = sigma[cells] - s0
        rms = 100 * (np.sqrt(np.mean(sigma[cells] ** 2)) / np.sqrt(np.mean(s0**2)) - 1)
        pointwise = 100 * float(np.max(np.abs(d[big] / s0[big]))) if big.any() else math.nan
        body = 100 * float(np.max(np.abs(sigma - s0_all)) / np.max(np.abs(s0_all)))
        lines.append(f"- f = {_f_text(case)} against {ref}: at the section the RMS of sigma_tt changes by {rms:+.1f} %, "
                     f"the largest change is {100 * np.max(np.abs(d)) / np.max(np.abs(s0)):.1f} % of the largest "
                     f"|sigma_tt| there, and cell by cell (in the cells above a tenth of that largest value) up to "
                     f"{pointwise:.1f} %; over the whole epithelium the largest change is {body:.1f} % of the largest "
                     "|sigma_tt| (the paper: stress changes of up to about 40 %, no change of shape).")
    return "\n".join(lines)


