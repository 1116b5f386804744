"""Plots: PNG figures of a run, drawn from its output folder alone.

Owns the figures of one run folder, read back by ``results`` (without dolfinx):

- ``observables.png``: furrow depth h, span g and h/g; yolk volume error and pressure;
  Newton iterations and active-set changes per step; min det F and min det Fe; apical
  nodes held and free. All against tau; a panel whose columns are missing or all NaN
  (or, for contact, all zero) is left out.
- ``residuals.png``: the SNES residual history of every step (and failed attempt) from
  ``run.json`` on a log scale.
- ``section.png``: the deformed cross-section at ``output.cross_section_z`` (the 2D ring)
  at up to four written times, one panel each, a half body mirrored, drawn as the report's
  sections are (``post.section_drawing``: tissue by region, the yolk, the membrane trace when
  ``vitelline.enabled``). The apical and basal curves are the material sections of
  ``model.sections.material_section``, the definition the observables use, built from
  ``solution_structure.npy`` (the mesh's node-line indices of every node of ``solution.h5``).
- ``yolk_sections.png`` (3D): the yolk area at each material section and the distances
  between neighbouring sections against tau (the paper's figure 10).
- ``depth_along_body.png`` (3D): the furrow depth at each of those sections against tau, and
  along the body at up to four times (a furrow that starts mid-trunk and spreads).

``plot_run(folder)`` writes the figures the folder has data for and returns their paths;
``python -m vfurrow_fenicsx plot`` calls it. Matplotlib's Agg canvas is used directly
(no pyplot state); under MPI only rank 0 draws. A missing folder or ``observables.csv``
raises :class:`~vfurrow_fenicsx.results.ResultsError`. The drawing of the yolk sections
(figure 10) is :func:`draw_yolk_sections`, which the report's figure uses too.
"""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, MaxNLocator

from ..logs import world_rank
from ..model.sections import Section
from ..results import MissingData, Solution, closure_tau, number, read_run, yolk_sections
from ..runs.files import PLOTS
from .section_drawing import axes_grid, closure_points, draw_section, drawn_section, region_legend

logger = logging.getLogger(__name__)
TAU_LABEL = "pseudo-time tau (-)"
DPI = 150
PLAIN = FuncFormatter(lambda v, _: f"{v:.4g}")  # tick labels without an offset text


# --------------------------------------------------------------------------- helpers
def _finite(obs: dict[str, np.ndarray], name: str) -> bool:
    return name in obs and bool(np.isfinite(obs[name]).any())


def _has_contact(obs: dict[str, np.ndarray]) -> bool:
    nodes = [obs[c] for c in ("contact_held", "contact_free") if _finite(obs, c)]
    return bool(nodes) and bool(np.nansum(np.abs(nodes)) > 0)


def _title(record: dict) -> str:
    scene = record.get("scene", {})
    geo = scene.get("geometry", {})
    where = f"{geo.get('dimension', '?')}D {geo.get('symmetry', '')} body" if geo else ""
    parts = [scene.get("name", ""), where, record.get("status", "")]
    return ", ".join(p for p in parts if p)


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


# --------------------------------------------------------------------------- observables
# Each panel: (title, left-axis series, left label, right-axis series, right label);
# a series is (column, legend label, matplotlib format).
PANELS = [
    ("Furrow at the observed section",
     [("h", "depth h", "o-"), ("g", "span g", "s-")], "length (um)",
     [("h_over_g", "h/g", "^--")], "h/g (-)"),
    ("Yolk",
     [("yolk_volume_error", "volume error (V - V0)/V0", "o-")], "relative volume error (-)",
     [("yolk_pressure", "yolk pressure", "s--")], "yolk pressure (Pa)"),
    ("Solver",
     [("newton_iterations", "Newton iterations", "o-"),
      ("negative_directions", "negative directions (0: stable)", "v-")], "per step",
     [("active_set_changes", "active-set changes", "s--")], "active-set changes per step"),
    ("Element quality",
     [("min_det_F", "min det F", "o-"), ("min_det_Fe", "min det Fe", "s-")], "determinant (-)",
     [], ""),
    ("Contact",
     [("contact_held", "held on an obstacle", "o-"), ("contact_free", "free", "s-")], "apical nodes",
     [], ""),
]
CONTACT_COLUMNS = {"active_set_changes", "contact_held", "contact_free"}
COUNTS = {"newton_iterations", "negative_directions", *CONTACT_COLUMNS}  # integer axes


