"""Report figure against any swept key: h/g, h, g and the closure tau of the cases, one row per key.

Owns the sweeps of a case set along each swept key other than alpha (alpha has the paper's
figure 9 and the window map, ``alpha``): cases alike but for that key, grouped into curves by
the dimension and the other swept keys' values. A numeric key is a line plot against its value
(its unit from the schema), another (a preset, a method, true / false) the values side by side.
"""

from __future__ import annotations

import math

from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ...config import unit_of
from ...results import MissingData, number
from ...runs.statuses import COMPLETED, FAILED, MISSING, STOPPED
from .cases import Case, CaseSet

#: keys drawn elsewhere or that go with another: alpha (figure 9), its derived rate, the dimension (a curve each)
NOT_SWEPT_HERE = ("active.alpha", "active.rate_el", "geometry.dimension")
MAX_KEYS = 4
PANELS = (("h_over_g", "h / g (-)", "h/g"), ("h", "depth h (um)", "h"), ("g", "span g (um)", "g"),
          ("closure_tau", "closure tau (-)", "closure tau"))


def sweeps(study: CaseSet) -> dict[str, dict[str, list[Case]]]:
    """Swept key -> curve name -> its cases by increasing value: the cases alike in every other
    swept key (and dimension), two values of the key or more."""
    out: dict[str, dict[str, list[Case]]] = {}
    for key in [k for k in study.keys if k not in NOT_SWEPT_HERE]:
        others = [k for k in study.keys if k not in (key, "active.rate_el")]
        groups: dict[tuple, list[Case]] = {}
        for case in study.cases:
            if case.value(key) == "" or case.status == MISSING:
                continue
            groups.setdefault(tuple(case.value(k) for k in others), []).append(case)
        groups = {g: cs for g, cs in groups.items() if len({c.value(key) for c in cs}) > 1}
        if not groups:
            continue

        def name(group: tuple, others=others, groups=groups) -> str:
            parts = [study.setting_text(k, v) if k != "geometry.dimension" else f"{v}D"
                     for j, (k, v) in enumerate(zip(others, group)) if len({g[j] for g in groups}) > 1]
            return ", ".join(parts) or "every case"

        numeric = all(math.isfinite(number(c.value(key))) for cs in groups.values() for c in cs)
        order = (lambda c, key=key: number(c.value(key))) if numeric else (lambda c, key=key: c.value(key))
        out[key] = {name(g): sorted(cs, key=order) for g, cs in groups.items()}
    return out


def _value(case: Case, name: str) -> float:
    return case.closure_tau if name == "closure_tau" else case.final(name)


def figure_sweep(study: CaseSet) -> tuple[Figure, str]:
    """h/g, h, g and the closure tau against each swept key but alpha, filled where the furrow closed."""
    found = sweeps(study)
    if not found:
        raise MissingData("no swept key other than alpha with two values or more among cases alike in the others")
    keys = list(found)[:MAX_KEYS]
    fig = Figure(figsize=(16, 3.9 * len(keys) + 1.1), layout="constrained")
    axes = fig.subplots(len(keys), len(PANELS), squeeze=False)
    marks = set()
    for row, key in enumerate(keys):
        unit = unit_of(key)
        values = sorted({c.value(key) for cs in found[key].values() for c in cs},
                        key=lambda v: (number(v), v))
        numeric = all(math.isfinite(number(v)) for v in values)
        where = number if numeric else values.index
        shown = ", ".join(values) + (f" {unit}" if unit not in ("", "-") else "")
        axis = f"{key} ({unit or '-'})"
        for col, (name, label, short) in enumerate(PANELS):
            ax = axes[row, col]
            for k, (curve, cases) in enumerate(found[key].items()):
                colour = f"C{k % 10}"
                x = [where(c.value(key)) for c in cases]
                y = [_value(c, name) for c in cases]
                ax.plot(x, y, "-" if numeric else ":", color=colour, lw=1.1, label=curve)
                for c, xi, yi in zip(cases, x, y):
                    if not math.isfinite(yi):
                        continue
                    stopped = c.status == STOPPED
                    marker = "D" if stopped else "o"
                    ax.plot(xi, yi, marker, ms=7, mfc=colour if c.closed else "white", mec=colour, mew=1.3, zorder=3)
                    marks.add("closed" if c.closed else "open")
                    if stopped:
                        marks.add("closed, then stopped" if math.isfinite(c.closure_tau) else STOPPED)
                    elif c.status != COMPLETED:
                        ax.plot(xi, yi, "x", color="C3", ms=9, zorder=4)
                        marks.add(FAILED)
            if not any(math.isfinite(_value(c, name)) for cs in found[key].values() for c in cs):
                ax.text(0.5, 0.5, "no case closed" if name == "closure_tau" else f"no {short}",
                        transform=ax.transAxes, ha="center", va="center", color="0.4")
                ax.set_yticks([])
                if numeric:
                    ax.set_xlim(number(values[0]), number(values[-1]))
            if not numeric:
                ax.set_xticks(range(len(values)), values)
            ax.set_xlabel(axis)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            ax.set_title(f"{short} against {study.short(key)} = {shown}", fontsize="medium")
        if len(found[key]) > 1:
            axes[row, 0].legend(fontsize="small", loc="best")
    handles = [Line2D([], [], ls="", marker="o", mfc="0.3", mec="0.3", label="furrow closed"),
               Line2D([], [], ls="", marker="o", mfc="white", mec="0.3", label="open")]
    if "closed, then stopped" in marks:
        handles.append(Line2D([], [], ls="", marker="D", mfc="0.3", mec="0.3",
                              label="closed, then stopped at the model's limit"))
    if STOPPED in marks:
        handles.append(Line2D([], [], ls="", marker="D", mfc="white", mec="0.3", label="stopped at the model's limit"))
    if FAILED in marks:
        handles.append(Line2D([], [], ls="", marker="x", color="C3", label="failed (did not reach tau_end)"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small", frameon=False)
    fig.suptitle(f"{study.title}: the furrow against {', '.join(keys)} at the last converged step")
    caption = (f"h/g, the depth h, the span g and the closure tau (where the flanks first met) at the last converged "
               f"step against {', '.join(f'`{k}`' for k in keys)}, one row per swept key, a curve per set of the "
               "other swept values; filled markers where the furrow closed, hollow where it stayed open, diamonds "
               "where the run stopped at the model's limit (filled: closed, then stopped), x where it failed.")
    return fig, caption
