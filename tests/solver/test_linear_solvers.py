"""The iterative linear solver (Krylov + GAMG with the rigid body modes) gives the direct
solver's answer, with the yolk and the membrane's held nodes; serial and under mpirun."""

import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

GAMG = ["solver.petsc_options.ksp_type=cg", "solver.petsc_options.pc_type=gamg", "solver.petsc_options.ksp_rtol=1e-12",
        "solver.petsc_options.ksp_max_it=1000"]
CONTACT = ["vitelline.enabled=true", "yolk.enabled=true", "yolk.method=lagrange"]


@pytest.mark.mpi
@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
@pytest.mark.slow
def test_gamg_matches_the_direct_solver(base, tmp_path, shared_path):
    rows = {}
    for name, extra in (("direct", []), ("gamg", GAMG)):  # direct: the default MUMPS LDL^T
        sc = scene(base, *CONTACT, *extra, "output.xdmf=false")
        result = run(sc, shared_path / name, MPI.COMM_WORLD)
        assert result.status == "completed", result.reason
        rows[name] = result.rows[-1]
    assert rows["direct"]["h"] > 0.5  # a furrow to compare
    assert rows["direct"]["contact_held"] > 0
    for key in ("h", "g", "yolk_pressure", "min_det_F"):
        assert rows["gamg"][key] == pytest.approx(rows["direct"][key], rel=1e-6, abs=1e-8), key


@pytest.mark.parametrize("base, modes", [(COARSE_2D, 3), (COARSE_3D, 6)], ids=["2d", "3d"])
@pytest.mark.slow
def test_gamg_gets_orthonormal_rigid_body_modes(base, modes):
    sim = Simulation(scene(base, *CONTACT, *GAMG), MPI.COMM_WORLD)
    try:
        sim.apply_tau(0.2)
        assert sim.solve_step().converged
        assert sim.problem.reduction.active  # the modes pass through the held nodes' frames
        vectors = sim.problem.Kr.getNearNullSpace().getVecs()
        assert len(vectors) == modes
        for i, v in enumerate(vectors):
            for j, w in enumerate(vectors):
                assert v.dot(w) == pytest.approx(float(i == j), abs=1e-12)
    finally:
        sim.destroy()


@pytest.mark.slow
def test_direct_solver_carries_no_modes():
    sim = Simulation(scene(COARSE_3D, *CONTACT), MPI.COMM_WORLD)
    try:
        assert sim.problem.rigid_modes == []
    finally:
        sim.destroy()
