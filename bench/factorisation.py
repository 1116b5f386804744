"""Benchmark: the factorisation of the Newton matrix, MUMPS's LU against its LDL^T (Cholesky).

One process builds the scene, linearises it at tau (``--tau``) and factors the same reduced
matrix Kr with each variant's KSP in turn, repeat after repeat (interleaved, so a slow spell on
the shared machine hits all alike); the first round (the symbolic analysis) is left out. Each
variant then solves one right-hand side; its difference from LU's solution is shown. See
bench/README.md, section 12.

    .venv/bin/python bench/factorisation.py [--config C] [--set KEY=VALUE ...] [--repeats N]
    .venv/bin/mpirun -n 2 .venv/bin/python bench/factorisation.py
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): see bench/newton_iteration.py.
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import statistics
import time

from common import header, paired, scene_arguments  # bench/common.py
from mpi4py import MPI
from petsc4py import PETSc

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation

VARIANTS = {  # over the scene's own solver options
    "LU": {"pc_type": "lu"},
    "LU, METIS ordering": {"pc_type": "lu", "mat_mumps_icntl_7": 5},
    "LDL^T (cholesky)": {"pc_type": "cholesky"},
    "LDL^T, METIS ordering": {"pc_type": "cholesky", "mat_mumps_icntl_7": 5},
}

args = scene_arguments(__doc__, "configs/alpha4.yaml", repeats=9)

comm = MPI.COMM_WORLD
scene = load_scene(args.config, args.overrides)
sim = Simulation(scene, comm)
p = sim.problem
sim.apply_tau(args.tau)
p.read_fields(p.x)
p.snes_jacobian(p.snes, p.x, p.J, p.J)  # K assembled and reduced at u = 0, the first iteration of a step
Kr = p.Kr

opts = PETSc.Options()
ksps = {}
for k, (name, extra) in enumerate(VARIANTS.items()):
    prefix = f"fact{k}_"
    for key, val in {**{o: v for o, v in scene.solver.petsc_options.items() if not o.startswith("snes_")},
                     **extra}.items():
        opts[prefix + key] = ("true" if val else "false") if isinstance(val, bool) else val
    ksp = PETSc.KSP().create(comm)
    ksp.setOptionsPrefix(prefix)
    ksp.setOperators(Kr)
    ksp.setFromOptions()
    ksps[name] = ksp

rhs = Kr.createVecLeft()
rhs.setRandom()
solutions = {name: rhs.duplicate() for name in ksps}
times: dict[str, list[float]] = {name: [] for name in ksps}
for _ in range(args.repeats + 1):
    for name, ksp in ksps.items():
        Kr.assemble()  # a new state of the same pattern: a numeric factorisation, as in Newton
        ksp.setOperators(Kr)
        comm.Barrier()
        t0 = time.perf_counter()
        ksp.setUp()
        comm.Barrier()
        times[name].append(time.perf_counter() - t0)
        ksp.solve(rhs, solutions[name])
differences = {name: (x - solutions["LU"]).norm() / solutions["LU"].norm() for name, x in solutions.items()}

if comm.rank == 0:
    print(header("factorisation", f"MPI size {comm.size}"))
    print(f"scene {scene.name}: {scene.geometry.dimension}D {scene.geometry.symmetry}, {sim.dofs} dofs, tau {args.tau:g}")
    print(f"medians of {args.repeats} interleaved numeric factorisations (ms), and the ratio to LU's, paired:\n")
    for name, t in times.items():
        print(f"  {name:24s}{1e3 * statistics.median(t[1:]):9.1f}   ratio {paired(t[1:], times['LU'][1:])}"
              f"   |x - x_LU| / |x_LU| {differences[name]:.1e}")
for ksp in ksps.values():
    ksp.destroy()
for vec in [rhs, *solutions.values()]:
    vec.destroy()
sim.destroy()
