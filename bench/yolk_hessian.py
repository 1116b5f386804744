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

import argparse
import datetime
import os
import platform
import statistics
import time

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation

args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
args.add_argument("--config", default="configs/alpha4.yaml")
args.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
args.add_argument("--repeats", type=int, default=9)
args = args.parse_args()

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
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
    print(f"yolk_hessian  {datetime.datetime.now().isoformat(timespec='seconds')}  {platform.node()}")
    print(f"machine: nproc {os.cpu_count()}, CPU {cpu}, MPI size {comm.size}, "
          f"load {open('/proc/loadavg').read().split()[:3]}")
    print(f"scene {scene.name}: {d}D {scene.geometry.symmetry}, Q{scene.mesh.degree}, {sim.dofs} dofs")
    print(f"medians of {args.repeats} interleaved assemblies (ms):\n")
    ref = times["d2 of the volume (before)"][1:]
    for name, t in times.items():
        paired = [a / b for a, b in zip(t[1:], ref)]
        print(f"  {name:28s}{1e3 * statistics.median(t[1:]):8.2f}   ratio to before {statistics.median(paired):.2f} "
              f"({min(paired):.2f}-{max(paired):.2f})")
    print(f"\n  |H_before - H_model| / |H_before| = {relative:.1e}")
for A in [D, *mats.values()]:
    A.destroy()
sim.destroy()
