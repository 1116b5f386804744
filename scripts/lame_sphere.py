"""Locking in 3D: a pressurised thick-walled sphere against its Lame solution, with the model's elastic
energy on the full and on the reduced volumetric rule (``material.volumetric``, model/material.py).

    PYTHONPATH=. .venv/bin/python -P scripts/lame_sphere.py        # -> scripts/lame_sphere.md

The body is an octant of the shell a = 60 <= r <= 90 um (the embryo's basal and apical radii): a
structured hexahedral mesh of the cube's corner projected on the sphere (three n x n patches,
equiangular, so no cell degenerates), ``layers`` cells through the wall, symmetry planes x, y, z = 0.
A dead pressure p = 1e-4 E on the inner face (the linear regime: the Neo-Hookean's answer differs from
the linear one by about 1e-4). The Lame solution, u = A r + B / r^2 with sigma_rr(a) = -p and
sigma_rr(b) = 0, gives u(a) = p a (a^3 / ((3 lambda + 2 mu)(b^3 - a^3)) + b^3 / (4 mu (b^3 - a^3))),
finite at nu = 1/2. The error is that of the inner face's mean radial displacement. Refinement halves
the cell round the sphere and through the wall. tests/model/test_volumetric.py asserts the coarse end.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import math
import time
from pathlib import Path

import numpy as np
import ufl
from mpi4py import MPI

import vfurrow_fenicsx.solver  # noqa: F401 - the gate: dolfinx_solver ahead of dolfinx
from vfurrow_fenicsx.model.material import NeoHookean, elastic_energy_parts

INNER, OUTER, PRESSURE = 60.0, 90.0, 1.0e-4  # um, um, p / E
_ids = itertools.count()


def octant_shell(comm: MPI.Comm, n: int, layers: int):
    """The hexahedral octant a <= r <= b, x, y, z >= 0: the three faces x, y, z = 1 of the unit cube's
    corner, each n x n cells spaced equally in angle, projected on the sphere and extruded radially."""
    from basix.ufl import element
    from dolfinx import mesh as dmesh

    if comm.rank == 0:
        s = np.tan(np.linspace(0.0, 1.0, n + 1) * math.pi / 4)  # equiangular on each face
        s[-1] = 1.0  # tan(pi/4) is 1 - 1e-16: the cube's edge, shared with the next face, exactly
        points, cells = {}, []

        def node(p):
            return points.setdefault(p, len(points))

        for axis in range(3):
            for i, j in itertools.product(range(n), range(n)):
                quad = []
                for di, dj in ((0, 0), (1, 0), (0, 1), (1, 1)):
                    p = [0.0, 0.0, 0.0]
                    p[axis], p[(axis + 1) % 3], p[(axis + 2) % 3] = 1.0, s[i + di], s[j + dj]
                    quad.append(tuple(p))  # the same floats on the edges two faces share
                for k in range(layers):
                    cells.append([node(q + (k + dk,)) for dk in (0, 1) for q in quad])
        cube = np.array(list(points))
        direction = cube[:, :3] / np.linalg.norm(cube[:, :3], axis=1)[:, None]
        radius = INNER + (OUTER - INNER) * cube[:, 3] / layers
        x, cells = direction * radius[:, None], np.array(cells, dtype=np.int64)
    else:
        x, cells = np.zeros((0, 3)), np.zeros((0, 8), dtype=np.int64)
    coordinate = element("Lagrange", "hexahedron", 1, shape=(3,))
    return dmesh.create_mesh(comm, cells, coordinate, x)


def lame_displacement(nu: float, E: float = 1.0) -> float:
    """The radial displacement of the inner face of the linear-elastic sphere under PRESSURE * E."""
    mu, lmbda = NeoHookean.lame(E, nu)
    a3, b3 = INNER**3, OUTER**3
    p = PRESSURE * E
    return p * INNER * (a3 / ((3 * lmbda + 2 * mu) * (b3 - a3)) + b3 / (4 * mu * (b3 - a3)))


def lame_error(nu: float, volumetric: str, degree: int, n: int, layers: int, comm: MPI.Comm = MPI.COMM_WORLD) -> float:
    """The relative error of the inner face's mean radial displacement against the Lame solution."""
    from dolfinx import fem
    from dolfinx import mesh as dmesh
    from dolfinx.fem.petsc import NonlinearProblem

    msh = octant_shell(comm, n, layers)
    V = fem.functionspace(msh, ("Lagrange", degree, (3,)))
    u = fem.Function(V)
    mu, lmbda = NeoHookean.lame(1.0, nu)  # E = 1: the energy over E, as the model's
    material = NeoHookean(fem.Constant(msh, mu), fem.Constant(msh, lmbda))
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 2 * degree})
    main, volumetric_part = elastic_energy_parts(material, ufl.Identity(3) + ufl.grad(u), 1.0, dx, degree, volumetric)
    energy = main if volumetric_part is None else main + volumetric_part
    fdim = 2
    inner = dmesh.locate_entities_boundary(msh, fdim, lambda x: np.linalg.norm(x, axis=0) < INNER * (1 + 1e-9))
    tags = dmesh.meshtags(msh, fdim, np.sort(inner).astype(np.int32), np.ones(len(inner), np.int32))
    ds = ufl.Measure("ds", domain=msh, subdomain_data=tags, metadata={"quadrature_degree": 2 * degree})
    X = ufl.SpatialCoordinate(msh)
    e_r = X / ufl.sqrt(ufl.dot(X, X))
    energy = energy - PRESSURE * ufl.dot(e_r, u) * ds(1)  # the dead pressure pushes the inner face out
    bcs = []
    for axis in range(3):
        facets = dmesh.locate_entities_boundary(msh, fdim, lambda x, a=axis: np.isclose(x[a], 0.0, atol=1e-9 * OUTER))
        dofs = fem.locate_dofs_topological(V.sub(axis), fdim, facets)
        bcs.append(fem.dirichletbc(0.0, dofs, V.sub(axis)))
    problem = NonlinearProblem(ufl.derivative(energy, u, ufl.TestFunction(V)), u, bcs=bcs,
                               petsc_options_prefix=f"lame_sphere{next(_ids)}_",
                               petsc_options={"snes_type": "newtonls", "snes_linesearch_type": "basic",
                                              "snes_rtol": 1e-10, "snes_atol": 1e-14, "ksp_type": "preonly",
                                              "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"})
    problem.solve()
    reason = problem.solver.getConvergedReason()
    if reason <= 0:
        raise RuntimeError(f"Newton did not converge (SNES reason {reason})")
    mean = (comm.allreduce(fem.assemble_scalar(fem.form(ufl.dot(e_r, u) * ds(1))))
            / comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ds(1)))))
    return mean / lame_displacement(nu) - 1


