"""How converged the 3D continuum reference is, and every preset against it (issue 22, part 4).

The reference (bench/README.md, section 13b) is configs/alpha4.yaml (the quarter body, alpha 4)
with the 2D continuum's basal cortex (material.basal_tension 960 Pa um = 0.03 E T), the
exponential wedge and an 8 um border, on Q2 with 4 layers at the default preset's in-surface
sizes (graded 2.25 to 8 um round the body, 16 um along it). Each level changes one resolution:
through the thickness (Q2 with 1 to 4 layers; Q1 with 2, 4 and 8; Q2 with 2, 4 and 8 at x2 round
the body, where 8 layers fit one rank) and round the body (the circumferential and dorsal sizes
together x1.5 and x2, the axial size kept). Each preset runs the
same mechanics with its own discretisation. Every case is a `run` to tau 1.9 in its own process,
one rank, `nice -n 5`; the table is read from the folders' observables.csv and run.json: h, g,
h/g at tau 1.9, the basal and apical crossings of every step, dofs, Newton iterations, wall time,
peak memory. Richardson on each three-level family gives the observed order and the
extrapolated value; the reference's error bar is its distance from them. The continuum estimate
(the last table) is the first of CONTINUUM's families whose h and g extrapolate; cases missing from
the folders are listed and left out.

    .venv/bin/python bench/continuum_3d.py --run q2_l2 q2_l4_c2     # run those cases (skips finished ones)
    .venv/bin/python bench/continuum_3d.py --run all
    .venv/bin/python bench/continuum_3d.py                          # the tables from the folders

The reference itself (173k dofs, 19 min on 2 ranks) is run with `--run reference`, or its folder
given by --reference (section 13b's results/continuum_3d).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import CONFIGS, ROOT, header  # noqa: E402

CONFIG = CONFIGS / "alpha4.yaml"
CORTEX = ["active.wedge=exponential", "geometry.border_width=8", "material.basal_tension=960"]
Q2 = ["preset=default", "mesh.degree=2"]
# the default preset's in-surface sizes (circumferential graded to dorsal; axial) and the coarser levels
SIZES = {1.0: (2.25, 8.0), 1.5: (3.375, 12.0), 2.0: (4.5, 16.0)}


def sizes(factor: float) -> list[str]:
    circ, dorsal = SIZES[factor]
    return [f"mesh.size_circumferential={circ:g}", f"mesh.size_dorsal={dorsal:g}"]


#: name -> (label, --set keys); the reference and its levels, then the presets
CASES: dict[str, tuple[str, list[str]]] = {
    "reference": ("reference: Q2, 4 layers, x1", [*Q2, "mesh.layers=4", *CORTEX]),
    "q2_l2": ("Q2, 2 layers, x1", [*Q2, "mesh.layers=2", *CORTEX]),
    "q2_l3": ("Q2, 3 layers, x1", [*Q2, "mesh.layers=3", *CORTEX]),
    "q2_l1": ("Q2, 1 layer, x1", [*Q2, "mesh.layers=1", *CORTEX]),
    **{f"q1_l{n}": (f"Q1, {n} layers, x1", ["preset=default", "mesh.degree=1", f"mesh.layers={n}", *CORTEX])
       for n in (2, 4, 8)},
    "q2_l4_c15": ("Q2, 4 layers, x1.5 round the body", [*Q2, "mesh.layers=4", *sizes(1.5), *CORTEX]),
    "q2_l4_c2": ("Q2, 4 layers, x2 round the body", [*Q2, "mesh.layers=4", *sizes(2.0), *CORTEX]),
    # Q2 x1 with 8 layers (~330k dofs) does not fit one rank here; at x2 round the body (within 0.15 %
    # of x1 in g) the thickness family reaches 8 layers
    **{f"q2_l{n}_c2": (f"Q2, {n} layers, x2 round the body", [*Q2, f"mesh.layers={n}", *sizes(2.0), *CORTEX])
       for n in (2, 8)},
    **{name: (f"preset {name}", [f"preset={name}", *CORTEX]) for name in ("fast", "default", "accurate", "paper")},
}
#: three-level families for Richardson: (what is refined, [(case, its size h), ...] coarse to fine)
FAMILIES = [("through the thickness (Q2, 1/layers)", [("q2_l1", 1.0), ("q2_l2", 0.5), ("reference", 0.25)]),
            ("through the thickness (Q2, 1/layers: 2, 3, 4)", [("q2_l2", 1 / 2), ("q2_l3", 1 / 3), ("reference", 1 / 4)]),
            ("through the thickness (Q1, 1/layers)", [("q1_l2", 1 / 2), ("q1_l4", 1 / 4), ("q1_l8", 1 / 8)]),
            ("through the thickness (Q2 at x2, 1/layers: 2, 4, 8)",
             [("q2_l2_c2", 1 / 2), ("q2_l4_c2", 1 / 4), ("q2_l8_c2", 1 / 8)]),
            ("round the body (Q2 4 layers, circumferential size)",
             [("q2_l4_c2", 2.0), ("q2_l4_c15", 1.5), ("reference", 1.0)])]
QUANTITIES = ("h", "g", "h_over_g")
#: how sharp the basal hinge is and how near a node fold (observables.csv), compared at a shared tau
HINGE = ("basal_kink", "min_det_F_nodes")
#: the families whose extrapolated h and g are the continuum estimate, first found first: Q2 through
#: the thickness at x2 round the body (to 8 layers), else at x1 (to 4)
CONTINUUM = ("through the thickness (Q2 at x2, 1/layers: 2, 4, 8)", "through the thickness (Q2, 1/layers)")


#: figures a section recorded from a folder since gone, used (and marked) with --recorded when the folder
#: is missing: bench/README.md 13c's table and round-the-body family (2026-12-24 04:50-06:40 UTC)
RECORDED: dict[str, dict] = {
    "q2_l4_c2": {"status": "completed", "tau": 1.9, "dofs": 79300, "ranks": 1, "iterations": 50, "wall": 2413.0,
                 "memory": 1.10, "crossings": 0, "h": 29.9741, "g": 94.5144, "h_over_g": 29.9741 / 94.5144,  # printed 0.3171
                 "recorded": "bench/README.md 13c"},
}


def run_case(name: str, out: Path) -> None:
    folder = out / name
    if (folder / "run.json").exists() and json.loads((folder / "run.json").read_text()).get("status"):
        print(f"{name}: done already ({folder})", flush=True)
        return
    cmd = ["nice", "-n", "5", sys.executable, "-P", "-m", "vfurrow_fenicsx", "run", str(CONFIG)]
    for key in CASES[name][1]:
        cmd += ["--set", key]
    cmd += ["--output", str(folder)]
    print(f"{name}: {' '.join(cmd[4:])}", flush=True)
    start = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "stdout.txt", "w") as log:
        done = subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
    print(f"{name}: exit {done.returncode} after {time.perf_counter() - start:.0f} s", flush=True)


def read_case(folder: Path) -> dict | None:
    if not (folder / "run.json").exists() or not (folder / "observables.csv").exists():
        return None
    info = json.loads((folder / "run.json").read_text())
    if "wall_time" not in info:  # still running, or refused before its first step
        return None
    with open(folder / "observables.csv") as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    crossings = max(int(float(r.get("basal_crossings") or 0)) + int(float(r.get("apical_crossings") or 0))
                    for r in rows)
    return {"rows": {round(float(r["tau"]), 6): {q: float(r[q]) for q in (*QUANTITIES, *HINGE) if r.get(q)} for r in rows},
            "status": info["status"], "tau": float(last["tau"]), "dofs": info["dofs"], "ranks": info["mpi_size"],
            "iterations": sum(s["iterations"] for s in info["steps"]), "wall": info["wall_time"],
            "memory": info.get("peak_memory_total_mb", float("nan")) / 1024, "crossings": crossings,
            **{q: float(last[q]) for q in QUANTITIES}}


def observed_order(f: list[float], h: list[float]) -> float | None:
    """p with (f1 - f2) / (f2 - f3) = (h1^p - h2^p) / (h2^p - h3^p), for sizes h1 > h2 > h3; None
    when the differences change sign (no asymptotic range) or no p in (0.1, 8) fits."""
    d12, d23 = f[0] - f[1], f[1] - f[2]
    if d23 == 0 or d12 / d23 <= 0:
        return None

    def gap(p: float) -> float:
        return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - d12 / d23

    lo, hi = 0.1, 8.0
    if gap(lo) * gap(hi) > 0:
        return None
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(lo) * gap(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def table(out: Path, reference: Path | None, recorded: bool = False) -> None:
    found = {name: read_case(reference if name == "reference" and reference else out / name) for name in CASES}
    if recorded:
        found.update({name: figures for name, figures in RECORDED.items() if found[name] is None})
    ref = found["reference"]
    print("| case | status, tau | h (um) | g (um) | h/g | vs reference: h, g, h/g | crossings | dofs | Newton | "
          "wall (s), ranks | memory (GB) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, (label, _) in CASES.items():
        c = found[name]
        if c is None:
            continue
        same_tau = ref is not None and name != "reference" and abs(c["tau"] - ref["tau"]) < 1e-9
        errs = ", ".join(f"{100 * (c[q] / ref[q] - 1):+.2f} %" for q in QUANTITIES) if same_tau else ""
        if "recorded" in c:
            label = f"{label} (recorded: {c['recorded']})"
        print(f"| {label} | {c['status']}, {c['tau']:.3g} | {c['h']:.3f} | {c['g']:.3f} | {c['h_over_g']:.4f} | {errs} | "
              f"{c['crossings']} | {c['dofs']:,} | {c['iterations']} | {c['wall']:.0f}, {c['ranks']} | {c['memory']:.2f} |")
    missing = [name for name in CASES if found[name] is None]
    if missing:
        print(f"\nnot in {out} (not run, or not finished): {', '.join(missing)}")
    extrapolated: dict[str, dict[str, float]] = {}
    print("\nRichardson, each family coarse to fine (p: observed order; f_inf: extrapolated; "
          "the finest level's error: finest / f_inf - 1, the reference's in the x1 families)")
    print("| family | quantity | levels | p | f_inf | finest level's error |")
    print("|---|---|---|---|---|---|")
    for what, levels in FAMILIES:
        cases = [found[name] for name, _ in levels]
        if any(c is None or c["tau"] < 1.9 - 1e-9 for c in cases):
            print(f"| {what} | | a level is missing or short of tau 1.9 | | | |")
            continue
        hs = [size for _, size in levels]
        for q in QUANTITIES:
            f = [c[q] for c in cases]
            p = observed_order(f, hs)
            if p is None:
                spread = max(abs(x / f[2] - 1) for x in f[:2])
                print(f"| {what} | {q} | {' / '.join(f'{x:.4f}' for x in f)} | none (not monotone) | | "
                      f"within {100 * spread:.2f} % of the coarser levels |")
                continue
            f_inf = f[2] + (f[2] - f[1]) / ((hs[1] / hs[2]) ** p - 1)
            extrapolated.setdefault(what, {})[q] = f_inf
            print(f"| {what} | {q} | {' / '.join(f'{x:.4f}' for x in f)} | {p:.2f} | {f_inf:.4f} | "
                  f"{100 * (f[2] / f_inf - 1):+.2f} % |")
    # a family with a level short of tau 1.9: its levels at the last tau they all wrote (not the
    # continuum at tau 1.9, only how far a level moves the answer there)
    # (the levels with folders: a recorded level has no steps)
    for what, levels in FAMILIES:
        named = [(name, found[name]) for name, _ in levels if found[name] is not None and "rows" in found[name]]
        cases = [c for _, c in named]
        if len(cases) >= 2 and any(c["tau"] < 1.9 - 1e-9 for c in cases):
            tau = max(set.intersection(*(set(c["rows"]) for c in cases)))
            print(f"\n{what}, short of tau 1.9: {', '.join(name for name, _ in named)} at tau {tau:g}, the last "
                  f"they all wrote (the finer against the coarsest)")
            print("| quantity | levels | finer / coarsest - 1 |\n|---|---|---|")
            for q in (*QUANTITIES, *HINGE):
                f = [c["rows"][tau][q] for c in cases]
                print(f"| {q} | {' / '.join(f'{x:.4f}' for x in f)} | "
                      f"{', '.join(f'{100 * (x / f[0] - 1):+.2f} %' for x in f[1:])} |")
    # the continuum estimate: Q2 extrapolated through the thickness (round the body x1.5 is within
    # 0.01 % of x1, x2 within 0.15 %), h/g as the ratio of the extrapolated h and g
    source = next((what for what in CONTINUUM if {"h", "g"} <= set(extrapolated.get(what, {}))), None)
    if source is None:
        return
    continuum = {"h": extrapolated[source]["h"], "g": extrapolated[source]["g"]}
    continuum["h_over_g"] = continuum["h"] / continuum["g"]
    print(f"\nagainst the continuum estimate h {continuum['h']:.3f}, g {continuum['g']:.3f}, "
          f"h/g {continuum['h_over_g']:.4f} ({source})")
    print("| case | h, g, h/g error |")
    print("|---|---|")
    for name, (label, _) in CASES.items():
        if found[name] is not None:
            errs = ", ".join(f"{100 * (found[name][q] / continuum[q] - 1):+.2f} %" for q in QUANTITIES)
            print(f"| {label} | {errs} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", nargs="*", default=[], help=f"cases to run first ({', '.join(CASES)}, or all)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "continuum_3d_levels")
    ap.add_argument("--reference", type=Path, default=None, help="the reference's run folder, if run elsewhere")
    ap.add_argument("--recorded", action="store_true",
                    help=f"a missing folder of {', '.join(RECORDED)} taken from its recorded figures (marked)")
    args = ap.parse_args()
    print(header(__file__, "1 rank a case, nice -n 5"))
    names = list(CASES) if args.run == ["all"] else args.run
    for name in names:
        if name not in CASES:
            raise SystemExit(f"unknown case {name!r}: choose from {', '.join(CASES)}")
        run_case(name, args.out)
    table(args.out, args.reference, args.recorded)


if __name__ == "__main__":
    main()
