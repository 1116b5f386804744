"""Report figures against alpha: the paper's figure 9 and the closed-alpha window map.

Owns the alpha sweeps of a case set (cases alike but for ``active.alpha``), ``figure_alpha``
(h/g, h and g against alpha, closed furrows filled), the closed window of a sweep against the
paper's (``PAPER_WINDOW``), ``figure_window`` and its table.
"""

from __future__ import annotations

import logging
import math

from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ...results import MissingData
from ...runs.statuses import COMPLETED, MISSING
from .cases import Case, CaseSet
from .drawing import alpha_text, clip_outliers

logger = logging.getLogger(__name__)



def _series(study: CaseSet) -> dict[str, list[Case]]:
    """Cases by dimension and the other swept values (the curves of figure 9), each with two alphas or more.

    A curve is named by its dimension and the swept values that tell it from the other curves of
    the same dimension."""
    # active.rate_el goes with alpha (it is given only where alpha = 0 cannot derive it)
    others = [k for k in study.keys if k not in ("active.alpha", "active.rate_el", "geometry.dimension")]
    groups: dict[tuple, list[Case]] = {}
    for case in study.cases:
        if case.dimension is None or math.isnan(case.alpha) or not math.isfinite(case.final("h_over_g")):
            continue
        groups.setdefault((case.dimension, *(case.value(k) for k in others)), []).append(case)
    groups = {k: v for k, v in groups.items() if len({c.alpha for c in v}) > 1}

    def name(key: tuple) -> str:
        same_dim = [g for g in groups if g[0] == key[0]]
        parts = [f"{study.short(k)} = {v}" for j, (k, v) in enumerate(zip(others, key[1:]))
                 if len({g[j + 1] for g in same_dim}) > 1]
        return ", ".join([f"{key[0]}D", *parts])

    order = sorted(groups, key=lambda g: (-g[0], g[1:]))  # 3D first, as the paper's black curve
    return {name(k): sorted(groups[k], key=lambda c: c.alpha) for k in order}


def figure_alpha(study: CaseSet) -> tuple[Figure, str]:
    """Paper figure 9: h/g, h and g against alpha, filled where the furrow closed."""
    series = _series(study)
    if not series:
        raise MissingData("no series of cases with at least two values of alpha")
    alphas = [c.alpha for cs in series.values() for c in cs]
    ticks = sorted({a for a in alphas if math.isfinite(a)})
    has_inf = math.inf in alphas
    top, low = (max(ticks), min(ticks)) if ticks else (0.0, 0.0)
    x_inf = top + max(1.5, 0.15 * (top - low))

    def xpos(a: float) -> float:
        return x_inf if a == math.inf else a

    fig = Figure(figsize=(13, 5.8), layout="constrained")
    ax_r, ax_hg = fig.subplots(1, 2)
    failed_any = False
    hg_values = []
    for k, (name, cases) in enumerate(series.items()):
        colour = ["k", "C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9"][k % 9]
        marker = {"3D": "o", "2D": "s"}.get(name[:2], "D")
        fin = [c for c in cases if math.isfinite(c.alpha)]
        ax_r.plot([c.alpha for c in fin], [c.final("h_over_g") for c in fin], "-", color=colour, lw=1, marker=marker,
                  ms=7, mfc="none", mec="none", label=name)
        ax_hg.plot([c.alpha for c in fin], [c.final("h") for c in fin], "-", color=colour, lw=1, label=f"{name}: h",
                   marker=marker, mfc="white", mec=colour)
        ax_hg.plot([c.alpha for c in fin], [c.final("g") for c in fin], ":", color=colour, lw=1.2, label=f"{name}: g",
                   marker="^", mfc="white", mec=colour)
        for c in cases:
            face = colour if c.closed else "white"
            hg_values.append((xpos(c.alpha), c.final("h_over_g"), colour))
            ax_r.plot(xpos(c.alpha), c.final("h_over_g"), marker, ms=7, mfc=face, mec=colour, mew=1.3, zorder=3)
            ax_hg.plot(xpos(c.alpha), c.final("h"), marker, ms=6, mfc=face, mec=colour, mew=1.2, zorder=3)
            ax_hg.plot(xpos(c.alpha), c.final("g"), "^", ms=6, mfc=face, mec=colour, mew=1.2, zorder=3)
            if c.status != COMPLETED:
                failed_any = True
                for ax, v in ((ax_r, c.final("h_over_g")), (ax_hg, c.final("h")), (ax_hg, c.final("g"))):
                    ax.plot(xpos(c.alpha), v, "x", color="C3", ms=9, zorder=4)
        inf = [c for c in cases if c.alpha == math.inf]
        if inf:
            ax_hg.axhline(inf[0].final("h"), color=colour, ls="--", lw=0.9, label=f"{name}: h at alpha = inf")
            ax_hg.axhline(inf[0].final("g"), color=colour, ls="-.", lw=0.9, label=f"{name}: g at alpha = inf")
    clip_outliers(ax_r, hg_values)
    step = max(1, math.ceil(len(ticks) / 14))
    for ax in (ax_r, ax_hg):
        shown = ticks[::step]
        ax.set_xticks(shown + ([x_inf] if has_inf else []), [f"{t:g}" for t in shown] + (["inf"] if has_inf else []))
        if has_inf:  # the axis is broken between the largest finite alpha and inf
            ax.axvspan(top + 0.35 * (x_inf - top), top + 0.65 * (x_inf - top), color="0.92", zorder=0)
        ax.set_xlabel("alpha = omega_ac / omega_el (-)")
        ax.grid(alpha=0.3)
    ax_r.set_ylabel("h / g (-)")
    ax_r.set_title("(a) furrow depth over span at the section", fontsize="medium")
    ax_hg.set_ylabel("length (um)")
    ax_hg.set_title("(b) depth h and span g; dashed, dash-dotted: their values at alpha = inf", fontsize="medium")
    extra = [Line2D([], [], ls="", marker="o", mfc="0.3", mec="0.3", label="furrow closed"),
             Line2D([], [], ls="", marker="o", mfc="white", mec="0.3", label="open")]
    if failed_any:
        extra.append(Line2D([], [], ls="", marker="x", color="C3", label="did not reach tau_end"))
    handles, labels = ax_r.get_legend_handles_labels()
    handles = [Line2D([], [], color=h.get_color(), marker=h.get_marker(), mfc="white", mec=h.get_color()) for h in handles]
    ax_r.legend(handles + extra, labels + [e.get_label() for e in extra], fontsize="small", loc="best")
    ax_hg.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2, frameon=False)
    fig.suptitle(f"{study.title}: the furrow against alpha at the last converged step (paper figure 9)")
    caption = ("(a) h/g and (b) h and g at the last converged step against alpha; filled markers where the furrow "
               "closed, hollow where it stayed open; alpha = inf at its own tick at the right (the grey band breaks the "
               "axis); in (b) the dashed (h) and dash-dotted (g) horizontal lines are the alpha = inf values (paper "
               "figure 9). A closed furrow has a small g, hence a large h/g: values beyond the axis are written at its "
               "top.")
    return fig, caption


