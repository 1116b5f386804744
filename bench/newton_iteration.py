"""Benchmark: one Newton iteration of the model against a plain dolfinx hyperelastic one.

Both run on the same mesh and function space (``sim.V``), in the same process and the
same loop, so the difference in cost is what the model adds (active strain, the yolk
border, the Python-level bordered solve), not the machine. See bench/README.md.

    .venv/bin/python bench/newton_iteration.py [--config C] [--set KEY=VALUE ...] [--repeats N]
    .venv/bin/mpirun -n 2 .venv/bin/python bench/newton_iteration.py
"""

# Imported explicitly (not through vfurrow_fenicsx/__init__): run as a script from bench/,
# the editable install resolves vfurrow_fenicsx as a namespace package whose __init__ does
# not run, and dolfinx then fails to find libmpi.
import dolfinx_solver  # noqa: F401 - orders MPI ahead of the dolfinx bindings

# isort: split

import statistics
import time

import dolfinx
import numpy as np
import ufl
from common import header, scene_arguments  # bench/common.py
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation

args = scene_arguments(__doc__, "configs/alpha4_no_vitelline.yaml", repeats=7)

comm = MPI.COMM_WORLD
PETSc.Log.begin()  # only to read the PCSetUp event: the factorisation hides inside _jacobian
scene = load_scene(args.config, args.overrides)
sim = Simulation(scene, comm)
p, V, d = sim.problem, sim.V, sim.mesh.geometry.dim
sim.apply_tau(args.tau)
p.read_fields(p.x)  # linearise at u = 0, pressure 0: the first iteration of a step to tau
outer = p.snes.getKSP()
outer.setOperators(p.J, p.J)  # SNES does this inside snes.solve(); we bypass snes.solve()
dx_ours = p.x.duplicate()

# --- the plain problem: same space, quadrature, material and bcs; no active strain, no yolk
u0 = fem.Function(V)
# a 1% stretch, not u = 0: the plain residual must be nonzero so the solve does real work
u0.interpolate(lambda x: 0.01 * x[:d])
v, du = ufl.TestFunction(V), ufl.TrialFunction(V)
qdeg = scene.mesh.quadrature_degree or 2 * scene.mesh.degree  # as Simulation chooses it
dxq = ufl.Measure("dx", domain=sim.mesh, metadata={"quadrature_degree": qdeg})
psi = sim.material.strain_energy(ufl.Identity(d) + ufl.grad(u0))
res_plain = ufl.derivative(psi * dxq, u0, v)
F_plain, J_plain = fem.form(res_plain), fem.form(ufl.derivative(res_plain, u0, du))
K_plain, b_plain = fem_petsc.create_matrix(J_plain), fem_petsc.create_vector(V)
dx_plain = b_plain.duplicate()
opts = PETSc.Options()
for key, val in scene.solver.petsc_options.items():  # the scene's linear-solver options, verbatim
    if not key.startswith("snes_"):
        opts["plain_" + key] = ("true" if val else "false") if isinstance(val, bool) else val
ksp_plain = PETSc.KSP().create(comm)
ksp_plain.setOptionsPrefix("plain_")
ksp_plain.setOperators(K_plain)
ksp_plain.setFromOptions()

# --- diagnostics only: our bulk (active-strain) Jacobian without the yolk facet term, to
# split the matrix-assembly gap into "active-strain kernel" and "yolk term"
bulk = sim.active.det() * sim.material.strain_energy(sim.Fe) * dxq
J_bulk = fem.form(ufl.derivative(ufl.derivative(bulk, sim.u, v), sim.u, du))
K_bulk = fem_petsc.create_matrix(J_bulk)
border_tmp, z_tmp, y_tmp = p.b_u.duplicate(), p.b_u.duplicate(), p.x.duplicate()


def plain_residual():  # what dolfinx's NonlinearProblem does, minus apply_lifting (bcs are 0)
    with b_plain.localForm() as loc:
        loc.set(0.0)
    fem_petsc.assemble_vector(b_plain, F_plain)
    b_plain.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(b_plain, p.bcs, x0=u0.x.petsc_vec, alpha=-1.0)


def assemble_mat(K, form):
    K.zeroEntries()
    fem_petsc.assemble_matrix(K, form, bcs=p.bcs)
    K.assemble()


def plain_factor():
    ksp_plain.setOperators(K_plain)
    ksp_plain.setUp()


def border_vector():  # the yolk border B = dR/dpi, as _jacobian assembles it
    with border_tmp.localForm() as loc:
        loc.set(0.0)
    fem_petsc.assemble_vector(border_tmp, p.border_forms[0])
    border_tmp.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(border_tmp, p.bcs, alpha=0.0)


pc_setup = PETSc.Log.Event("PCSetUp")  # KSPSetUp ends its event before PCSetUp runs
times: dict[str, list[float]] = {}


def clock(name, fn):
    """Local wall time of fn, all ranks released together; reduced to the max at the end."""
    comm.Barrier()
    t0 = time.perf_counter()
    fn()
    times.setdefault(name, []).append(time.perf_counter() - t0)