def _present(obs: dict[str, np.ndarray], series: list) -> list:
    contact = _has_contact(obs)
    return [s for s in series if _finite(obs, s[0]) and (contact or s[0] not in CONTACT_COLUMNS)]


def _draw_panel(ax, obs, left, left_label, right, right_label) -> None:
    tau = obs["tau"]
    if not left:
        left, left_label, right, right_label = right, right_label, [], ""
    lines = [ax.plot(tau, obs[c], fmt, label=lab)[0] for c, lab, fmt in left]
    ax.set_ylabel(left_label)
    if right:
        twin = ax.twinx()
        lines += [twin.plot(tau, obs[c], fmt, color=f"C{len(lines) + k}", label=lab)[0]
                  for k, (c, lab, fmt) in enumerate(right)]
        twin.set_ylabel(right_label)
        twin.yaxis.set_major_formatter(PLAIN)
    ax.yaxis.set_major_formatter(PLAIN)
    if all(c in COUNTS for c, _, _ in left):
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(lines, [ln.get_label() for ln in lines], loc="lower right", bbox_to_anchor=(1, 1), ncols=len(lines),
              fontsize="small", frameon=False, borderaxespad=0.2)
    ax.grid(alpha=0.3)


def plot_observables(obs: dict[str, np.ndarray], record: dict, path: Path) -> Path:
    """Stacked panels of the per-step observables against tau."""
    panels = [(t, _present(obs, lft), ll, _present(obs, rgt), rl) for t, lft, ll, rgt, rl in PANELS]
    panels = [p for p in panels if p[1] or p[3]]
    if not panels:
        raise MissingData("no observable columns with data")
    fig = Figure(figsize=(9, 2.4 * len(panels) + 0.8), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (title, left, left_label, right, right_label) in zip(axes, panels):
        _draw_panel(ax, obs, left, left_label, right, right_label)
        ax.set_title(title, fontsize="medium", loc="left")
    _mark_closure(axes[0], obs)
    axes[-1].set_xlabel(TAU_LABEL)
    fig.suptitle(f"Observables per converged step ({_title(record)})" if record else "Observables per converged step")
    return _save(fig, path)


def _mark_closure(ax, obs) -> None:
    tau = closure_tau(obs)
    if np.isfinite(tau):
        ax.axvline(tau, color="k", ls=":", lw=1)
        ax.annotate("furrow closed", (tau, 1), xycoords=("data", "axes fraction"),
                    xytext=(3, -12), textcoords="offset points", fontsize="small")


# --------------------------------------------------------------------------- residuals
def _history(values: list) -> np.ndarray:
    r = np.array([number(v) for v in values], dtype=float)
    return np.where(r > 0, r, np.nan)


def plot_residuals(record: dict, path: Path) -> Path:
    """SNES residual norms of every step against the iteration index within the step."""
    steps = [s for s in record.get("steps", []) if s.get("residuals")]
    if not steps:
        raise MissingData("no residual histories in run.json" if record else "no run.json")
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    colours = ScalarMappable(Normalize(0.0, max(s["tau"] for s in steps)), "viridis")
    for s in steps:
        r = _history(s["residuals"])
        ax.plot(np.arange(len(r)), r, ".-", lw=1, ms=4, color=colours.to_rgba(s["tau"]))
    for k, a in enumerate(record.get("failed_attempts", [])):
        r = _history(a.get("residuals") or [])
        ax.plot(np.arange(len(r)), r, "x--", lw=0.8, color="0.55",
                label="failed attempt (step cut)" if k == 0 else None)
    atol = record.get("snes_atol") or record.get("scene", {}).get("solver", {}).get("petsc_options", {}).get("snes_atol")
    if atol:
        ax.axhline(float(atol), color="r", ls=":", lw=1, label=f"snes_atol = {float(atol):g}")
    ax.set_yscale("log")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration index within the step (active-set sweeps follow on; each restarts Newton)")
    ax.set_ylabel("SNES residual norm |R|")
    ax.grid(alpha=0.3, which="both")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize="small")
    fig.colorbar(colours, ax=ax, label="tau of the step")
    total = sum(int(s.get("iterations", 0)) for s in steps)
    fig.suptitle(f"Newton residual histories: {len(steps)} steps, {total} iterations ({_title(record)})")
    return _save(fig, path)