PAPER_WINDOW = {3: (3.0, 6.0), 2: (4.0, 5.0)}
"""The paper's closed-alpha windows (its section 3.1 and figure 9): 3 to 6 in 3D, 4 to 5 in 2D."""


def window_rows(study: CaseSet) -> dict[str, list[Case]]:
    """Alpha sweeps by dimension and the other swept values (rows of the window map), each with two alphas or more."""
    others = [k for k in study.keys if k not in ("active.alpha", "active.rate_el", "geometry.dimension")]
    groups: dict[tuple, list[Case]] = {}
    for case in study.cases:
        if case.dimension is not None and not math.isnan(case.alpha) and case.status != MISSING:
            groups.setdefault((case.dimension, *(case.value(k) for k in others)), []).append(case)
    groups = {k: v for k, v in groups.items() if len({c.alpha for c in v}) > 1}

    def name(key: tuple) -> str:
        parts = [f"{study.short(k)} = {v}" for j, (k, v) in enumerate(zip(others, key[1:]))
                 if v != "" and len({g[j + 1] for g in groups}) > 1]
        return ", ".join([f"{key[0]}D", *parts])

    return {name(k): sorted(groups[k], key=lambda c: c.alpha) for k in groups}


def closed_window(cases: list[Case]) -> tuple[str, bool]:
    """The alphas at which the furrow closed, as ranges of the sweep ("3-6, 10"), and whether
    that is the paper's window: closed exactly at the swept alphas inside it, nowhere else."""
    closed = [math.isfinite(c.closure_tau) or c.closed for c in cases]
    runs, k = [], 0
    while k < len(cases):
        if not closed[k]:
            k += 1
            continue
        j = k
        while j + 1 < len(cases) and closed[j + 1]:
            j += 1
        a, b = alpha_text(cases[k].alpha), alpha_text(cases[j].alpha)
        runs.append(a if j == k else f"{a}-{b}")
        k = j + 1
    lo, hi = PAPER_WINDOW.get(cases[0].dimension, (math.nan, math.nan))
    paper = all(flag == (lo <= c.alpha <= hi) for c, flag in zip(cases, closed))
    return (", ".join(runs) if runs else "none"), paper


