"""Newton's SNES types other than the default line search: PETSc's trust region runs on the bordered
problem (its Cauchy point needs J^T, the bordered matrix's own product: it is symmetric), and a
scene whose self-contact relies on the line search's pre-check is told when it has none; a type
that never asks for the matrix fails as a solver does."""

import pytest
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs.runner import check_scene, run

TRUST_REGION = "solver.petsc_options.snes_type=newtontr"


def test_the_trust_region_converges_to_the_line_search_answer(tmp_path):
    rows = {}
    for name, extra in (("ls", []), ("tr", [TRUST_REGION])):
        res = run(load_scene("configs/smoke.yaml", extra), tmp_path / name, MPI.COMM_WORLD)
        assert res.status == "completed", res.reason
        rows[name] = res.rows
    # (its radius starts small and grows slowly: it cuts steps the line search takes whole)
    assert rows["tr"][-1]["tau"] == rows["ls"][-1]["tau"] == pytest.approx(0.6)
    for key in ("h", "g", "yolk_pressure"):
        assert rows["tr"][-1][key] == pytest.approx(rows["ls"][-1][key], rel=1e-6), key  # to its tolerance


def test_a_self_contact_without_the_line_search_pre_check_is_warned_of():
    ring = ["geometry.symmetry=full"]  # a full 2D ring: apical self-contact by default
    assert load_scene("configs/cross_section_2d.yaml", ring).self_contact_surfaces == ["apical"]
    [warning] = check_scene(load_scene("configs/cross_section_2d.yaml", [*ring, TRUST_REGION]), MPI.COMM_WORLD)
    assert warning.startswith("solver.petsc_options.snes_type: only newtonls calls the line search's pre-check")
    assert check_scene(load_scene("configs/cross_section_2d.yaml", ring), MPI.COMM_WORLD) == []
    # no self-contact, nothing to lose
    assert check_scene(load_scene("configs/smoke.yaml", [TRUST_REGION]), MPI.COMM_WORLD) == []


@pytest.mark.parametrize("snes_type", ["nrichardson", "ncg"])
def test_a_type_that_never_asks_for_the_matrix_fails_as_a_solver_does(snes_type, tmp_path):
    """The membrane's penalty corrects each Newton step with the factorisation of its iterate; a
    matrix-free SNES type has none, and its run ends as a solver failure, not as a bug."""
    res = run(load_scene("configs/smoke.yaml", [f"solver.petsc_options.snes_type={snes_type}"]), tmp_path,
              MPI.COMM_WORLD)
    assert res.status == "failed" and res.reason.startswith("Newton failed (SNES reason"), res.reason
