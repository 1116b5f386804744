"""The predictors (load.predictor): each load step starts from the extrapolation of the last two
converged states (secant) or from the last one moved along the path's tangent (tangent), which
changes where Newton starts, never where it ends."""

import pytest
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs.runner import run


@pytest.mark.parametrize("other", ["secant", "tangent"])
def test_a_predictor_saves_newton_iterations_and_changes_no_answer(tmp_path, other):
    results = {}
    for predictor in ("none", other):
        scene = load_scene("configs/cross_section_2d.yaml", ["preset=paper", "mesh.size=6", "load.steps=10",
                                                              f"load.predictor={predictor}", "output.xdmf=false"])
        res = run(scene, tmp_path / predictor, MPI.COMM_SELF)
        assert res.ok, res.reason
        results[predictor] = res.rows
    none, secant = results["none"], results[other]
    assert [r["tau"] for r in secant] == [r["tau"] for r in none]  # the same steps, no cut
    for a, b in zip(none, secant):  # converged to snes_rtol 1e-9 from either start
        assert b["h"] == pytest.approx(a["h"], rel=1e-7) and b["g"] == pytest.approx(a["g"], rel=1e-7)
    # the first step has no secant (one converged state only) and no factorisation for the
    # tangent: it starts where none does
    assert secant[0]["newton_iterations"] == none[0]["newton_iterations"]
    assert sum(r["newton_iterations"] for r in secant) < sum(r["newton_iterations"] for r in none)