def ours():
    clock("ours residual", lambda: p.snes_residual(p.snes, p.x, p.F))
    s0 = pc_setup.getPerfInfo()["time"]
    clock("ours jacobian+factor", lambda: p.snes_jacobian(p.snes, p.x, p.J, p.J))
    times.setdefault("ours factor", []).append(pc_setup.getPerfInfo()["time"] - s0)
    # the bordered elimination: back-solve of r, K^-1 B (once per Jacobian), 1x1 Schur
    clock("ours bordered solve", lambda: outer.solve(p.F, dx_ours))


def plain():
    clock("plain residual", plain_residual)
    clock("plain jacobian", lambda: assemble_mat(K_plain, J_plain))
    clock("plain factor", plain_factor)
    clock("plain back-solve", lambda: ksp_plain.solve(b_plain, dx_plain))


def diagnostics():  # order matters: re-assembling p.K last keeps the factor valid above
    clock("diag back-solve", lambda: p.ksp.solve(p.b_u, z_tmp))
    clock("diag J.mult", lambda: p.J.mult(p.x, y_tmp))
    clock("diag K.mult", lambda: p.K.mult(p.b_u, z_tmp))
    if p.n_extra:
        clock("diag border", border_vector)
        clock("diag volume", p.constraints[0].volume)
    clock("diag K only", lambda: assemble_mat(p.K, p.J_form))
    clock("diag K bulk", lambda: assemble_mat(K_bulk, J_bulk))


for r in range(args.repeats + 1):  # round 0 is a warm-up (first touch, MUMPS analysis)
    # alternate who goes first, so a slow spell on the shared machine hits both alike
    for step in ((ours, plain) if r % 2 == 0 else (plain, ours)) + (diagnostics,):
        step()
    if r == 0:
        times.clear()

# max over ranks, repeat by repeat: an iteration is as slow as its slowest rank
T = {k: np.array(vals) for k, vals in times.items()}
for a in T.values():
    comm.Allreduce(MPI.IN_PLACE, a, op=MPI.MAX)
# the factor is timed by PETSc inside the wall time of _jacobian: the rest is assembly
T["ours jacobian"] = T["ours jacobian+factor"] - T["ours factor"]
ours_asm, plain_asm = T["ours residual"] + T["ours jacobian"], T["plain residual"] + T["plain jacobian"]
ours_sol, plain_sol = T["ours factor"] + T["ours bordered solve"], T["plain factor"] + T["plain back-solve"]
ours_tot, plain_tot = ours_asm + ours_sol, plain_asm + plain_sol
med = lambda a: 1e3 * statistics.median(a)  # noqa: E731 - ms

if comm.rank == 0:
    n_u = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
    cells = sim.mesh.topology.index_map(sim.mesh.topology.dim).size_global
    print(header("newton_iteration", f"MPI size {comm.size}"))
    print(f"dolfinx {dolfinx.__version__}, PETSc {'.'.join(map(str, PETSc.Sys.getVersion()))}")
    print(f"scene {scene.name}: {d}D {scene.geometry.symmetry}, Q{scene.mesh.degree}, quadrature {qdeg}, "
          f"{cells} cells; tau {args.tau:g}; yolk {scene.yolk.method if scene.yolk.enabled else 'off'}")
    print(f"dofs: ours {sim.dofs} ({n_u} displacement + {p.n_extra} multiplier), plain {n_u}")
    print(f"medians of {args.repeats} interleaved repeats (max over ranks), ms:\n")
    rows = [("residual vector (+border)", T["ours residual"], T["plain residual"]),
            ("Jacobian matrix", T["ours jacobian"], T["plain jacobian"]),
            ("assembly", ours_asm, plain_asm),
            ("factorisation", T["ours factor"], T["plain factor"]),
            ("back-solve(s)", T["ours bordered solve"], T["plain back-solve"]),
            ("solve", ours_sol, plain_sol),
            ("total", ours_tot, plain_tot)]
    print(f"  {'':28s}{'ours':>10s}{'plain':>10s}{'ratio':>8s}")
    for name, a, b in rows:
        print(f"  {name:28s}{med(a):10.2f}{med(b):10.2f}{med(a) / med(b):8.2f}")
    paired = ours_tot / plain_tot
    print(f"\n  total ratio, per repeat: median {statistics.median(paired):.2f} "
          f"(min {paired.min():.2f}, max {paired.max():.2f}); target <= 1.25")
    print("\nbreakdown of ours (ms):")
    T["diag yolk term"] = T["diag K only"] - T["diag K bulk"]
    for name, key in (("one back-solve with K (again)", "diag back-solve"),
                      ("J.mult (MATPYTHON)", "diag J.mult"),
                      ("K.mult", "diag K.mult"), ("border vector B (in the residual)", "diag border"),
                      ("yolk volume", "diag volume"),
                      ("K matrix alone (with yolk)", "diag K only"), ("K bulk (active strain only)", "diag K bulk"),
                      ("yolk Hessian term (difference)", "diag yolk term")):
        if key in T:
            print(f"  {name:34s}{med(T[key]):8.2f}")

for obj in (ksp_plain, K_plain, b_plain, dx_plain, K_bulk, border_tmp, z_tmp, y_tmp, dx_ours):
    obj.destroy()
p.destroy()  # also clears its own options; then ours
for key in [k for k in opts.getAll() if k.startswith("plain_")]:
    opts.delValue(key)
