"""Benchmark: speed against accuracy (issue 8, section 1; docs/accuracy.md).

Runs the studies ``configs/studies/accuracy_*.yaml`` and ``presets_*.yaml`` through the study
runner (each as ``python -m vfurrow_fenicsx study FILE --output DIR --jobs J --resume -q``; the
presets one case at a time, on their studies' ranks), then reads every
case folder and prints, per study, one row per case: the setting, status, dofs, wall time,
peak memory, Newton iterations, and the errors of h, g, h/g, the closure tau, the yolk section
areas and the final apical section against the study's reference.

The reference of a study is its refinement family: the cases that change only ``mesh.size``
(at one degree, one layer, default quadrature). For h, g and h/g the converged value is the
Richardson extrapolation f(s) = f0 + C s^p through the three finest sizes (the fitted order p
is printed; when the three are not monotone the finest value is used and its spread given);
the closure tau, the yolk areas and the apical section are compared with the finest case.
Errors are relative (%), except the closure tau (absolute, in tau) and the apical section
(the largest distance of a case's apical section points from the finest case's apical curve,
um, measured in the section plane).

    .venv/bin/python bench/accuracy.py                       # run all, then the tables
    .venv/bin/python bench/accuracy.py --only 2d,2d_thickness
    .venv/bin/python bench/accuracy.py --table-only --markdown /tmp/acc.md --figure docs/figures/accuracy_pareto.png
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): run as a script from bench/,
# the package __init__ does not run and dolfinx then fails to find libmpi (bench/README.md).
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import argparse
import csv
import math
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from vfurrow_fenicsx.model.sections import SectionError, closed_order
from vfurrow_fenicsx.results import ResultsError, read_record, read_solution
from vfurrow_fenicsx.runs.statuses import COMPLETED

ROOT = Path(__file__).resolve().parent.parent
STUDIES = ("3d", "2d", "3d_circumferential", "3d_presets", "3d_graded", "2d_graded", "3d_thickness", "2d_thickness",
           "presets_3d", "presets_2d")
# a study measured against another's finest family (3D: the circumferential refinement, the
# cheapest way to the finest one-layer Q1; see accuracy_3d_circumferential.yaml)
REFERENCE_FROM = {"3d": "3d_circumferential", "3d_presets": "3d_circumferential", "presets_3d": "3d_circumferential",
                  "3d_graded": "3d_circumferential", "presets_2d": "2d", "2d_graded": "2d"}


def stem(name: str) -> str:
    """The study file's stem (configs/studies/<stem>.yaml) and its folder's name."""
    return name if name.startswith("presets_") else f"accuracy_{name}"
EXTRAPOLATED = ("h", "g", "h_over_g")
# how each study's refinement family is recognised (the keys its cases may change) and spaced
FAMILIES = {
    "size": ({"mesh.size", "mesh.degree"}, lambda c: c.size),
    "circumferential": ({"mesh.size_circumferential"}, lambda c: c.scene_mesh("size_circumferential")),
    "layers": ({"mesh.layers", "mesh.degree"}, lambda c: 1.0 / c.layers),  # Q1 only, in the layer thickness
}


# keys that change the model, not its discretisation: their cases are measured against the
# reference too (what the simplification changes) but kept off the Pareto plot
MODEL_KEYS = {"geometry.border_width", "yolk.enabled", "vitelline.enabled", "vitelline.closure"}


def family_of(study: str) -> str:
    return "layers" if study.endswith("_thickness") else "circumferential" if study.endswith("_circumferential") else "size"


@dataclass
class Case:
    """One case folder with its summary row."""

    row: dict[str, str]
    keys: list[str]
    folder: Path
    record: dict = field(default_factory=dict)

    @property
    def setting(self) -> str:
        own = [f"{k.removeprefix('mesh.').removeprefix('geometry.')}={self.row[k]}" for k in self.keys
               if self.row.get(k, "") != ""]
        return " ".join(own) or "(the base scene)"

    def own(self) -> set[str]:
        return {k for k in self.keys if self.row.get(k, "") != ""}

    def number(self, name: str) -> float:
        try:
            return float(self.row.get(name, "") or "nan")
        except ValueError:
            return math.nan

    @property
    def completed(self) -> bool:
        return self.row.get("status") == COMPLETED

    def scene_mesh(self, key: str, default: float = math.nan) -> float:
        """A ``mesh`` key of the case's resolved scene (run.json)."""
        value = self.record.get("scene", {}).get("mesh", {}).get(key)
        return float(value) if value is not None else default

    @property
    def size(self) -> float:
        return self.scene_mesh("size")

    @property
    def layers(self) -> int:
        return int(self.scene_mesh("layers", 1))

    @property
    def degree(self) -> int:
        return int(self.scene_mesh("degree", 1))

    def apical_curve(self) -> np.ndarray | None:
        """The final apical section, closed round (a half or quarter body mirrored), in the section plane."""
        try:
            sol = read_solution(self.folder)
            scene = self.record["scene"]
            times = sol.times()
            sec = sol.section(scene, "apical", len(times) - 1)
        except (ResultsError, SectionError, KeyError, OSError, ValueError):
            return None
        closed = closed_order(sec, mirror=scene["geometry"]["symmetry"] != "full")
        return closed.x[:, :2]


