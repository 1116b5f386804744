"""Recompute a run's section observables from its files alone and compare with observables.csv.

    .venv/bin/python bench/sections_from_files.py results/alpha4

For every time written to solution.h5 this rebuilds, from solution.h5 and
solution_structure.npy only, the apical section at output.cross_section_z (h, g, h/g,
closure; with the membrane of the scene in run.json) and the basal sections of
output.yolk_sections (yolk area, axial position), with the same ``sections`` definition the
run used, and prints the largest relative difference to observables.csv per column. A
difference above 1e-9 exits with status 1. Results: bench/README.md, section 3. For half and
quarter bodies: a full body's closure and cavity need its apical self-contact's reach and, in 3D,
its apical surface's triangles (``runs.observables.flank_surface``), which this does not rebuild.
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): run as a script from bench/.
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from vfurrow_fenicsx.config import parse_scene
from vfurrow_fenicsx.model.furrow import furrow_shape
from vfurrow_fenicsx.model.sections import enclosed_area, material_section
from vfurrow_fenicsx.model.vitelline import membrane_for
from vfurrow_fenicsx.results import read_record, read_solution


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    args = parser.parse_args()
    scene = parse_scene(read_record(args.results)["scene"])
    geo = scene.geometry
    sol = read_solution(args.results)
    with open(args.results / "observables.csv") as f:
        rows = {round(float(r["tau"]), 9): r for r in csv.DictReader(f)}
    apical = sol.structure[:, 2] == 0
    membrane = membrane_for(scene, sol.X[apical]) if scene.vitelline.enabled else None
    a, deg, dim, half = geo.length / 2, scene.mesh.degree, geo.dimension, geo.symmetry != "full"
    worst: dict[str, float] = {}
    times = sol.times()
    for i, tau in enumerate(times):
        row = rows[round(tau, 9)]
        x = sol.X + sol.values("displacement", i)
        recomputed = furrow_shape(material_section(sol.X, x, sol.structure, "apical", scene.output.cross_section_z,
                                                   a, dim, deg), membrane, scene.vitelline.tolerance)
        if dim == 3:
            for s in scene.output.yolk_sections:
                sec = material_section(sol.X, x, sol.structure, "basal", s, a, dim, deg)
                recomputed[f"yolk_area_{s:g}"] = enclosed_area(sec, half)
                recomputed[f"section_z_{s:g}"] = float(np.mean(sec.x[:, 2]) + a)
        for key, value in recomputed.items():
            if key not in row:  # a column added after this run was written
                continue
            ref = float(row[key])
            diff = abs(value - ref) / max(abs(ref), 1e-12) if ref or value else 0.0
            worst[key] = max(worst.get(key, 0.0), diff)
    print(f"{args.results}: {len(times)} written steps (tau {times[0]:g} .. {times[-1]:g}), "
          f"{scene.geometry.dimension}D {geo.symmetry}, Q{deg}")
    print(f"  {'column':16s} largest relative difference, files vs observables.csv")
    for key, value in worst.items():
        print(f"  {key:16s} {value:.2e}")
    return 0 if max(worst.values()) <= 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
