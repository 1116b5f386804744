"""The closure map: which activations close the furrow, over the (omega_ac, omega_el) plane.

Owns reading a study of rays (cases that run at a fixed alpha: a ray of the plane through the
origin, with ``active.rate_norm`` = 1 tau is the distance along it) as :class:`Ray` objects,
how a ray ended (:func:`ending`), the closure boundary through the rays' closure points, the
window that each reading of the paper's schedule gives (:func:`schedule_window`: the alphas
whose ray has closed by the time it crosses the reading's line), and the map figure: one panel
per model (the paper's forms, today's element, a model converged through the thickness; the
scene keys say which), 2D and 3D on the same axes, the rays coloured by h/g with its iso-lines,
the closure boundary, the rays' ends marked by why they ended, the paper's alpha = 4 point and
the three schedule lines.

The paper gives its magnitudes at alpha = 4 only (omega_ac = 1.14, omega_el = 0.285 at tau
1.9); the three readings of its sweep keep one of them fixed (:data:`SCHEDULES`).
"""

from __future__ import annotations

import math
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
class Ray:
    """One case read as a ray: its direction, its path (omega and h/g per converged step), where
    its flanks first met (closure_tau, NaN if never), how far it got and why it ended."""

    model: str
    dimension: int
    alpha: float
    direction: tuple[float, float]      # (d omega_ac, d omega_el) per unit tau
    omega_ac: np.ndarray
    omega_el: np.ndarray
    h_over_g: np.ndarray
    closure_tau: float
    tau_reached: float
    ending: str                         # a key of ENDINGS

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


def rays(study: CaseSet) -> list[Ray]:
    """The cases that ran as rays (their observables have omega_ac and omega_el)."""
    out = []
    for case in study.cases:
        obs = case.obs
        if obs is None or case.dimension is None or "omega_ac" not in obs or not len(obs["tau"]):
            continue
        tau, w_ac, w_el = obs["tau"], obs["omega_ac"], obs["omega_el"]
        speed = (float(w_ac[-1] / tau[-1]), float(w_el[-1] / tau[-1])) if tau[-1] > 0 else (0.0, 0.0)
        out.append(Ray(model_name(case), case.dimension, case.alpha, speed, np.r_[0.0, w_ac], np.r_[0.0, w_el],
                       np.r_[0.0, obs["h_over_g"]], case.closure_tau, float(tau[-1]), ending(case)))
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
    """report.md's table: per model and dimension, the closed window along each schedule line."""
    found = groups(rays(study))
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


MARKERS = {"closed": ("X", "k"), "open": ("o", "0.55"), "limit": ("^", "C3"), "folded": ("s", "C5"),
           "crease": ("v", "C4"), "check": ("D", "C1"),
           "failed": ("x", "C3")}


def figure_closure_map(study: CaseSet) -> tuple[Figure, str]:
    """The closure map: one panel per model, 2D (solid) and 3D (dashed) on the same axes."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    found = groups(rays(study))
    if not found:
        raise MissingData("no rays (cases of one model at three or more alphas, with omega_ac and omega_el)")
    models = sorted({m for m, _ in found})
    fig = Figure(figsize=(max(9.0, 5.2 * len(models) + 1.2), 6.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(models), sharex=True, sharey=True, squeeze=False)[0])
    norm, colours = Normalize(0.0, 1.0), colormaps["viridis"]
    top = max(max(float(r.omega_ac.max()), float(r.omega_el.max())) for g in found.values() for r in g)
    for ax, model in zip(axes, models):
        for dim, style in ((2, "-"), (3, "--")):
            group = found.get((model, dim))
            if not group:
                continue
            _draw_group(ax, group, style, norm, colours)
        _draw_schedules(ax, top)
        ax.plot(*PAPER_POINT, marker="*", ms=14, color="C1", mec="k", zorder=6, ls="")
        ax.set_title(model, fontsize="medium")
        ax.set_xlabel("omega_ac (apical constriction)")
        ax.set_xlim(0, 1.05 * top)
        ax.set_ylim(0, 1.05 * top)
        ax.set_aspect("equal")
        ax.grid(alpha=0.25)
    axes[0].set_ylabel("omega_el (apico-basal elongation)")
    fig.colorbar(ScalarMappable(norm, colours), ax=list(axes), label="h/g along the ray", shrink=0.85)
    handles = [Line2D([], [], color="0.3", ls="-", label="2D ray"), Line2D([], [], color="0.3", ls="--", label="3D ray"),
               Line2D([], [], color="k", lw=2, label="closure boundary"),
               Line2D([], [], ls="", marker="*", ms=12, color="C1", mec="k", label="the paper's alpha = 4 point")]
    handles += [Line2D([], [], ls="", marker=m, color=c, label=ENDINGS[k]) for k, (m, c) in MARKERS.items()]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(5, 2 + len(models)), fontsize="small", frameon=False)
    fig.suptitle(f"{study.title}: the closure map")
    caption = ("A run at fixed alpha is a ray of the (omega_ac, omega_el) plane; its points are the converged steps, "
               "coloured by h/g, with iso-lines of h/g (2D solid, 3D dashed). Each ray ends where the flanks closed "
               "(black X, at the located closure tau; joined by the closure boundary), where it stayed open to its "
               "end, or where the run ended (the model's limit, a broken invariant, a solver failure). The star is the "
               "paper's alpha = 4 point at tau 1.9; the grey lines are the three readings of its schedule (fixed "
               "rate_ac: omega_ac = 1.14; fixed sum: omega_ac + omega_el = 1.425; fixed rate_el: omega_el = 0.285), "
               "along which the window of each reading is read off (report.md's table).")
    return fig, caption


def _draw_group(ax, group: list[Ray], style: str, norm, colours) -> None:
    group = sorted(group, key=lambda r: r.alpha)
    points = []
    for ray in group:
        ax.plot(ray.omega_ac, ray.omega_el, style, color="0.75", lw=0.7, zorder=1)
        ax.scatter(ray.omega_ac[1:], ray.omega_el[1:], c=ray.h_over_g[1:], cmap=colours, norm=norm, s=9, zorder=2,
                   edgecolors="none")
        points += list(zip(ray.omega_ac, ray.omega_el, ray.h_over_g))
        marker, colour = MARKERS[ray.ending]
        end = ray.at(ray.closure_tau) if ray.ending == "closed" else (ray.omega_ac[-1], ray.omega_el[-1])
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
