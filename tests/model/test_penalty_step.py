"""The penalty springs' set of the linearised Newton step (vitelline.penalty_step_solves): the step
that Woodbury's identity gives with the factorisation, and whole runs that end where they did in
fewer Newton iterations."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.contact import SPRING_ONSET
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

# the default preset's 2D reference: the penalty membrane and the penalty closure on the mirror plane
REFERENCE_2D = ["output.xdmf=false"]


@pytest.mark.mpi
def test_the_linearised_springs_set_ends_every_step_where_newton_did_in_fewer_iterations(shared_path):
    rows = {}
    for solves in (0, 64):
        sc = load_scene("configs/cross_section_2d.yaml", [*REFERENCE_2D, f"vitelline.penalty_step_solves={solves}"])
        assert sc.vitelline.method == "penalty"
        res = run(sc, shared_path / str(solves), MPI.COMM_WORLD)
        assert res.ok, res.reason
        rows[solves] = res.rows
    plain, corrected = rows[0], rows[64]
    # the same converged states, to the Newton tolerance, at every step both made
    by_tau = {round(r["tau"], 9): r for r in plain}
    common = [r for r in corrected if round(r["tau"], 9) in by_tau]
    assert len(common) >= 5
    for r in common:
        a = by_tau[round(r["tau"], 9)]
        assert r["h"] == pytest.approx(a["h"], rel=1e-7) and r["g"] == pytest.approx(a["g"], rel=1e-7)
    assert corrected[-1]["closure_tau"] == pytest.approx(plain[-1]["closure_tau"], abs=1e-12)
    # measured: 79 Newton iterations (one failed attempt) against 37; the zone's edge no longer
    # moves one node an iteration
    its = {k: sum(r["newton_iterations"] for r in v) for k, v in rows.items()}
    assert its[64] <= 0.6 * its[0], its


def _stepped_ring(*overrides):
    """A coarse 2D ring one load step in, with the penalty membrane, its Jacobian factorised."""
    sim = Simulation(scene(COARSE_2D, "vitelline.enabled=true", "vitelline.method=penalty", "yolk.method=lagrange",
                           *overrides), MPI.COMM_WORLD)
    sim.apply_tau(0.2)
    assert sim.solve_step().converged
    sim.problem.linearise()
    return sim


@pytest.mark.mpi
@pytest.mark.parametrize("solver", ["direct", "iterative"])
def test_many_right_hand_sides_at_once_are_the_block_elimination_of_each(solver):
    """back_solve_columns (MatMatSolve with a direct solver) against one back_solve per column,
    the yolk's border included; the Dirichlet rows of the columns zero, as a reduced vector's are."""
    options = [] if solver == "direct" else [
        "solver.petsc_options.ksp_type=cg", "solver.petsc_options.pc_type=jacobi", "solver.petsc_options.ksp_rtol=1e-13",
        "solver.petsc_options.ksp_max_it=20000"]
    sim = _stepped_ring(*options)
    p = sim.problem
    assert p.n_extra == 1  # the yolk's pressure
    rng = np.random.default_rng(7 + MPI.COMM_WORLD.rank)
    columns = rng.standard_normal((p.n_owned, 3))
    ref = []
    for j in range(3):
        x = p.newton_vector(columns[:, j], [0.0])
        columns[:, j] = x.getArray(readonly=True)[: p.n_owned]  # the Dirichlet rows zeroed
        z = x.duplicate()
        p.back_solve(x, z)
        a = z.getArray(readonly=True)
        extra = MPI.COMM_WORLD.bcast(a[p.n_owned:].copy() if MPI.COMM_WORLD.rank == 0 else None, root=0)
        ref.append((a[: p.n_owned].copy(), extra))
        x.destroy()
        z.destroy()
    zu, zl = p.back_solve_columns(columns)
    scale = max(MPI.COMM_WORLD.allreduce(float(np.abs(r[0]).max()), op=MPI.MAX) for r in ref)
    tol = 1e-10 if solver == "direct" else 1e-6
    for j, (ru, rl) in enumerate(ref):
        assert MPI.COMM_WORLD.allreduce(float(np.abs(zu[:, j] - ru).max()), op=MPI.MAX) <= tol * scale
        assert zl[:, j] == pytest.approx(rl, rel=tol, abs=tol * scale)


@pytest.mark.mpi
def test_the_corrected_step_solves_newtons_system_with_the_springs_it_leaves_on():
    """The first Newton step of a load step, corrected: with the springs its linearised gaps say
    are on (J' = J + sum s_i u_i u_i^T, F' = F + sum s_i c_i u_i over the springs it changed), it
    solves J' step = F', and the plain step, which changes some, does not."""
    sim = Simulation(load_scene("configs/cross_section_2d.yaml", ["vitelline.penalty_step_solves=1000"]), MPI.COMM_WORLD)
    sim.apply_tau(0.38)  # the 2D reference's first step
    assert sim.solve_step().converged
    p, contact, comm = sim.problem, sim.contact, MPI.COMM_WORLD
    sim.apply_tau(0.76)
    p.read_fields(p.x)
    p.snes_residual(None, p.x, p.F)
    p.snes_jacobian(None, p.x, p.J, p.J)
    step = p.F.duplicate()
    p.back_solve(p.F, step)
    plain = step.copy()
    p.snes_precheck(p.x, step)
    gap, normal, on0 = contact._springs_at(sim.u)
    dofs = contact.nodes[:, None] * contact.bs + np.arange(contact.bs)
    root_k = np.sqrt(contact.stiffness)
    pull = np.where(contact.bilateral, gap, gap - SPRING_ONSET)  # a one-sided spring's force starts at its onset
    misfit = {}
    for name, vec in (("plain", plain), ("corrected", step)):
        y = vec.getArray(readonly=True)[: p.n_owned]
        on = (gap - np.einsum("ij,ij->i", normal, y[dofs]) > SPRING_ONSET) | (contact.bilateral & on0)
        out = p.F.duplicate()
        p.J.mult(vec, out)  # J step, then the changed springs' terms
        a = out.getArray()
        for i in np.flatnonzero(on != on0):
            s = 1.0 if on[i] else -1.0
            u = root_k[i] * normal[i]
            a[dofs[i]] += s * u * (u @ y[dofs[i]] - root_k[i] * pull[i])
        out.axpy(-1.0, p.F)
        misfit[name] = (out.norm() / p.F.norm(), comm.allreduce(int(np.sum(on != on0))))
        out.destroy()
    assert misfit["plain"][1] > 0  # the plain step carries springs the set would change
    assert misfit["plain"][0] > 1e-3
    assert misfit["corrected"][0] < 1e-9, misfit
    for vec in (plain, step):
        vec.destroy()


def test_an_attempt_that_fails_with_the_linearised_springs_is_made_again_without_them(tmp_path):
    """A force-driven ring at its node fold (force_profiles_2d_ramp's gaussian of width 45 um): the
    corrected steps carry a Newton iterate through an element at the step where the plain ones
    converge to the fold, so the attempt is made again without them and the run stops at its
    located fold, the model's limit, as it did before the correction (not a Newton failure)."""
    sc = load_scene("configs/force_2d.yaml", ["load.stop_at_closure=true", "load.steps=20",
                                              "forces.apical_tension.profile=gaussian", "forces.apical_tension.width=45",
                                              "forces.apical_tension.magnitude=159652", "output.xdmf=false"])
    assert sc.vitelline.penalty_step_solves > 0
    res = run(sc, tmp_path / "g45", MPI.COMM_SELF)
    assert res.stopped, (res.status, res.reason)
    assert "min_det_F_nodes" in res.reason and res.rows[-1]["tau"] == pytest.approx(0.325, abs=2e-3)


@pytest.mark.parametrize("corrected", [0, 2])
def test_a_failed_attempt_is_made_again_without_the_springs_only_if_they_changed_a_step(monkeypatch, corrected):
    """PenaltyContact.solve_step: an attempt that fails after the springs' set changed some of its
    Newton steps is made once more without it (the two records joined); one whose steps it never
    changed is not, since without it Newton would take the same iterates (each of the default
    preset's full 3D body's attempts stalled against the self-contact's limit ran twice, to the same
    residuals)."""
    from vfurrow_fenicsx.model.contact import ContactConstraints, PenaltyContact
    from vfurrow_fenicsx.solver.bordered import StepRecord

    sim = Simulation(load_scene("configs/cross_section_2d.yaml", ["mesh.size=12", "output.xdmf=false"]), MPI.COMM_SELF)
    contact = sim.contact
    assert isinstance(contact, PenaltyContact) and contact.step_solves > 0
    budgets = []

    def attempt(self, problem):  # a failed attempt whose steps the springs' set changed `corrected` times
        budgets.append(self.step_solves)
        self.corrected += corrected if self.step_solves > 0 else 0
        return StepRecord(False, -5, 3, [1.0, 2.0, 3.0], 3, 0.0)

    monkeypatch.setattr(ContactConstraints, "solve_step", attempt)
    rec = contact.solve_step(sim.problem)
    assert not rec.converged and rec.reason == -5
    if corrected:
        assert budgets == [contact.step_solves, 0] and rec.iterations == 6  # made again without them
    else:
        assert budgets == [contact.step_solves] and rec.iterations == 3
    assert contact.step_solves > 0  # the budget is back
    sim.destroy()
