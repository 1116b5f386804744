"""Benchmark: where the full body's symmetric furrow becomes a saddle, on several meshes.

    .venv/bin/python bench/bifurcation.py                       # sizes 20 10 7 and the default mesh
    .venv/bin/python bench/bifurcation.py --size 10 --tau-end 1.2 --steps 24

Runs the 3D scene (by default ``configs/alpha4.yaml`` at alpha 1 with the exponential wedge, the
scene of docs/model.md section 9's full body; apical self-contact) on one rank as the full body
and as the half body, each to ``--tau-end`` in ``--steps`` load steps, on each mesh (``--size``:
mesh.size in um, uniform; ``default``: the default preset's graded mesh for a full 3D body,
``presets.FULL_BODY_3D``, the half body on the same; before 2026-12-25 it was the half body's own, 2.25
um over the furrow, which bench/README.md's figures used), and prints the column
``negative_directions`` (the directions of negative energy curvature within the constraints at
each step's last Newton matrix: docs/guide/outputs.md) of every step of both.

At a mirror-symmetric state the full body's Hessian splits into the mirror-symmetric and the
antisymmetric displacements, and the half body (its mirror plane held) is the symmetric part: so
the full body's count less the half body's, at the same step, is the number of unstable
antisymmetric modes, and the first tau where it is positive is where the symmetric furrow stops
being the one a body would keep (a symmetry-breaking bifurcation). Whether that tau settles as
the mesh is refined says whether it is the continuum's or the element's. Prints, per mesh, the dofs,
the wall time and that first tau; results are recorded in bench/README.md (section 13a, fifth addendum).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from common import CONFIGS, header
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs.columns import NEGATIVE_DIRECTIONS, first_unstable
from vfurrow_fenicsx.runs.runner import run

SCENE = ["active.alpha=1", "active.wedge=exponential", "self_contact.surfaces=apical"]  # 3D: auto gives it too


def _counts(config: Path, overrides: list[str], folder: Path):
    t = time.perf_counter()
    res = run(load_scene(config, overrides), folder, MPI.COMM_SELF)
    taus = [r["tau"] for r in res.rows]
    counts = [r[NEGATIVE_DIRECTIONS] for r in res.rows]
    return res, taus, counts, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=CONFIGS / "alpha4.yaml")
    ap.add_argument("--size", action="append", default=None, help="mesh.size (um), or 'default' (repeatable)")
    ap.add_argument("--tau-end", type=float, default=1.2)
    ap.add_argument("--steps", type=int, default=24)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    sizes = args.size or ["20", "10", "7", "default"]
    print(header("bifurcation", "one rank per run"))
    print(f"scene {args.config.name} {' '.join(SCENE + args.overrides)}; tau 0 -> {args.tau_end} in {args.steps} steps")
    summary = []
    with tempfile.TemporaryDirectory(prefix="bifurcation_") as scratch:
        for size in sizes:
            mesh = [] if size == "default" else [f"mesh.size={size}"]
            common = SCENE + mesh + [f"load.tau_end={args.tau_end}", f"load.steps={args.steps}", *args.overrides]
            full_keys = common + ["geometry.symmetry=full"]
            full = _counts(args.config, full_keys, Path(scratch) / f"full_{size}")
            # on the full body's mesh, which its preset may size otherwise (presets.FULL_BODY_3D)
            same_mesh = load_scene(args.config, full_keys).mesh_keys()
            half = _counts(args.config, common + same_mesh + ["geometry.symmetry=half"], Path(scratch) / f"half_{size}")
            print(f"\nmesh {size}: full body {full[0].record['dofs']} dofs, {full[0].status} at tau {full[1][-1]:.4f} "
                  f"in {full[3]:.0f} s; half body {half[0].record['dofs']} dofs, {half[0].status} in {half[3]:.0f} s")
            print("  tau      full  half  antisymmetric")
            halves = dict(zip(half[1], half[2]))
            antisym = []
            for tau, n in zip(full[1], full[2]):
                h = halves.get(tau, math.nan)
                antisym.append(n - h)
                print(f"  {tau:.4f}  {n:4.0f}  {h:4.0f}  {n - h:4.0f}")
            onset, count = first_unstable(full[1], antisym)
            closure = full[0].rows[-1]["closure_tau"]
            summary.append(f"| {size} | {full[0].record['dofs']} | {onset:.4f} | {count} | {closure:.4f} | "
                           f"{first_unstable(half[1], half[2])[0]:.4f} | {full[3]:.0f} + {half[3]:.0f} |")
    print("\n| mesh.size | full-body dofs | first antisymmetric saddle (tau) | its count | full-body closure tau "
          "| half body first unstable (tau) | wall full + half (s) |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(summary))


if __name__ == "__main__":
    main()