def figure_window(study: CaseSet) -> tuple[Figure, str]:
    """The closed-alpha window of every alpha sweep: one row per sweep, the paper's window shaded."""
    rows = window_rows(study)
    if not rows:
        raise MissingData("no alpha sweeps (cases alike but for active.alpha)")
    alphas = sorted({c.alpha for cs in rows.values() for c in cs})
    col = {a: j for j, a in enumerate(alphas)}
    names = list(rows)
    width = min(16.0, max(8.0, 3 + 0.55 * len(alphas) + 0.07 * max(map(len, names))))  # 8 in: the legend's row
    fig = Figure(figsize=(width, 2.8 + 0.34 * len(names)), layout="constrained")
    ax = fig.subplots()
    taus = [c.closure_tau for cs in rows.values() for c in cs if math.isfinite(c.closure_tau)]
    norm_lo, norm_hi = (min(taus), max(taus)) if taus else (0.0, 1.9)
    if norm_hi - norm_lo < 1e-9:
        norm_lo -= 0.1
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    norm = Normalize(norm_lo, norm_hi)
    colours = colormaps["viridis"]
    for i, name in enumerate(names):
        cases = rows[name]
        lo, hi = PAPER_WINDOW.get(cases[0].dimension, (math.nan, math.nan))
        inside = [col[a] for a in alphas if lo <= a <= hi]
        if inside:
            ax.add_patch(_band(min(inside) - 0.5, max(inside) + 0.5, i))
        for c in cases:
            x = col[c.alpha]
            if math.isfinite(c.closure_tau) or c.closed:
                ax.scatter(x, i, s=170, marker="s", color=colours(norm(c.closure_tau)) if math.isfinite(c.closure_tau)
                           else "0.2", edgecolors="k", linewidths=0.6, zorder=3)
            else:
                ax.scatter(x, i, s=170, marker="s", facecolors="white", edgecolors="0.45", linewidths=0.8, zorder=3)
            if c.status != COMPLETED:
                ax.scatter(x, i, s=60, marker="x", color="C3", zorder=4)
        text, paper = closed_window(cases)
        ax.text(len(alphas) - 0.3, i, f"  closed: {text}{'  (the paper)' if paper else ''}", va="center",
                fontsize="small", color="C2" if paper else "0.2")
    ax.set_yticks(range(len(names)), names, fontsize="small")
    ax.set_xticks(range(len(alphas)), [alpha_text(a) for a in alphas])
    ax.set_xlim(-0.6, len(alphas) + 3.2)
    ax.set_ylim(len(names) - 0.5, -0.5)
    ax.set_xlabel("alpha = omega_ac / omega_el (-)")
    ax.spines[["top", "right"]].set_visible(False)
    # a short label: a long one is cut off by a figure only a few rows high
    fig.colorbar(ScalarMappable(norm, colours), ax=ax, label="closure tau", shrink=0.9, pad=0.01)
    handles = [Line2D([], [], ls="", marker="s", ms=9, mfc=colours(0.7), mec="k", label="closed"),
               Line2D([], [], ls="", marker="s", ms=9, mfc="white", mec="0.45", label="open"),
               Line2D([], [], ls="", marker="x", ms=7, color="C3", label="did not reach tau_end"),
               Patch(color="C2", alpha=0.18, label="the paper's window (3D 3-6, 2D 4-5)")]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, fontsize="small", frameon=False)
    fig.suptitle(f"{study.title}: where the furrow closes")
    caption = ("Each row is an alpha sweep (its other settings on the left); a filled square where the furrow closed "
               "(its colour: the closure tau, where the flanks first meet), hollow where it stayed open, x where the run "
               "stopped early; green: "
               "the paper's closed window (3D: 3 <= alpha <= 6, 2D: 4 <= alpha <= 5). The text gives the closed alphas "
               "and says \"(the paper)\" where they are exactly the paper's window.")
    return fig, caption


def _band(x0: float, x1: float, row: int):
    from matplotlib.patches import Rectangle

    return Rectangle((x0, row - 0.5), x1 - x0, 1.0, color="C2", alpha=0.18, lw=0, zorder=1)


def window_table(study: CaseSet) -> str:
    """report.md's table of the closed windows, one line per alpha sweep."""
    rows = window_rows(study)
    if not rows:
        return ""
    lines = ["| alpha sweep | closed at alpha | the paper's window |", "|---|---|---|"]
    for name, cases in rows.items():
        text, paper = closed_window(cases)
        lo, hi = PAPER_WINDOW.get(cases[0].dimension, (math.nan, math.nan))
        lines.append(f"| {name} | {text} | {'yes' if paper else 'no'} ({lo:g}-{hi:g}) |")
    return "\n".join(lines)