def read_cases(out: Path) -> tuple[list[str], list[Case]]:
    with open(out / "summary.csv", newline="") as f:
        reader = csv.DictReader(f)
        columns = list(reader.fieldnames or [])
        rows = list(reader)
    keys = columns[2:columns.index("status")]
    cases = [Case(r, keys, out / r["folder"]) for r in rows]
    for c in cases:
        c.record = read_record(c.folder)
    return keys, cases


def richardson(sizes: np.ndarray, values: np.ndarray) -> tuple[float, float, float]:
    """(f0, p, spread) from the three finest (size, value) pairs: f = f0 + C s^p.

    Non-monotone values (or an order outside 0.3..8) give the finest value, p = nan, and the
    spread of the three as its uncertainty."""
    k = np.argsort(sizes)[:3]
    s, f = sizes[k][::-1], values[k][::-1]  # coarse to fine
    spread = float(np.ptp(f))
    d1, d2 = f[0] - f[1], f[1] - f[2]
    if d1 * d2 <= 0 or abs(d2) < 1e-14:
        return float(f[-1]), math.nan, spread
    ratio = d1 / d2

    def g(p):
        return (s[0] ** p - s[1] ** p) / (s[1] ** p - s[2] ** p) - ratio

    try:
        p = brentq(g, 0.3, 8.0)
    except ValueError:
        return float(f[-1]), math.nan, spread
    C = d2 / (s[1] ** p - s[2] ** p)
    return float(f[2] - C * s[2] ** p), float(p), spread


@dataclass
class Reference:
    family: list[Case]
    finest: Case
    values: dict[str, tuple[float, float, float]]  # name -> (f0, p, spread)
    curve: np.ndarray | None


def reference_of(cases: list[Case], kind: str = "size") -> Reference | None:
    """The family of ``kind`` (FAMILIES) at the degree of its finest case (through the
    thickness: Q1 over mesh.layers, extrapolated in the layer thickness 1 / layers)."""
    keys, spacing = FAMILIES[kind]
    family = [c for c in cases if c.completed and c.own() <= keys]
    if kind == "layers":
        family = [c for c in family if c.degree == 1]
    if not family:
        return None
    finest = min(family, key=spacing)
    family = sorted((c for c in family if c.degree == finest.degree), key=lambda c: -spacing(c))
    sizes = np.array([spacing(c) for c in family])
    values = {}
    for name in EXTRAPOLATED:
        f = np.array([c.number(name) for c in family])
        values[name] = richardson(sizes, f) if len(family) >= 3 else (float(f[-1]), math.nan, float(np.ptp(f)))
    return Reference(family, finest, values, finest.apical_curve())


def shape_error(curve: np.ndarray | None, ref: np.ndarray | None) -> float:
    """Largest distance (um) of the curve's points from the reference polyline (densified)."""
    if curve is None or ref is None:
        return math.nan
    t = np.linspace(0.0, 1.0, 20, endpoint=False)
    seg = ref[:-1, None, :] + (ref[1:] - ref[:-1])[:, None, :] * t[None, :, None]
    dense = np.vstack([seg.reshape(-1, 2), ref[-1:]])
    return float(cKDTree(dense).query(curve)[0].max())


def _rel(value: float, ref: float) -> float:
    return 100.0 * (value - ref) / ref if math.isfinite(value) and ref else math.nan


