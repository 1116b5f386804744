"""The Newton matrix of the displacement block is symmetric, whatever the scene puts in it:
every term is the Hessian of a potential (the strain energy with its active strain, the
yolk's pressure times the volume, the penalty membrane's springs), and the null-space
membrane reduces it congruently, curvature term included. The default linear solver, MUMPS's
LDL^T (``pc_type: cholesky``), relies on it; it gives LU's answer."""

import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, matrix_asymmetry, scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

CONTACT = ["vitelline.enabled=true", "load.tau_end=1.2", "load.steps=3"]
SCENES = {
    "3d-nullspace-membrane": (COARSE_3D, CONTACT),
    "3d-penalty-membrane": (COARSE_3D, [*CONTACT, "vitelline.method=penalty"]),
    "3d-paper-forms": (COARSE_3D, [*CONTACT, "active.frame=parent", "active.wedge=paper"]),
    "3d-two-layers-penalty-yolk": (COARSE_3D, ["mesh.layers=2", "geometry.border_width=20", "yolk.method=penalty"]),
    "2d-nullspace-membrane-Q2": (COARSE_2D, [*CONTACT, "mesh.degree=2"]),
}


@pytest.mark.mpi
@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.slow
def test_the_reduced_newton_matrix_is_symmetric(name):
    base, extra = SCENES[name]
    sim = Simulation(scene(base, *extra), MPI.COMM_WORLD)
    p = sim.problem
    seen = []

    def check(tau, record):
        p.snes_jacobian(p.snes, p.x, p.J, p.J)  # K and its reduction at the converged point
        held = sim.contact.counts()[0] if sim.contact is not None else 0
        seen.append((tau, held, matrix_asymmetry(p.Kr)))

    try:
        sim.stepper(on_step=check).run()
    finally:
        p.destroy()
    assert seen and seen[-1][0] == pytest.approx(sim.scene.load.tau_end)
    if "membrane" in name:
        assert seen[-1][1] > 0  # the membrane holds nodes: its terms are in Kr
    for tau, _, asymmetry in seen:
        assert asymmetry < 1e-13, (tau, asymmetry)


@pytest.mark.mpi
@pytest.mark.slow
def test_the_default_ldlt_gives_the_lu_answer(shared_path):
    rows = {}
    for name, extra in (("ldlt", []), ("lu", ["solver.petsc_options.pc_type=lu"])):
        sc = scene(COARSE_3D, *CONTACT, *extra, "output.xdmf=false")
        assert sc.solver.petsc_options["pc_type"] == ("cholesky" if name == "ldlt" else "lu")
        result = run(sc, shared_path / name, MPI.COMM_WORLD)
        assert result.status == "completed", result.reason
        rows[name] = result.rows
    assert rows["ldlt"][-1]["h"] > 0.5
    for a, b in zip(rows["ldlt"], rows["lu"], strict=True):
        assert a["newton_iterations"] == b["newton_iterations"]
        for key in ("h", "g", "yolk_pressure", "min_det_F"):
            assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12), key
