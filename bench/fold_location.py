"""Where a run's cells fold: the element nodes with the least det F in a run folder's last kept
step (its checkpoint.h5), as reference positions.

    .venv/bin/python bench/fold_location.py results/closure_map_3d_cortex/cases/active.alpha=3.73205_d5ae8c3f

A run that stops at a node fold (``check min_det_F_nodes``) keeps the converged step before it,
within load.closure_tolerance of the fold; its least nodes are where the fold comes. Prints, for
the few cells with the least nodal det F, the node's angle from the mesoderm's centre line (deg),
its through-thickness coordinate xi (-1 apical, +1 basal) and z (um), against the mesoderm's
half angle. Used for the 3D continuum's closure map (bench/README.md, section 10b). One rank.
"""

from __future__ import annotations

# first, as bench/newton_iteration.py says why: it orders MPI ahead of the dolfinx bindings
import dolfinx_solver  # noqa: F401

# isort: split
import argparse
from pathlib import Path

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from vfurrow_fenicsx.model.geometry import furrow_angle
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.results import read_record
from vfurrow_fenicsx.runs import checkpoint
from vfurrow_fenicsx.runs.runner import resumed_scene


def least_nodes(folder: Path, count: int) -> tuple[float, list[tuple[float, float, float, float]]]:
    """The checkpoint's tau and, for the ``count`` cells with the least nodal det F, (det F, angle
    from the mesoderm's centre line in deg, xi, z) at each one's least node."""
    scene = resumed_scene(read_record(folder))
    sim = Simulation(scene, MPI.COMM_WORLD)
    ckpt = checkpoint.load(folder, sim.comm)
    checkpoint.restore(ckpt, sim)
    cells = np.arange(sim.mesh.topology.index_map(sim.mesh.topology.dim).size_local, dtype=np.int32)
    points = sim.node_points
    det = fem.Expression(sim.det_F, points).eval(sim.mesh, cells).reshape(len(cells), len(points))
    where = fem.Expression(ufl.SpatialCoordinate(sim.mesh), points).eval(sim.mesh, cells)
    where = where.reshape(len(cells), len(points), -1)
    xi = fem.Expression(sim.body.xi, points).eval(sim.mesh, cells).reshape(len(cells), len(points))
    node = det.argmin(axis=1)
    worst = np.argsort(det[cells, node])[:count]
    rows = []
    for c in worst:
        k = node[c]
        x = where[c, k]
        angle = float(np.degrees(furrow_angle(scene.geometry, x[0], x[1])))
        rows.append((float(det[c, k]), angle, float(xi[c, k]), float(x[2]) if len(x) > 2 else float("nan")))
    return ckpt.tau, rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="run folders with a checkpoint.h5")
    p.add_argument("--count", type=int, default=5, help="cells to print (default 5)")
    args = p.parse_args()
    for folder in args.folders:
        scene = resumed_scene(read_record(folder))
        tau, rows = least_nodes(folder, args.count)
        print(f"{folder}: tau {tau:.4f}, mesoderm half angle {scene.geometry.mesoderm_half_angle:g} deg, "
              f"border {scene.geometry.border_width:g} um")
        print("| det F at the node | angle from the centre line (deg) | xi (-1 apical, +1 basal) | z (um) |")
        print("|---|---|---|---|")
        for d, angle, xi, z in rows:
            print(f"| {d:.4f} | {angle:.1f} | {xi:+.2f} | {z:.1f} |")


if __name__ == "__main__":
    main()