def errors(case: Case, ref: Reference) -> dict[str, float]:
    out = {name: _rel(case.number(name), ref.values[name][0]) for name in EXTRAPOLATED}
    ct, rt = case.number("closure_tau"), ref.finest.number("closure_tau")
    out["closure_tau"] = (ct - rt if math.isfinite(ct) and math.isfinite(rt)
                          else 0.0 if not math.isfinite(ct) and not math.isfinite(rt) else math.inf)
    areas = [k for k in ref.finest.row if k.startswith("yolk_area_")]
    rel = [abs(_rel(case.number(k), ref.finest.number(k))) for k in areas]
    out["yolk_area"] = max(rel) if rel and all(math.isfinite(r) for r in rel) else math.nan
    out["apical_um"] = shape_error(case.apical_curve(), ref.curve)
    return out


def _f(v: float, fmt: str = "{:+.2f}") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float) and math.isinf(v):
        return "closes/not"
    return fmt.format(v)


HEAD = ("setting", "status", "dofs", "wall s", "MiB", "newton", "h", "g", "h/g", "err h %", "err g %", "err h/g %",
        "closure tau", "d closure", "yolk area %", "apical um")


def table(name: str, cases: list[Case], ref: Reference | None, ref_study: str) -> tuple[list[str], list[dict]]:
    lines = [f"### {stem(name)}", ""]
    data = []
    if ref is None:
        return lines + ["(no completed refinement family: no reference)", ""], data
    if ref_study != name:
        lines.append(f"Measured against the reference of {stem(ref_study)}:")
    if family_of(ref_study) == "layers":
        fam = ", ".join(f"{c.layers}" for c in ref.family)
        lines.append(f"Reference: Q1 over mesh.layers {fam} (extrapolated in 1/layers); finest {ref.finest.setting}.")
    elif family_of(ref_study) == "circumferential":
        fam = ", ".join(f"{c.scene_mesh('size_circumferential'):g}" for c in ref.family)
        lines.append(f"Reference: mesh.size_circumferential {fam} um; finest {ref.finest.setting}.")
    else:
        fam = ", ".join(f"{c.size:g}" for c in ref.family)
        lines.append(f"Reference: Q{ref.finest.degree} family over mesh.size {fam} um; finest {ref.finest.setting}.")
    for n, (f0, p, spread) in ref.values.items():
        how = (f"Richardson f0 = {f0:.4g} (order p = {p:.2f})" if math.isfinite(p)
               else f"finest {f0:.4g} (only {len(ref.family)} levels)" if len(ref.family) < 3
               else f"finest {f0:.4g} (the three finest not monotone)")
        lines.append(f"- {n}: {how}; spread of the three finest {spread:.3g}")
    lines += ["", "| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    for c in cases:
        e = errors(c, ref) if c.completed else {}
        status = c.row.get("status", "")
        if not c.completed:
            status += f" at tau {c.number('tau_reached'):.3g}: {' '.join(c.row.get('reason', '').split()[:6])}"
        cells = [c.setting, status, c.row.get("dofs", ""), _f(c.number("wall_time"), "{:.1f}"),
                 _f(c.number("peak_memory_mb"), "{:.0f}"), c.row.get("newton_iterations", ""),
                 _f(c.number("h"), "{:.3f}"), _f(c.number("g"), "{:.3f}"), _f(c.number("h_over_g"), "{:.4f}"),
                 _f(e.get("h", math.nan)), _f(e.get("g", math.nan)), _f(e.get("h_over_g", math.nan)),
                 c.row.get("closure_tau", "") or "-", _f(e.get("closure_tau", math.nan), "{:+.3g}"),
                 _f(e.get("yolk_area", math.nan), "{:.2f}"), _f(e.get("apical_um", math.nan), "{:.2f}")]
        lines.append("| " + " | ".join(cells) + " |")
        data.append(dict(case=c, errors=e))
    return lines + [""], data


def pareto_figure(per_study: dict[str, list[dict]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # studies on one reference; the graded meshes against the uniform ones
    panels = {"3d": ("3d", "3d_circumferential", "3d_presets", "3d_graded"), "2d": ("2d", "2d_graded")}
    shown = [n for n, studies in panels.items() if any(per_study.get(s) for s in studies)]
    if not shown:
        return
    # top row: against the wall time; bottom row: against the dofs (what a graded mesh saves)
    fig, axes = plt.subplots(2, len(shown), figsize=(8 * len(shown), 13), squeeze=False)
    for (ax, name), cost in [(a, c) for row, c in zip(axes, ("wall_time", "dofs")) for a in zip(row, shown)]:
        pts = []
        colours = dict(zip(panels[name], ("tab:blue", "tab:green", "tab:orange", "tab:purple")))
        for study in panels[name]:
            for d in per_study.get(study, []):
                c, e = d["case"], d["errors"]
                err, wall = abs(e.get("h_over_g", math.nan)), c.number(cost)
                if c.own() & MODEL_KEYS or not (math.isfinite(err) and math.isfinite(wall)) or err == 0:
                    continue  # a model change, a failed case, or the reference itself
                pts.append((wall, err, c.setting, study))
        pts.sort()
        front, best = [], math.inf
        for w, err, label, _ in pts:
            if err < best:
                front.append((w, err, label))
                best = err
        for study in panels[name]:
            mine = [p for p in pts if p[3] == study]
            if mine:
                ax.loglog([p[0] for p in mine], [p[1] for p in mine], "o", color=colours[study], ms=5,
                          label=stem(study))
        ax.loglog([p[0] for p in front], [p[1] for p in front], "-", color="tab:red", lw=1, label="Pareto front")
        # the front's points numbered, their settings in a key in the empty lower left (the front runs
        # from upper left to lower right): settings written beside close points overlapped
        key = []
        for k, (w, err, label) in enumerate(front, start=1):
            ax.annotate(str(k), (w, err), fontsize=8, xytext=(-9, 4) if k % 2 else (5, -11),
                        textcoords="offset points", color="tab:red")
            key.append(f"{k:>2}  " + label.replace("size_circumferential", "circ").replace("size_axial", "axial")
                       .replace("vitelline.method=penalty", "pen").replace("load.steps", "steps")
                       .replace("size_dorsal", "dorsal"))
        if key:
            ax.text(0.02, 0.02, "Pareto front\n" + "\n".join(key), transform=ax.transAxes, fontsize=7.5,
                    family="monospace", va="bottom", ha="left",
                    bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "lw": 0.6})
        for level in (1.0, 5.0):
            ax.axhline(level, color="0.6", lw=0.7, ls="--")
        ax.set_xlabel("wall time of the case (s, 1 rank, on the loaded 2-core machine: ratios, not absolutes)"
                      if cost == "wall_time" else "displacement dofs of the simulated body")
        ax.set_ylabel("|error of h/g| against the converged reference (%)")
        ax.set_title(f"{name.upper()}: error of h/g at tau 1.9 against cost ({' + '.join(panels[name])})", fontsize=9)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def run(name: str, out: Path, jobs: int) -> None:
    if name.startswith("presets_"):
        jobs = 1  # timed on the study's ranks (2 in 3D), one case at a time
    cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", str(ROOT / "configs" / "studies" / f"{stem(name)}.yaml"),
           "--output", str(out), "--jobs", str(jobs), "--resume", "-q"]
    print("$", " ".join(cmd), flush=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=False)
    print(f"{stem(name)}: {time.perf_counter() - t0:.0f} s", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default=",".join(STUDIES), help=f"comma-separated, from {', '.join(STUDIES)}")
    ap.add_argument("--output", default=str(ROOT / "results" / "accuracy"), help="folder of the study folders")
    ap.add_argument("--jobs", type=int, default=2, help="cases side by side (each 1 rank)")
    ap.add_argument("--table-only", action="store_true", help="only read the folders already run")
    ap.add_argument("--markdown", help="also write the tables to this file")
    ap.add_argument("--figure", help="write the Pareto plot (error of h/g against wall time) to this PNG")
    args = ap.parse_args()
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        ap.error(f"--only: unknown {', '.join(unknown)}; choose from {', '.join(STUDIES)}")
    print(f"machine: {platform.node()}, nproc {os.cpu_count()}, load {os.getloadavg()[0]:.2f}", flush=True)
    lines, per_study = [], {}
    if not args.table_only:
        for name in names:
            run(name, Path(args.output) / stem(name), args.jobs)
    cases_of = {}
    for name in STUDIES:
        out = Path(args.output) / stem(name)
        if (out / "summary.csv").is_file():
            cases_of[name] = read_cases(out)[1]
        elif name in names:
            print(f"{stem(name)}: no summary.csv in {out}", file=sys.stderr)
    for name in names:
        if name not in cases_of:
            continue
        ref_study = REFERENCE_FROM.get(name, name)
        ref = reference_of(cases_of[ref_study], family_of(ref_study)) if ref_study in cases_of else None
        if ref is None:
            ref_study, ref = name, reference_of(cases_of[name], family_of(name))
        part, data = table(name, cases_of[name], ref, ref_study)
        lines += part
        per_study[name] = data
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n")
    if args.figure:
        pareto_figure(per_study, Path(args.figure))
    return 0


if __name__ == "__main__":
    sys.exit(main())
