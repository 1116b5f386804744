"""Report: the paper's figures 5 to 10 and a summary table, drawn from result folders alone.

Owns reading a study folder (``study.yaml``, ``summary.csv`` with one row per case,
``cases/<id>/`` run folders) or a single run folder as a list of cases, choosing the cases
each figure needs, drawing the figures and writing ``report.md`` beside them. Several
folders (e.g. a 3D and a 2D alpha study) are merged into one report. The run folders are
read with :mod:`vfurrow_fenicsx.results` (``observables.csv``, ``run.json``,
``solution.xdmf`` + ``.h5`` through h5py, ``solution_structure.npy``) and the sections built
from them with ``model.sections``; nothing is recomputed with dolfinx.

One module each: ``cases`` (the cases and the reference case), ``drawing`` (what several
figures share), ``figures`` (sections, 2D against 3D, yolk sections, stress), ``alpha``
(figure 9 and the closed-alpha window), ``sweep`` (against any other swept key),
``closure_map`` (the map of rays in the activation plane), ``embryo`` (figure 5) and
``sensitivities`` (the tornado chart of sensitivities.csv); this module writes report.md.

Figures (PNG and PDF, each only when the folders hold its data; otherwise a log line and a
note in report.md):

- ``sections``: the final cross-section at ``output.cross_section_z`` of every case, one
  panel per case (paper figures 6 and 7): tissue coloured by region, yolk grey, the
  membrane trace dashed, closed furrows marked.
- ``section_2d_3d``: a 2D ring and a 3D section at the same alpha on one axes (figure 8).
- ``alpha``: h/g against alpha per dimension, filled markers where the furrow closed, alpha
  = inf at its own tick; h and g against alpha with the alpha = inf limits (figure 9).
- ``sweep``: h/g, h, g and the closure tau against each swept key but alpha (a line plot
  against a numeric key, its unit from the schema), a curve per set of the other swept values;
  closed, open, closed-then-stopped and failed cases marked apart.
- ``window``: where the furrow closes in each alpha sweep, against the paper's closed window.
- ``closure_map``: the rays of a closure-map study in the (omega_ac, omega_el) plane, or in the
  (apical tension, lateral stress) plane of a force-driven scene, one panel per model, 2D and 3D
  on the same axes: h/g along them, the closure boundary, why each ray ended, the paper's point
  and the schedule lines (strains); report.md gets each reading's window, or each force ray's end.
- ``yolk_sections``: where the material sections lie, their yolk areas and the distances
  between them against tau, for the reference case (figure 10).
- ``stress``: the circumferential Cauchy stress along the section for the cases that differ
  only in ``yolk.volume_fraction`` (section 3.2), and its change against f = 0.
- ``embryo_3d``: a ventral view and a cut-away at the section at tau = 0, about 1.2 and the
  last written time, coloured by region (figure 5), drawn with matplotlib's mplot3d
  (painter's algorithm over the apical quads; no OpenGL) for the reference case.
- ``sensitivities``: the tornado chart of a case's ``sensitivities.csv`` (the reference case's,
  else the first case that has one): (p/J) dJ/dp per key, a panel per observable, the rows that
  are not differentiable there hatched.

The reference case (figures 5 and 10) is ``--case`` when given, else the 3D case closest to
the paper's reference scene (alpha = 4, f = 0, yolk, membrane and ectodermal pushing on).
Figures name cases by their swept values with units (``CaseSet.case_title``), never by the hash
of a study case id.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ...logs import world_rank
from ...results import MissingData, number
from ...runs.statuses import COMPLETED, MISSING, STOPPED
from .alpha import closed_window, figure_alpha, figure_window, window_table
from .cases import Case, CaseSet, ReportError, load_cases, reference_case
from .closure_map import figure_closure_map, force_map_table, map_table
from .drawing import DPI
from .embryo import figure_embryo
from .figures import figure_2d_3d, figure_sections, figure_stress, figure_yolk
from .sensitivities import figure_sensitivities
from .sweep import figure_sweep

__all__ = ["Case", "CaseSet", "ReportError", "closed_window", "load_cases", "reference_case", "summary_table",
           "write_report"]

logger = logging.getLogger(__name__)



# --------------------------------------------------------------------------- report.md
def _cell(v: float, fmt: str) -> str:
    return format(v, fmt) if math.isfinite(v) else "-"


def summary_table(study: CaseSet, out: Path) -> str:
    """The markdown table: case, swept keys, status, h, g, h/g, closed, closure tau, the first unstable tau
    (a saddle), yolk pressure, wall time."""
    head = ["case", *study.keys, "status", "h (um)", "g (um)", "h/g", "closed", "closure tau", "unstable from (tau)",
            "yolk pressure (Pa)", "wall time (s)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in study.cases:
        link = os.path.relpath(c.folder, out) if c.folder.exists() else None
        name = f"[{c.id}]({link})" if link else c.id
        closed = c.final("furrow_closed")
        lines.append("| " + " | ".join([
            name, *[c.value(k) for k in study.keys], c.status_text,
            _cell(c.final("h"), ".1f"), _cell(c.final("g"), ".1f"), _cell(c.final("h_over_g"), ".3f"),
            ("yes" if closed > 0 else "no") if math.isfinite(closed) else "-",
            _cell(c.closure_tau, ".3g"), _cell(c.unstable_tau, ".3g"), _cell(c.final("yolk_pressure"), ".1f"),
            _cell(number(c.row.get("wall_time")), ".1f")]) + " |")
    stopped = [c for c in study.cases if c.status == STOPPED and c.row.get("reason")]
    if stopped:
        lines += ["", "Cases stopped at the model's limit (not a failure):", ""] + [
            f"- {c.id}: {c.row['reason']}" for c in stopped]
    failed = [c for c in study.cases if c.status not in (COMPLETED, STOPPED, MISSING) and c.row.get("reason")]
    if failed:
        lines += ["", "Cases that did not complete:", ""] + [f"- {c.id}: {c.row['reason']}" for c in failed]
    return "\n".join(lines)



FIGURES: list[tuple[str, str, Callable]] = [
    ("sections", "Final cross-sections", lambda s, ref: figure_sections(s)),
    ("section_2d_3d", "2D against 3D", lambda s, ref: figure_2d_3d(s)),
    ("alpha", "The furrow against alpha", lambda s, ref: figure_alpha(s)),
    ("sweep", "The furrow against the swept keys", lambda s, ref: figure_sweep(s)),
    ("window", "Where the furrow closes", lambda s, ref: figure_window(s)),
    ("closure_map", "The closure map", lambda s, ref: figure_closure_map(s)),
    ("yolk_sections", "Yolk flow along the body", lambda s, ref: figure_yolk(ref, s.case_title(ref))),
    ("stress", "Circumferential stress and the yolk volume", lambda s, ref: figure_stress(s)),
    ("embryo_3d", "The embryo in 3D", lambda s, ref: figure_embryo(ref, s.case_title(ref))),
    ("sensitivities", "Sensitivities", figure_sensitivities),
]


def _save(fig: Figure, out: Path, stem: str) -> list[Path]:
    FigureCanvasAgg(fig)
    paths = [out / f"{stem}.png", out / f"{stem}.pdf"]
    for path in paths:
        fig.savefig(path, dpi=DPI)
    return paths


def write_report(folders: list[str | Path], output: str | Path | None = None, case: str | None = None,
                 comm=None) -> list[Path]:
    """Draw the figures the folders have data for and write report.md; returns the files written.

    ``output`` defaults to ``<first folder>/report``. Checks the folders on every rank (so all
    raise :class:`ReportError` alike); only rank 0 draws, other ranks return [].
    """
    study = load_cases(list(folders))
    ref = reference_case(study, case)
    if (comm.rank if comm is not None else world_rank()) != 0:
        return []
    out = Path(output) if output is not None else study.sources[0] / "report"
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    written: list[Path] = []
    parts, skipped = [], []
    for stem, heading, draw in FIGURES:
        t0 = time.perf_counter()
        try:
            fig, caption = draw(study, ref)
        except MissingData as why:
            logger.info("%s skipped: %s", stem, why)
            skipped.append(f"- {heading} (`{stem}`): {why}")
            continue
        except (OSError, KeyError) as err:  # a solution.h5 still being written, or cut short
            logger.warning("%s skipped: a file could not be read (%s: %s)", stem, type(err).__name__, err)
            skipped.append(f"- {heading} (`{stem}`): a file could not be read ({type(err).__name__}: {err})")
            continue
        paths = _save(fig, out, stem)
        written += paths
        logger.info("%s drawn in %.1f s", stem, time.perf_counter() - t0)
        parts.append(f"### {heading}\n\n![{heading}]({stem}.png)\n\n{caption}\n\n[{stem}.pdf]({stem}.pdf)\n")
    sources = ", ".join(f"`{s}`" for s in study.sources)
    text = [f"# Report: {study.title}", "",
            f"From {sources}: {len(study.cases)} case{'s' if len(study.cases) != 1 else ''}; the reference case for "
            f"the per-case figures is `{ref.id}`. Final values are at the last converged step.", "",
            "## Cases", "", summary_table(study, out), ""]
    windows = window_table(study)
    if windows:
        text += ["## Closed-alpha windows", "", windows, ""]
    readings = map_table(study)
    if readings:
        text += ["## The closure map: the window of each schedule reading", "",
                 "Read off the map: the alphas whose ray has closed when it crosses the reading's line "
                 "(fixed rate_ac: omega_ac = 1.14; fixed sum: omega_ac + omega_el = 1.425; fixed rate_el: "
                 "omega_el = 0.285, each the paper's tau 1.9 at alpha = 4).", "", readings, ""]
    force_rays = force_map_table(study)
    if force_rays:
        text += ["## The closure map in the plane of the forces", "",
                 "Each ray of the (apical tension, lateral stress) plane: its forces per unit tau, where it closed "
                 "(the forces at the located closure) or ended and why, and h/g at its end.", "", force_rays, ""]
    text += ["## Figures", "", *parts]
    if skipped:
        text += ["## Figures not drawn", "", *skipped, ""]
    path = out / "report.md"
    path.write_text("\n".join(text))
    written.append(path)
    logger.info("report of %d case(s) in %.1f s", len(study.cases), time.perf_counter() - start)
    return written

