"""The crease and three ways past it, measured side by side (issue 22, part 2).

The 2D layered reference of bench/thickness (Q2, 4 layers, size 1.5 um, 8 um border, the
exponential wedge, the paper's preset otherwise) creases at the basal hinge of the furrow. Each
case runs it to tau 1.9 with one remedy: none, basal self-contact (model/self_contact.py), a
strain-stiffening Gent solid (material.model: gent, material.jm) or a basal cortex tension
(material.basal_tension, given here as gamma / (E T)). For each it prints where the run ends, h
and g there, the sharpest basal turn within 2 um (basal_kink), the basal self-contact pairs,
the least basal stretch near the hinge (the compression at the crease, from the written
section), Newton iterations and wall time. The refinements (size 0.75, 8 layers) and one Q1 layer
(the paper's element) say whether a branch is converged and how far one element is from it.

    .venv/bin/python bench/thickness/remedies.py            # every case, about 15 min on 1 core
    .venv/bin/python bench/thickness/remedies.py --only tension
    .venv/bin/python bench/thickness/remedies.py --onset    # the compression as the crease comes
    .venv/bin/python bench/thickness/remedies.py --presets  # the presets against the cortex's branch
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import header  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.model.sections import closed_order  # noqa: E402
from vfurrow_fenicsx.results import read_run  # noqa: E402
from vfurrow_fenicsx.runs.runner import run  # noqa: E402

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "cross_section_2d.yaml"
LAYERED = ["preset=paper", "mesh.size=1.5", "mesh.degree=2", "mesh.layers=4", "geometry.border_width=8",
           "active.wedge=exponential"]
ONE_Q1 = ["mesh.degree=1", "mesh.layers=1"]
E_T = 1000.0 * 32.0  # E x thickness of the shipped scene, Pa um


def tension(ratio: float) -> str:
    return f"material.basal_tension={ratio * E_T:g}"


CASES = {
    "none": [("no remedy", ["self_contact.surfaces=none"]),
             ("one Q1 layer", [*ONE_Q1])],
    "contact": [("basal self-contact", ["self_contact.surfaces=basal"])],
    "gent": [(f"Gent jm {jm:g}", ["material.model=gent", f"material.jm={jm:g}"]) for jm in (1.0, 0.5, 0.3, 0.1)]
    + [(f"Gent jm 0.3, {what}", ["material.model=gent", "material.jm=0.3", *keys])
       for what, keys in (("size 0.75", ["mesh.size=0.75"]), ("8 layers", ["mesh.layers=8"]),
                          ("one Q1 layer", ONE_Q1))],
    "tension": [(f"tension {r:g} ET", [tension(r)]) for r in (0.01, 0.02, 0.03, 0.05, 0.1)]
    + [(f"tension {r:g} ET, size 0.75", [tension(r), "mesh.size=0.75"]) for r in (0.03, 0.1)]
    + [(f"tension {r:g} ET, 8 layers", [tension(r), "mesh.layers=8"]) for r in (0.03, 0.1)]
    + [(f"tension {r:g} ET, one Q1 layer", [tension(r), *ONE_Q1]) for r in (0.03, 0.1)],
}


#: every preset against the converged branch of a model with a basal cortex (0.03 E T): the same
#: physics (the exponential wedge, an 8 um border), each preset's own discretisation
CORTEX = ["active.wedge=exponential", "geometry.border_width=8", tension(0.03)]
PRESET_CASES = [("reference: Q2, 8 layers, size 0.75", ["preset=paper", "mesh.degree=2", "mesh.layers=8",
                                                        "mesh.size=0.75", *CORTEX])] + [
    (f"preset {name}", [f"preset={name}", *CORTEX]) for name in ("fast", "default", "accurate", "paper", "converged")] + [
    ("converged, graded 3 to 6 um", ["preset=converged", "mesh.size_circumferential=3", *CORTEX]),
    ("converged, 2 layers", ["preset=converged", "mesh.layers=2", *CORTEX])]


def least_basal_stretch(folder: str, step: int, theta: float) -> float:
    """The least ratio of current to reference basal segment length within 10 deg of ``theta``."""
    written = read_run(folder)
    sec = closed_order(written.section("basal", step), False)
    dx, dX = np.diff(sec.x[:, :2], axis=0), np.diff(sec.X[:, :2], axis=0)
    mid = 0.5 * (sec.X[1:, :2] + sec.X[:-1, :2])
    angle = np.degrees(np.arctan2(mid[:, 0], -mid[:, 1]))  # from the ventral midline (-y)
    near = np.abs(angle - theta) < 10
    return float((np.linalg.norm(dx, axis=1) / np.linalg.norm(dX, axis=1))[near].min()) if near.any() else math.nan


def one(label: str, overrides: list[str], base: list[str] = LAYERED) -> str:
    sc = load_scene(CONFIG, [*base, *overrides])
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        res = run(sc, folder, MPI.COMM_SELF)
        wall = time.perf_counter() - t
        last = res.rows[-1]
        stretch = least_basal_stretch(folder, len(res.rows) - 1, last["basal_kink_theta"])
    its = sum(r["newton_iterations"] for r in res.rows)
    end = "1.9" if res.ok else f"{last['tau']:.3f} ({'crease' if 'crease' in (res.reason or '') else res.status})"
    return (f"| {label} | {end} | {last['h']:.3f} | {last['g']:.2f} | {last['basal_kink']:.0f} | "
            f"{int(last.get('self_contact_pairs', 0))} | {stretch:.2f} | {its} | {wall:.1f} |")


def onset(size: float) -> list[str]:
    """The compression of the basal surface as the crease comes, without a remedy: at every step,
    the sharpest basal turn and the least basal stretch near it."""
    sc = load_scene(CONFIG, [*LAYERED, f"mesh.size={size:g}", "self_contact.surfaces=none"])
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        res = run(sc, folder, MPI.COMM_SELF)
        for i, r in enumerate(res.rows):
            stretch = least_basal_stretch(folder, i, r["basal_kink_theta"])
            rows.append(f"| {size:g} | {r['tau']:.3f} | {r['basal_kink']:.0f} | {r['basal_kink_theta']:.1f} | "
                        f"{stretch:.2f} |")
    return rows


def paired_cost(repeats: int = 4) -> str:
    """The converged preset's run time against the default's on the cortex scene: each run in this
    process (its mesh cached after the first), the two in turn, the median of the ratios."""
    walls: dict[str, list[float]] = {"default": [], "converged": []}
    for _ in range(repeats):
        for name in walls:
            sc = load_scene(CONFIG, [f"preset={name}", *CORTEX])
            t = time.perf_counter()
            with tempfile.TemporaryDirectory() as folder:
                run(sc, folder, MPI.COMM_SELF)
            walls[name].append(time.perf_counter() - t)
    ratios = sorted(c / d for c, d in zip(walls["converged"], walls["default"]))
    med = statistics.median
    return (f"converged / default run time: median {med(ratios):.2f} ({ratios[0]:.2f}-{ratios[-1]:.2f}) over "
            f"{repeats} pairs; medians {med(walls['converged']):.2f} s and {med(walls['default']):.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=",".join(CASES), help=f"comma-separated groups of {', '.join(CASES)}")
    ap.add_argument("--onset", action="store_true", help="the basal compression step by step, without a remedy, "
                    "at sizes 6, 3 and 1.5 um, instead of the cases")
    ap.add_argument("--presets", action="store_true", help="every preset against the converged branch with a "
                    "basal cortex of 0.03 E T, instead of the cases")
    args = ap.parse_args()
    print(header("bench/thickness/remedies.py", "1 rank"))
    if args.presets:
        print("| case | ends at tau | h (um) | g (um) | basal kink (deg) | basal pairs | least basal stretch | "
              "Newton its | wall (s) |")
        print("|---|---|---|---|---|---|---|---|---|")
        for label, overrides in PRESET_CASES:
            print(one(label, overrides, base=[]), flush=True)
        print(paired_cost(), flush=True)
        return
    if args.onset:
        print("| size (um) | tau | basal kink (deg) | at theta (deg) | least basal stretch |")
        print("|---|---|---|---|---|")
        for size in (6.0, 3.0, 1.5):
            print("\n".join(onset(size)), flush=True)
        return
    print("| case | ends at tau | h (um) | g (um) | basal kink (deg) | basal pairs | least basal stretch | "
          "Newton its | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for group in args.only.split(","):
        for label, overrides in CASES[group]:
            print(one(label, overrides), flush=True)


if __name__ == "__main__":
    main()
