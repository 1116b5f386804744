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



def test_a_step_from_a_worse_prediction_converges_to_its_unpredicted_starts_tolerance(tmp_path, monkeypatch):
    """Every prediction made three times the tangent's move (|R| far above the last state's):
    each step still ends within the Newton tolerance of its unpredicted start, rtol times that
    start's |R| (the problem's ``reference_norm``, set by the stepper), and the answers are the
    unpredicted run's."""
    from vfurrow_fenicsx.solver.bordered import EquilibriumProblem

    predict, solve = EquilibriumProblem.predict, EquilibriumProblem.solve
    ends = []

    def overshoot(self):
        start = self.x.copy()
        unpredicted = predict(self)
        self.x.axpy(2.0, self.x - start)
        self.write_fields(self.x)
        start.destroy()
        return unpredicted

    def watched(self):
        reference = self.reference_norm
        record = solve(self)
        if reference is not None and record.converged:
            rtol, atol, _, _ = self.snes.getTolerances()
            ends.append((record.residuals[0], record.residuals[-1], max(atol, rtol * reference)))
        return record

    rows = {}
    for predictor in ("none", "tangent"):
        if predictor == "tangent":
            monkeypatch.setattr(EquilibriumProblem, "predict", overshoot)
            monkeypatch.setattr(EquilibriumProblem, "solve", watched)
        scene = load_scene("configs/cross_section_2d.yaml", ["preset=paper", "mesh.size=6", "load.steps=10",
                                                              f"load.predictor={predictor}", "output.xdmf=false"])
        res = run(scene, tmp_path / predictor, MPI.COMM_SELF)
        assert res.ok, res.reason
        rows[predictor] = res.rows
    assert len(ends) >= 8 and all(last <= tolerance for _, last, tolerance in ends)
    # and the predicted start's own rtol test would have been looser at half the solves or more
    assert sum(tolerance < 1e-9 * first for first, _, tolerance in ends) >= 0.5 * len(ends)
    for a in rows["none"]:
        b = next(r for r in rows["tangent"] if r["tau"] == a["tau"])
        assert b["h"] == pytest.approx(a["h"], rel=1e-8) and b["g"] == pytest.approx(a["g"], rel=1e-8)
