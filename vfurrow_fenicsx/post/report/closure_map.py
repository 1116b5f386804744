"""The closure map: which activations close the furrow, over the (omega_ac, omega_el) plane, or
over the plane of the active forces (apical tension, lateral stress).

Owns the planes a map can be drawn in (:data:`PLANES`: the imposed strains', and the forces'
for the force-driven scenes of ``forces``), reading a study of rays (cases that run at a fixed
ratio of the plane's two loads, alpha = omega_ac / omega_el or tension / stress: a ray of the
plane through the origin; with ``active.rate_norm`` = 1 tau is the distance along a strain ray,
and a force ray is its forces' ramp) as :class:`Ray` objects,
how a ray ended (:func:`ending`), the closure boundary through the rays' closure points, the
window that each reading of the paper's schedule gives (:func:`schedule_window`: the alphas
whose ray has closed by the time it crosses the reading's line), and the map figure: one panel
per model (the paper's forms, today's element, a model converged through the thickness; the
scene keys say which), 2D and 3D on the same axes, the rays coloured by h/g with its iso-lines,
the closure boundary, the rays' ends marked by why they ended, the paper's alpha = 4 point and
the three schedule lines (the strains' plane only), and report.md's tables of them.

The paper gives its magnitudes at alpha = 4 only (omega_ac = 1.14, omega_el = 0.285 at tau
1.9); the three readings of its sweep keep one of them fixed (:data:`SCHEDULES`).
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ...results import MissingData
from ...runs.statuses import COMPLETED
from .cases import Case, CaseSet

PAPER_POINT = (1.14, 0.285)
"""The paper's alpha = 4 point at tau = 1.9: (omega_ac, omega_el)."""

SCHEDULES = {
    "fixed rate_ac": (1.0, 0.0, 1.14),     # a omega_ac + b omega_el = c: omega_ac = 1.14
    "fixed sum": (1.0, 1.0, 1.425),        # omega_ac + omega_el = 1.425
    "fixed rate_el": (0.0, 1.0, 0.285),    # omega_el = 0.285
}
"""The readings of the paper's schedule as lines of the plane, each through the paper's point."""

ENDINGS = {"closed": "the flanks closed", "open": "open at its end", "limit": "the model's limit (det Fa, shortening)",
           "folded": "the cells' corners folded (det F <= 0 at a node)",
           "crease": "the basal surface creased", "check": "an invariant broke", "failed": "the solver failed"}


@dataclass(frozen=True)
class Plane:
    """A plane of two loads that a map's rays run in: the observables' columns of its axes."""

    name: str
    x: str
    y: str
    x_label: str
    y_label: str
    paper: bool                         # the paper's point and schedule lines belong here


PLANES = (
    Plane("strains", "omega_ac", "omega_el", "omega_ac (apical constriction)", "omega_el (apico-basal elongation)",
          True),
    Plane("forces", "apical_tension", "lateral_stress", "apical tension (Pa um)", "lateral stress (Pa)", False),
)
"""The imposed active strains' plane, then the active forces' (a case whose strains are all zero)."""
STRAINS = PLANES[0]


@dataclass(frozen=True)
class Ray:
    """One case read as a ray: its direction, its path (the plane's two loads and h/g per converged
    step), where its flanks first met (closure_tau, NaN if never), how far it got and why it ended.
    ``alpha`` is the ratio of the two loads' rates (x / y: omega_ac / omega_el on the strains' plane)."""

    model: str
    dimension: int
    alpha: float
    direction: tuple[float, float]      # (dx, dy) per unit tau
    x: np.ndarray
    y: np.ndarray
    h_over_g: np.ndarray
    closure_tau: float
    tau_reached: float
    ending: str                         # a key of ENDINGS
    plane: Plane = STRAINS

    def at(self, tau: float) -> tuple[float, float]:
        return self.direction[0] * tau, self.direction[1] * tau

    def line_tau(self, line: tuple[float, float, float]) -> float:
        """The tau at which the ray crosses a line a omega_ac + b omega_el = c (inf if it never does)."""
        a, b, c = line
        speed = a * self.direction[0] + b * self.direction[1]
        return c / speed if speed > 0 else math.inf


def ending(case: Case) -> str:
    """How a ray's run ended: closed, open at its end, the model's limit, a broken invariant or a solver failure."""
    if math.isfinite(case.closure_tau):
        return "closed"
    if case.status == COMPLETED:
        return "open"
    reason = str(case.record.get("reason") or case.row.get("reason") or "")
    if "basal surface" in reason:
        return "crease"
    if reason.startswith("check min_det_F_nodes"):
        return "folded"
    if "det Fa" in reason or "model's limit" in reason:
        return "limit"
    if reason.startswith("check "):
        return "check"
    return "failed"