# --------------------------------------------------------------------------- section
def written_indices(n: int) -> list[int]:
    """First, about 1/3, 2/3 and last of n written times (fewer when n < 4)."""
    return sorted({round(k * (n - 1) / 3) for k in range(4)}) if n else []


def plot_section(sol: Solution, scene: dict, path: Path) -> Path:
    """The deformed cross-section (2D: the ring) at up to four written times, one panel each, drawn
    as the report draws its sections: tissue by region, the yolk, the membrane trace."""
    times = sol.times()
    if not times:
        raise MissingData("no displacement in solution.xdmf")
    drawn = [drawn_section(sol, scene, i) for i in written_indices(len(times))]
    membrane = bool(scene.get("vitelline", {}).get("enabled"))
    pts = np.vstack([np.vstack([d.apical, d.basal, d.reference]) for d in drawn])
    lo, hi = pts.min(axis=0) - 5, pts.max(axis=0) + 5
    aspect = float(np.clip((hi[1] - lo[1]) / (hi[0] - lo[0]), 0.4, 1.6))
    fig, axes = axes_grid(len(drawn), aspect=aspect, size=3.6, cols=min(len(drawn), 2))
    closed = False
    for ax, d in zip(axes, drawn):
        draw_section(ax, d, membrane)
        marks = closure_points(d)
        if len(marks):
            ax.plot(marks[:, 0], marks[:, 1], "o", color="C3", ms=3.5, zorder=5)
            closed = True
        ax.set_title(f"tau = {d.tau:.3g}", fontsize="small")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    region_legend(fig, {int(r) for d in drawn for r in np.unique(d.regions)}, membrane, closed)
    # wrapped to the figure's width: one line of the section, the body and a study case's name ran
    # past both sides of the two-panel figure
    title = _section_title(scene, sol.section(scene, "apical"), scene["geometry"]["symmetry"] != "full")
    width = int(fig.get_figwidth() * 10)  # characters of the medium font (10 pt) per line, with room to spare
    fig.suptitle("\n".join(textwrap.fill(line, width) for line in title.splitlines()), fontsize="medium")
    return _save(fig, path)


def _section_title(scene: dict, section: Section, mirror: bool) -> str:
    if int(scene["geometry"]["dimension"]) == 2:
        where = "2D cross-section ring"
    else:
        z = float(np.mean(section.X[:, 2]))
        where = f"Section {float(scene['output']['cross_section_z']):g} um from the posterior pole (z = {z:.4g} um)"
        if section.mirrored:
            where += ", mirror image"
    half = "half body mirrored at x = 0" if mirror else "full body"
    return f"{where}, {half}\n{scene.get('name', '')}: the deformed section at written times"


# --------------------------------------------------------------------------- yolk sections
def draw_yolk_sections(area_ax, dist_ax, obs: dict[str, np.ndarray], label: str = "",
                       reference: dict[str, float] | None = None,
                       legend: tuple[str, str] = ("s = {s} um", "{lo} to {hi} um"), **style) -> list[str]:
    """The yolk area at each material section and the distances between neighbouring sections
    against tau (the paper's figure 10) on two axes; ``label`` prefixes the legend entries. The
    section labels drawn ([] when the observables have none).

    ``reference`` (section label -> yolk area at tau = 0): a section with a finite one is drawn
    as its area change from tau = 0 in percent, from tau = 0 on. ``legend`` formats the area
    ({s}) and distance ({lo}, {hi}) entries; ``style`` goes to every curve (e.g. ``ms``)."""
    sections = yolk_sections(obs)
    tau = obs["tau"]
    for s in sections:
        area, a0 = obs[f"yolk_area_{s}"], (reference or {}).get(s, np.nan)
        name = label + legend[0].format(s=s)
        if np.isfinite(a0):
            area_ax.plot(np.r_[0.0, tau], 100 * (np.r_[a0, area] / a0 - 1), "o-", label=name, **style)
        else:
            area_ax.plot(tau, area, "o-", label=name, **style)
    for lo, hi in zip(sections, sections[1:]):
        gap = obs[f"section_z_{hi}"] - obs[f"section_z_{lo}"]
        name = label + legend[1].format(lo=lo, hi=hi)
        dist_ax.plot(np.r_[0.0, tau], np.r_[float(hi) - float(lo), gap], "o-", label=name, **style)
    return sections


