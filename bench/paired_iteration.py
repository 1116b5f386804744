"""Benchmark: one Newton iteration of one scene against another on the same mesh, paired.

Two pairs (``--pair``), each a reference and a variant on the same mesh, yolk, membrane and solver:
- ``forces``: the force-driven reference (``configs/force_2d.yaml`` / ``force_3d.yaml``: every
  active strain 0, a uniform apical tension in the mesoderm, issue 24) against the strain-driven
  one it is built on (``cross_section_2d.yaml`` / ``alpha4.yaml``: the paper's alpha = 4);
- ``volumetric``: the reference scene with its volumetric energy on the reduced rule
  (``material.volumetric: reduced``, issue 24 part 2) against the full rule, at ``--set``'s
  element (e.g. ``mesh.degree=2``) and nu.
Each is stepped to tau 0.5 (a deformed state, the contact's active set settled), then one Newton
iteration is timed at that state: the residual, the Jacobian's assembly, its factorisation (the
MUMPS LDL^T, read from the PCSetUp event), the solve. The two alternate who goes first in each of
``--repeats`` rounds after one warm-up; barrier before each call, max over ranks; medians, and the
paired per-round ratio of the totals. See bench/README.md, sections 16 and 17.

    .venv/bin/python bench/paired_iteration.py --dimension 2 --repeats 31
    .venv/bin/mpirun -n 2 .venv/bin/python bench/paired_iteration.py --dimension 3
    .venv/bin/python bench/paired_iteration.py --pair volumetric --dimension 3 --set mesh.degree=2
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): see bench/newton_iteration.py.
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import argparse
import statistics
import sys
import time
from pathlib import Path

from mpi4py import MPI
from petsc4py import PETSc

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import CONFIGS, header, paired  # noqa: E402 - bench/common.py

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.model.simulation import Simulation  # noqa: E402

REFERENCE = {2: "cross_section_2d.yaml", 3: "alpha4.yaml"}
# pair -> (name, config, its own overrides) of the reference, then of the variant
PAIRS = {
    "forces": lambda d: (("strains", REFERENCE[d], []), ("forces", f"force_{d}d.yaml", [])),
    "volumetric": lambda d: (("full", REFERENCE[d], ["material.volumetric=full"]),
                             ("reduced", REFERENCE[d], ["material.volumetric=reduced"])),
}
PARTS = ("residual", "Jacobian assembly", "factorisation", "solve")

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--pair", choices=tuple(PAIRS), default="forces")
ap.add_argument("--dimension", type=int, choices=(2, 3), default=2)
ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                help="a scene key for both scenes of the pair")
ap.add_argument("--repeats", type=int, default=7)
ap.add_argument("--tau", type=float, default=0.5, help="the load step at which the iteration is timed")
args = ap.parse_args()
comm = MPI.COMM_WORLD
PETSc.Log.begin()  # only to read the PCSetUp event: the factorisation hides inside the Jacobian callback
pc_setup = PETSc.Log.Event("PCSetUp")


def settled(config: str, own: list[str]) -> Simulation:
    scene = load_scene(CONFIGS / config, [f"load.tau_end={args.tau}", "load.steps=5", "output.xdmf=false",
                                          *args.overrides, *own])
    sim = Simulation(scene, comm)
    assert sim.stepper().run() >= args.tau - 1e-12, config
    return sim


(A, *a), (B, *b) = PAIRS[args.pair](args.dimension)
sims = {A: settled(*a), B: settled(*b)}
times: dict[str, dict[str, list[float]]] = {name: {part: [] for part in PARTS} for name in sims}
dofs = {name: sim.dofs for name, sim in sims.items()}


def clock(fn) -> float:
    comm.Barrier()
    t0 = time.perf_counter()
    fn()
    return comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)


def iteration(name: str, keep: bool) -> None:
    p = sims[name].problem
    p.read_fields(p.x)  # the converged state, the contact's frames rebased there
    ksp = p.snes.getKSP()
    ksp.setOperators(p.J, p.J)
    dx = p.x.duplicate()
    residual = clock(lambda: p.snes_residual(p.snes, p.x, p.F))
    s0 = pc_setup.getPerfInfo()["time"]
    jacobian = clock(lambda: p.snes_jacobian(p.snes, p.x, p.J, p.J))
    factor = comm.allreduce(pc_setup.getPerfInfo()["time"] - s0, op=MPI.MAX)
    spent = (residual, jacobian - factor, factor, clock(lambda: ksp.solve(p.F, dx)))
    dx.destroy()
    if keep:
        for part, t in zip(PARTS, spent):
            times[name][part].append(t)


for k in range(args.repeats + 1):  # round 0: the warm-up
    for name in ((A, B) if k % 2 else (B, A)):
        iteration(name, keep=k > 0)

if comm.rank == 0:
    print(header("bench/paired_iteration.py", f"MPI size {comm.size}"))
    print(f"{args.pair}: {args.dimension}D, tau {args.tau:g}, {' '.join(args.overrides) or 'as shipped'}; dofs: "
          f"{A} {dofs[A]}, {B} {dofs[B]}; {args.repeats} rounds, medians (ms)")
    print(f"  {'':28s}{A:>10s}{B:>10s}{'ratio':>8s}")
    totals = {name: [sum(parts) for parts in zip(*times[name].values())] for name in sims}
    for part in (*PARTS, "total"):
        a, b = ((statistics.median(totals[n]) if part == "total" else statistics.median(times[n][part])) * 1e3
                for n in (A, B))
        print(f"  {part:28s}{a:10.2f}{b:10.2f}{b / a:8.2f}")
    print(f"  total ratio {B} / {A}, per round: median {paired(totals[B], totals[A])}")
for sim in sims.values():
    sim.destroy()
