"""Benchmark: the yolk's Hessian term, from the flux form of dV (the model's) against the second
derivative of the volume functional itself (the form before 2026-12-18).

Both are assembled on the scene's basal facets at a displaced state that keeps the symmetry
planes, interleaved repeat by repeat; the difference of the two matrices (Dirichlet rows and
columns removed by the bcs) shows they are the same. See bench/README.md, section 12.

    .venv/bin/python bench/yolk_hessian.py [--config C] [--set KEY=VALUE ...] [--repeats N]
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): see bench/newton_iteration.py.
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import statistics
import time

import numpy as np
import ufl
from common import header, paired, scene_arguments  # bench/common.py
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation

args = scene_arguments(__doc__, "configs/alpha4.yaml", repeats=9, tau=False)

comm = MPI.COMM_WORLD
scene = load_scene(args.config, args.overrides)
sim = Simulation(scene, comm)
u, bcs, d = sim.u, sim.problem.bcs, sim.mesh.geometry.dim
u.interpolate(lambda x: np.stack([0.05 * np.sin(x[1] / 30), 0.03 * np.cos(x[0] / 40), 0.02 * np.sin(x[2] / 50)])[:d])
for bc in bcs:
    bc.set(u.x.array, alpha=0.0)  # the planes' nodes stay on them
u.x.scatter_forward()
v, w = ufl.TestFunction(sim.V), ufl.TrialFunction(sim.V)
forms = {
    "flux form (the model's)": fem.form(ufl.derivative(sim.yolk.dvolume_ufl, u, w)),
    "d2 of the volume (before)": fem.form(ufl.derivative(ufl.derivative(sim.yolk.volume_ufl, u, v), u, w)),
}
mats = {}
for name, form in forms.items():
    mats[name] = fem_petsc.create_matrix(form)
times: dict[str, list[float]] = {name: [] for name in forms}
for _ in range(args.repeats + 1):
    for name, form in forms.items():
        A = mats[name]
        A.zeroEntries()
        comm.Barrier()
        t0 = time.perf_counter()
        fem_petsc.assemble_matrix(A, form, bcs=bcs)
        A.assemble()
        comm.Barrier()
        times[name].append(time.perf_counter() - t0)
model, before = mats.values()
D = before.copy()
D.axpy(-1.0, model)
relative = D.norm() / before.norm()

if comm.rank == 0:
    print(header("yolk_hessian", f"MPI size {comm.size}"))
    print(f"scene {scene.name}: {d}D {scene.geometry.symmetry}, Q{scene.mesh.degree}, {sim.dofs} dofs")
    print(f"medians of {args.repeats} interleaved assemblies (ms):\n")
    for name, t in times.items():
        print(f"  {name:28s}{1e3 * statistics.median(t[1:]):8.2f}   ratio to before "
              f"{paired(t[1:], times['d2 of the volume (before)'][1:])}")
    print(f"\n  |H_before - H_model| / |H_before| = {relative:.1e}")
for A in [D, *mats.values()]:
    A.destroy()
sim.destroy()