LEVELS = {1: [(3, 1), (6, 2), (12, 4), (24, 8)], 2: [(3, 1), (6, 2), (12, 4)]}  # (n, layers) per degree


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nu", type=float, nargs="+", default=[0.3, 0.4999])
    parser.add_argument("--output", type=Path, default=Path(__file__).with_suffix(".md"))
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    rows = []
    for nu, degree, volumetric in itertools.product(args.nu, (1, 2), ("full", "reduced")):
        errors = [lame_error(nu, volumetric, degree, n, layers, comm) for n, layers in LEVELS[degree]]
        orders = [math.log2(abs(e0 / e1)) for e0, e1 in zip(errors, errors[1:])]
        rows.append((nu, f"Q{degree}", volumetric, errors, orders))
        if comm.rank == 0:
            print(nu, degree, volumetric, " ".join(f"{100 * e:+.3f} %" for e in errors),
                  " ".join(f"{o:.2f}" for o in orders), flush=True)
    if comm.rank != 0:
        return
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# A pressurised thick sphere at nu -> 1/2 (scripts/lame_sphere.py)", "",
        f"Written by `scripts/lame_sphere.py` on {stamp}, {comm.size} rank(s), {time.perf_counter() - t0:.0f} s. "
        "The relative error of the inner face's mean radial displacement against the Lame solution "
        f"(octant of {INNER:g} <= r <= {OUTER:g} um, p = {PRESSURE:g} E, n x n cells per cube face, layers "
        "through the wall), and the observed order between successive levels.", "",
        "| nu | element | rule | " + " | ".join(f"level {i}" for i in range(4)) + " | orders |",
        "|---|---|---|---|---|---|---|---|"]
    for nu, element, volumetric, errors, orders in rows:
        levels = LEVELS[int(element[1])]
        cells = [f"{100 * e:+.3f} % ({n}x{n}, {k})" for e, (n, k) in zip(errors, levels)] + [""] * (4 - len(errors))
        lines.append(f"| {nu:g} | {element} | {volumetric} | " + " | ".join(cells) + " | "
                     + ", ".join(f"{o:.2f}" for o in orders) + " |")
    args.output.write_text("\n".join(lines) + "\n")
    print(f"-> {args.output}")


if __name__ == "__main__":
    main()