def plot_yolk_sections(obs: dict[str, np.ndarray], record: dict, path: Path) -> Path:
    """Yolk area at each material section and distances between neighbouring sections (fig. 10)."""
    if not yolk_sections(obs):
        raise MissingData("no yolk_area_<s> columns (2D, or no output.yolk_sections)")
    fig = Figure(figsize=(12, 4.8), layout="constrained")
    area_ax, dist_ax = fig.subplots(1, 2, sharex=True)
    draw_yolk_sections(area_ax, dist_ax, obs)
    area_ax.set_ylabel("yolk area in the section (um^2)")
    area_ax.set_title("Yolk area at material sections (s: reference distance from the posterior pole)",
                      fontsize="medium")
    dist_ax.set_ylabel("axial distance between sections (um)")
    dist_ax.set_title("Distance between neighbouring sections (tau = 0: reference)", fontsize="medium")
    for ax in (area_ax, dist_ax):
        ax.set_xlabel(TAU_LABEL)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(f"Yolk along the body, paper figure 10 ({_title(record)})" if record else "Yolk along the body")
    return _save(fig, path)


def plot_depth_along_body(obs: dict[str, np.ndarray], record: dict, path: Path) -> Path:
    """The furrow depth h at each material section against tau, and along the body at up to
    four times: how a furrow that starts mid-trunk spreads (3D, the h_<s> columns)."""
    sections = [s for s in yolk_sections(obs) if f"h_{s}" in obs]
    if not sections:
        raise MissingData("no h_<s> columns (2D, or a run before the depth along the body was recorded)")
    tau = obs["tau"]
    fig = Figure(figsize=(12, 4.8), layout="constrained")
    time_ax, body_ax = fig.subplots(1, 2)
    for s in sections:
        time_ax.plot(np.r_[0.0, tau], np.r_[0.0, obs[f"h_{s}"]], "o-", ms=3, label=f"s = {s} um")
    positions = np.array([float(s) for s in sections])
    for i in written_indices(len(tau)):
        body_ax.plot(positions, [obs[f"h_{s}"][i] for s in sections], "o-", ms=3, label=f"tau = {tau[i]:.3g}")
    time_ax.set_xlabel(TAU_LABEL)
    time_ax.set_title("Furrow depth at material sections (s: from the posterior pole)", fontsize="medium")
    body_ax.set_xlabel("material section: reference distance from the posterior pole (um)")
    body_ax.set_title("Furrow depth along the body", fontsize="medium")
    for ax in (time_ax, body_ax):
        ax.set_ylabel("furrow depth h (um)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(f"The furrow along the body ({_title(record)})" if record else "The furrow along the body")
    return _save(fig, path)


# --------------------------------------------------------------------------- the run
def _targets(folder: Path, output: str | Path | None) -> Callable[[str], Path]:
    """File name -> path: ``output`` is a folder (existing, or ending in '/') or a file prefix."""
    if output is None:
        return lambda name: folder / PLOTS / name
    text = str(output)
    if text.endswith("/") or Path(text).is_dir():
        return lambda name: Path(text) / name
    prefix = Path(text)
    return lambda name: prefix.parent / f"{prefix.name}{name}"


def plot_run(folder: str | Path, output: str | Path | None = None, comm=None) -> list[Path]:
    """Draw every figure the results ``folder`` has data for; returns the PNG paths.

    ``output`` is a file prefix (default ``folder/plots/``). Checks the folder on every
    rank (so all raise :class:`~vfurrow_fenicsx.results.ResultsError` alike); only rank 0 draws, other ranks return [].
    """
    run = read_run(folder)
    folder = run.folder
    obs = run.observables
    if (comm.rank if comm is not None else world_rank()) != 0:
        return []
    record = run.record
    scene = run.scene
    target = _targets(folder, output)
    figures = {
        "observables.png": lambda p: plot_observables(obs, record, p),
        "residuals.png": lambda p: plot_residuals(record, p),
        "section.png": lambda p: plot_section(run.solution, _require_scene(scene), p),
        "yolk_sections.png": lambda p: plot_yolk_sections(obs, record, p),
        "depth_along_body.png": lambda p: plot_depth_along_body(obs, record, p),
    }
    written = []
    for name, draw in figures.items():
        try:
            written.append(draw(target(name)))
        except MissingData as why:
            logger.info("%s skipped: %s", name, why)
    return written


def _require_scene(scene: dict) -> dict:
    if not scene:
        raise MissingData("no scene in run.json")
    return scene