def model_name(case: Case) -> str:
    """The model a ray belongs to, from its scene: the paper's forms, today's element, or layered/Q2,
    with a basal cortex or a Gent solid named."""
    a, m, g = case.scene.get("active", {}), case.scene.get("mesh", {}), case.scene.get("geometry", {})
    mat = case.scene.get("material", {})
    # the mechanics beyond the paper's, named after the element (a basal cortex, a Gent solid)
    extra = (f", basal tension {mat['basal_tension']:g} Pa um" if mat.get("basal_tension") else "") + (
        f", Gent jm {mat.get('jm', 1.0):g}" if mat.get("model") == "gent" else "")
    if a.get("shortening") == "paper":
        return "the paper's forms" + (", parent-domain wedge" if a.get("frame") == "parent" else "") + extra
    layers, degree = int(m.get("layers", 1)), int(m.get("degree", 1))
    if layers == 1 and degree == 1:
        if extra:  # not the shipped element's mechanics: say which wedge and border too
            return (f"one Q1 layer, border {g.get('border_width', 0):g} um, {a.get('wedge', 'paper')} wedge"
                    + extra)
        return "today's element: one Q1 layer"
    border = g.get("border_width", 0)
    return f"{layers} Q{degree} layers, border {border:g} um, {a.get('wedge', 'paper')} wedge" + extra


def plane_of(obs: dict[str, np.ndarray]) -> Plane | None:
    """The plane a case's loads lie in: the first of :data:`PLANES` whose columns it has and moves."""
    for plane in PLANES:
        if plane.x in obs and plane.y in obs and (np.any(obs[plane.x] != 0) or np.any(obs[plane.y] != 0)):
            return plane
    return None


def rays(study: CaseSet) -> list[Ray]:
    """The cases that ran as rays (their observables move the loads of one of :data:`PLANES`)."""
    out = []
    for case in study.cases:
        obs = case.obs
        if obs is None or case.dimension is None or not len(obs.get("tau", [])):
            continue
        plane = plane_of(obs)
        if plane is None:
            continue
        tau, x, y = obs["tau"], obs[plane.x], obs[plane.y]
        speed = (float(x[-1] / tau[-1]), float(y[-1] / tau[-1])) if tau[-1] > 0 else (0.0, 0.0)
        if plane is STRAINS:
            alpha, model = case.alpha, model_name(case)
        else:  # the ratio of the forces' rates, as alpha is of the strains'
            alpha = speed[0] / speed[1] if speed[1] else math.inf
            model = f"{model_name(case)}, driven by {plane.name}"
        out.append(Ray(model, case.dimension, alpha, speed, np.r_[0.0, x], np.r_[0.0, y],
                       np.r_[0.0, obs["h_over_g"]], case.closure_tau, float(tau[-1]), ending(case), plane))
    return out


def schedule_window(group: list[Ray], line: tuple[float, float, float]) -> dict[str, list[float]]:
    """The alphas of a model's rays sorted by what they are where they cross a schedule line:
    ``closed`` (the flanks met before the line), ``open`` (still open there), ``ended`` (the run
    ended before reaching the line without closing) and ``never`` (the ray does not cross it)."""
    out: dict[str, list[float]] = {"closed": [], "open": [], "ended": [], "never": []}
    for ray in sorted(group, key=lambda r: r.alpha):
        crossing = ray.line_tau(line)
        if math.isinf(crossing):
            kind = "never"
        elif math.isfinite(ray.closure_tau) and ray.closure_tau <= crossing:
            kind = "closed"
        elif ray.tau_reached >= crossing * (1 - 1e-9):
            kind = "open"
        else:
            kind = "ended"
        out[kind].append(ray.alpha)
    return out


def window_text(group: list[Ray], alphas: list[float]) -> str:
    """Closed alphas as ranges of the model's own rays ("1.19-3.17"), "none" if there are none."""
    order = sorted(r.alpha for r in group)
    inside = set(alphas)
    runs, k = [], 0
    while k < len(order):
        if order[k] not in inside:
            k += 1
            continue
        j = k
        while j + 1 < len(order) and order[j + 1] in inside:
            j += 1
        a, b = _alpha(order[k]), _alpha(order[j])
        runs.append(a if j == k else f"{a}-{b}")
        k = j + 1
    return ", ".join(runs) if runs else "none"


def _alpha(a: float) -> str:
    """alpha to three digits, as the map's table gives it ("inf" for alpha = inf)."""
    return "inf" if math.isinf(a) else f"{a:.3g}"


