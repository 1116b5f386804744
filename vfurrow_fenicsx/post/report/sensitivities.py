"""The sensitivities' tornado chart: which scene keys move each observable most, from sensitivities.csv.

Owns choosing the cases whose folders hold a ``sensitivities.csv`` (``sensitivity`` wrote it)
and drawing them: one panel per observable, one bar per key, the normalised sensitivity
(p / J) dJ/dp (the percentage change of J per percent of p), sorted by its size (a key at p = 0, which has
no relative change, is labelled with its raw dJ/dp); a hatched bar
is a row the sensitivity itself says is not differentiable there (its note in the caption), and a
row without a number (a key whose step leaves its range, a run that stopped short) is named in the
caption with its note. The caption says how the rows were computed: by the adjoint, by differences
of full runs (a key that moves the reference body), or directly along each key's tangent.
One case's chart (the reference case when it has the file, else the first that does), so the
bars are one state's.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from ...results import MissingData, SensitivityRow, read_sensitivities
from ...runs.columns import CLOSURE_TAU, DIRECT_METHOD, FULL_RUN_METHOD
from .cases import Case, CaseSet

OBSERVABLE_TITLES = {"h": "h (depth)", "g": "g (opening)", "h_over_g": "h/g", "yolk_pressure": "yolk pressure",
                     CLOSURE_TAU: "closure tau"}


def _chosen(study: CaseSet, ref: Case) -> tuple[Case, list[SensitivityRow]]:
    for case in [ref, *(c for c in study.cases if c is not ref)]:
        try:
            return case, read_sensitivities(case.folder)
        except MissingData:
            continue
    raise MissingData("no case has a sensitivities.csv (run `sensitivity RUN_FOLDER` first)")


def figure_sensitivities(study: CaseSet, ref: Case) -> tuple[Figure, str]:
    """The tornado chart of one case's sensitivities: a panel per observable."""
    case, rows = _chosen(study, ref)
    observables = list(dict.fromkeys(r.observable for r in rows))
    fig = Figure(figsize=(4.2 * len(observables) + 1.5, 0.45 * len({r.key for r in rows}) + 2.4), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(observables), squeeze=False)[0])
    notes: dict[str, str] = {}
    for ax, name in zip(axes, observables):
        mine = sorted((r for r in rows if r.observable == name and math.isfinite(r.normalised)),
                      key=lambda r: abs(r.normalised))
        y = np.arange(len(mine))
        values = [r.normalised for r in mine]
        colours = ["C0" if v >= 0 else "C3" for v in values]
        bars = ax.barh(y, values, color=colours, edgecolor="k", linewidth=0.5)
        for bar, r in zip(bars, mine):
            if not r.differentiable:
                bar.set_hatch("///")
                bar.set_alpha(0.55)
                notes.setdefault(r.note, r.key)
        for k, r in enumerate(mine):
            if r.value == 0 and r.dJ_dp != 0:  # no relative change of p at p = 0: the raw derivative instead
                ax.annotate(f"p = 0: dJ/dp = {r.dJ_dp:.3g}", (0, k), xytext=(4, 0), textcoords="offset points",
                            va="center", fontsize="x-small", color="0.25")
        ax.set_yticks(y, [r.key for r in mine], fontsize="small")
        if not mine:  # every row of the panel without a relative number: the caption lists them
            ax.text(0.5, 0.5, "no relative number\n(see the caption)", ha="center", va="center",
                    transform=ax.transAxes, color="0.35")
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("(p / J) dJ/dp (-)")
        tau = mine[0].tau if mine else math.nan
        if name == CLOSURE_TAU:  # the run's, not a step's: the located tau, its slope taken just before it
            located = mine[0].observable_value if mine else math.nan
            ax.set_title(f"{OBSERVABLE_TITLES[name]} {located:.4g} (slope at tau {tau:.4g})", fontsize="medium")
        else:
            ax.set_title(f"{OBSERVABLE_TITLES.get(name, name)} at tau {tau:.3g}", fontsize="medium")
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"Sensitivities of {study.case_title(case)}")
    caption = ("Each bar is the normalised sensitivity (p/J) dJ/dp of the panel's observable to one scene key at the "
               "step `sensitivity` was taken (blue: J grows with p, red: it falls), by one adjoint solve per "
               "observable (docs/sensitivities.md); a 1 % change of p moves J by about the bar's value in %.")
    by_runs = sorted({r.key for r in rows if r.method == FULL_RUN_METHOD})
    if by_runs:
        caption += (f" {', '.join(by_runs)}: no shape derivative, the central difference of two full runs each "
                    "(p +- 1e-4 p).")
    direct = list(dict.fromkeys(r.observable for r in rows if r.method == DIRECT_METHOD))
    if direct:
        caption += f" {', '.join(direct)}: directly, one tangent of the state per key."
    missing: dict[tuple[str, str], list[str]] = {}
    for r in rows:
        if not math.isfinite(r.dJ_dp):
            missing.setdefault((r.key, r.note or "none given"), []).append(r.observable)
    if missing:
        caption += " No number: " + "; ".join(f"{key} ({', '.join(names)}): {note}"
                                              for (key, note), names in missing.items()) + "."
    at_zero = [r for r in rows if math.isfinite(r.dJ_dp) and r.value != 0 and not math.isfinite(r.normalised)]
    if at_zero:
        caption += " At J = 0 (no relative change), no bar: " + "; ".join(
            f"{r.key} ({r.observable}): dJ/dp = {r.dJ_dp:.3g}" for r in at_zero) + "."
    if CLOSURE_TAU in observables:
        caption += (" The closure tau's, by the implicit function of the flanks' gap to the mirror plane, are taken at "
                    "the open end of its closure bracket (the tau in the panel's title).")
    if notes:
        caption += " Hatched: not differentiable there (" + "; ".join(
            f"{key} and others: {note}" for note, key in notes.items()) + ")."
    return fig, caption