def groups(all_rays: list[Ray]) -> dict[tuple[str, int], list[Ray]]:
    out: dict[tuple[str, int], list[Ray]] = {}
    for ray in all_rays:
        out.setdefault((ray.model, ray.dimension), []).append(ray)
    # a map needs rays in three directions or more: cases that differ in other keys at one alpha are no map
    return {k: v for k, v in out.items() if len({ray.alpha for ray in v}) > 2}


def map_table(study: CaseSet) -> str:
    """report.md's table: per model and dimension on the strains' plane, the closed window along each schedule line."""
    found = {k: g for k, g in groups(rays(study)).items() if g[0].plane.paper}
    if not found:
        return ""
    lines = ["| model | dim | rays | " + " | ".join(f"closed along {name}" for name in SCHEDULES) + " |",
             "|---|---|---|" + "---|" * len(SCHEDULES)]
    for (model, dim), group in sorted(found.items()):
        cells = []
        for line in SCHEDULES.values():
            w = schedule_window(group, line)
            text = window_text(group, w["closed"])
            if w["ended"]:
                text += f" (ended before the line: {window_text(group, w['ended'])})"
            cells.append(text)
        lines.append(f"| {model} | {dim}D | {len(group)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def force_map_table(study: CaseSet) -> str:
    """report.md's table of the rays on the forces' plane: each ray's direction, where it closed
    (the forces there) or ended and why, and h/g at its end."""
    found = {k: g for k, g in groups(rays(study)).items() if not g[0].plane.paper}
    if not found:
        return ""
    plane = PLANES[1]
    lines = [f"| model | dim | {plane.x_label} per tau | {plane.y_label} per tau | ending | {plane.x_label} there | "
             f"{plane.y_label} there | h/g at the end |", "|---|---|---|---|---|---|---|---|"]
    for (model, dim), group in sorted(found.items()):
        for ray in sorted(group, key=lambda r: -r.alpha):
            tau = ray.closure_tau if ray.ending == "closed" else ray.tau_reached
            x, y = ray.at(tau)
            lines.append(f"| {model} | {dim}D | {ray.direction[0]:.4g} | {ray.direction[1]:.4g} | {ENDINGS[ray.ending]} | "
                         f"{x:.4g} | {y:.4g} | {ray.h_over_g[-1]:.3f} |")
    return "\n".join(lines)


MARKERS = {"closed": ("X", "k"), "open": ("o", "0.55"), "limit": ("^", "C3"), "folded": ("s", "C5"),
           "crease": ("v", "C4"), "check": ("D", "C1"),
           "failed": ("x", "C3")}


PANELS_PER_ROW = 3


def figure_closure_map(study: CaseSet) -> tuple[Figure, str]:
    """The closure map: one panel per model, 2D (solid) and 3D (dashed) on the same axes."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    found = groups(rays(study))
    if not found:
        raise MissingData("no rays (cases of one model in three or more directions of the strains' or the forces' "
                          "plane)")
    models = sorted({m for m, _ in found})
    plane = {m: next(g[0].plane for (mm, _), g in found.items() if mm == m) for m in models}
    one_plane = len({p.name for p in plane.values()}) == 1
    # at most three panels a row: six maps side by side leave each too small to read
    ncols = min(PANELS_PER_ROW, len(models))
    nrows = math.ceil(len(models) / ncols)
    fig = Figure(figsize=(max(9.0, 5.2 * ncols + 1.2), 5.4 * nrows + 0.8), layout="constrained")
    grid = fig.subplots(nrows, ncols, sharex=one_plane, sharey=one_plane, squeeze=False).ravel()
    for ax in grid[len(models):]:
        ax.remove()
    axes = grid[: len(models)]
    for k, ax in enumerate(axes):
        if k + ncols >= len(models):  # nothing below it: a shared x axis would leave it unlabelled
            ax.tick_params(labelbottom=True)
    norm, colours = Normalize(0.0, 1.0), colormaps["viridis"]
    for ax, model in zip(axes, models):
        p = plane[model]
        mine = [r for (m, _), g in found.items() if m == model for r in g]
        if p.paper:  # omega_ac and omega_el on one scale, as the schedule lines need
            top = max(max(float(r.x.max()), float(r.y.max())) for g in found.values() for r in g if g[0].plane.paper)
            x_top = y_top = top
        else:
            x_top, y_top = (max(float(getattr(r, a).max()) for r in mine) or 1.0 for a in ("x", "y"))
        for dim, style in ((2, "-"), (3, "--")):
            group = found.get((model, dim))
            if not group:
                continue
            _draw_group(ax, group, style, norm, colours)
        if p.paper:
            _draw_schedules(ax, x_top)
            ax.plot(*PAPER_POINT, marker="*", ms=14, color="C1", mec="k", zorder=6, ls="")
            ax.set_aspect("equal")
        ax.set_title(textwrap.fill(model, 48), fontsize="medium")
        ax.set_xlabel(p.x_label)
        ax.set_ylabel(p.y_label)
        ax.set_xlim(0, 1.05 * x_top)
        ax.set_ylim(0, 1.05 * y_top)
        ax.grid(alpha=0.25)
    fig.colorbar(ScalarMappable(norm, colours), ax=list(axes), label="h/g along the ray", shrink=0.85)
    handles = [Line2D([], [], color="0.3", ls="-", label="2D ray"), Line2D([], [], color="0.3", ls="--", label="3D ray"),
               Line2D([], [], color="k", lw=2, label="closure boundary")]
    strains = any(p.paper for p in plane.values())
    if strains:
        handles.append(Line2D([], [], ls="", marker="*", ms=12, color="C1", mec="k", label="the paper's alpha = 4 point"))
    handles += [Line2D([], [], ls="", marker=m, color=c, label=ENDINGS[k]) for k, (m, c) in MARKERS.items()]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(5, 2 + len(models)), fontsize="small", frameon=False)
    fig.suptitle(textwrap.fill(f"{study.title}: the closure map", 60 * ncols))
    caption = ("A run at a fixed ratio of the plane's two loads is a ray through the origin (of the (omega_ac, "
               "omega_el) plane at fixed alpha; of the (apical tension, lateral stress) plane for the force-driven "
               "scenes); its points are the converged steps, coloured by h/g, with iso-lines of h/g (2D solid, 3D "
               "dashed). Each ray ends where the flanks closed (black X, at the located closure tau; joined by the "
               "closure boundary), where it stayed open to its end, or where the run ended (the model's limit, a "
               "broken invariant, a solver failure).")
    if strains:
        caption += (" The star is the paper's alpha = 4 point at tau 1.9; the grey lines are the three readings of its "
                    "schedule (fixed rate_ac: omega_ac = 1.14; fixed sum: omega_ac + omega_el = 1.425; fixed rate_el: "
                    "omega_el = 0.285), along which the window of each reading is read off (report.md's table).")
    return fig, caption


def _draw_group(ax, group: list[Ray], style: str, norm, colours) -> None:
    group = sorted(group, key=lambda r: r.alpha)
    points = []
    for ray in group:
        ax.plot(ray.x, ray.y, style, color="0.75", lw=0.7, zorder=1)
        ax.scatter(ray.x[1:], ray.y[1:], c=ray.h_over_g[1:], cmap=colours, norm=norm, s=9, zorder=2,
                   edgecolors="none")
        points += list(zip(ray.x, ray.y, ray.h_over_g))
        marker, colour = MARKERS[ray.ending]
        end = ray.at(ray.closure_tau) if ray.ending == "closed" else (ray.x[-1], ray.y[-1])
        ax.plot(*end, marker=marker, color=colour, ms=7 if ray.ending == "closed" else 5, ls="", zorder=5)
    closure = [ray.at(ray.closure_tau) for ray in group if ray.ending == "closed"]
    if len(closure) > 1:
        ax.plot(*np.array(closure).T, style, color="k", lw=2, zorder=4)
    p = np.array(points)
    if len(p) > 6 and np.ptp(p[:, 0]) > 0 and np.ptp(p[:, 1]) > 0:
        try:
            lines = ax.tricontour(p[:, 0], p[:, 1], p[:, 2], levels=[0.1, 0.2, 0.3, 0.5, 0.75], colors="0.35",
                                  linewidths=0.7, linestyles=style)
            ax.clabel(lines, fontsize="x-small", fmt="%g")
        except (ValueError, RuntimeError):  # a degenerate triangulation: the iso-lines are left out
            pass


def _draw_schedules(ax, top: float) -> None:
    t = np.linspace(0.0, 1.05 * top, 2)
    for name, (a, b, c) in SCHEDULES.items():
        if b == 0:
            x, y = np.full(2, c / a), t
        elif a == 0:
            x, y = t, np.full(2, c / b)
        else:
            x, y = t, (c - a * t) / b
        ax.plot(x, y, ":", color="0.4", lw=1.2, zorder=3)
        at = (c / a, 0.93 * top) if b == 0 else (0.72 * top, c / b) if a == 0 else (0.5 * c / a, 0.5 * c / b)
        ax.annotate(name, at, fontsize="x-small", color="0.3", xytext=(3, 3), textcoords="offset points")
