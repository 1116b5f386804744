"""Sliding contact with the vitelline membrane and furrow closure on the mirror plane."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, jacobian_mismatch, scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

MEMBRANE = ["vitelline.enabled=true"]


@pytest.mark.slow
def test_no_node_crosses_the_membrane(tmp_path):
    sc = scene(COARSE_3D, *MEMBRANE, "geometry.symmetry=quarter", "load.tau_end=0.9", "load.steps=3")
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.ok
    for row in res.rows:
        assert row["max_penetration"] <= sc.vitelline.tolerance
        assert row["contact_held"] > 0 and row["contact_free"] > 0  # the ventral side detached
    assert res.rows[0]["active_set_changes"] > 0
    assert res.rows[-1]["h"] > 1.0  # the furrow is measured from the membrane


def _settled(sc, tau):
    sim = Simulation(sc, MPI.COMM_SELF)
    sim.apply_tau(tau)
    assert sim.solve_step().converged
    return sim


@pytest.mark.slow
def test_newton_is_quadratic_on_the_bspline_membrane():
    sc = scene(COARSE_3D, *MEMBRANE, "geometry.symmetry=quarter", "solver.petsc_options.snes_linesearch_type=basic",
               "solver.petsc_options.snes_rtol=1e-14", "solver.petsc_options.snes_atol=1e-11")
    sim = _settled(sc, 0.3)
    sim.apply_tau(0.33)  # a new step with the settled active set
    rec = sim.problem.solve()
    assert rec.converged
    r = [v for v in rec.residuals if v > 1e-8]
    orders = [np.log(r[k + 1] / r[k]) / np.log(r[k] / r[k - 1]) for k in range(1, len(r) - 1)]
    assert max(orders[-2:]) >= 1.8, (rec.residuals, orders)
    sim.problem.destroy()


@pytest.mark.parametrize("base, extra", [(COARSE_3D, ["geometry.symmetry=quarter"]), (COARSE_2D, [])])
@pytest.mark.slow
def test_reduced_jacobian_matches_finite_differences(base, extra):
    """At a converged contact state the reduced Jacobian, curvature term included, is the
    derivative of the reduced residual."""
    sim = _settled(scene(base, *MEMBRANE, *extra), 0.4)
    p = sim.problem
    x = p.x
    p.read_fields(x)  # rebases the contact frames at the converged point
    p.snes_residual(None, x, p.F)
    p.snes_jacobian(None, x, p.J, p.J)
    assert sim.contact.active
    rng = np.random.default_rng(0)
    a = rng.normal(size=x.getLocalSize())
    c = sim.contact
    a[(c.nodes[:, None] * c.bs + np.arange(c.bs))[c.locked]] = 0.0
    mismatch, scale = jacobian_mismatch(p, a, 1e-5)
    assert mismatch < 1e-6 * scale
    # without the curvature term the match is lost: the term is really there
    p.snes_residual(None, x, p.F)
    c.curvature[:] = 0.0
    p.snes_jacobian(None, x, p.J, p.J)
    assert jacobian_mismatch(p, a, 1e-5)[0] > 1e-5 * scale
    p.destroy()


@pytest.mark.mpi
@pytest.mark.slow
def test_half_and_full_bodies_agree_with_the_membrane(tmp_path_factory):
    world = MPI.COMM_WORLD
    rows = {}
    for sym in ("full", "half"):
        folder = world.bcast(str(tmp_path_factory.mktemp(sym)) if world.rank == 0 else None)
        sc = scene(COARSE_3D, *MEMBRANE, f"geometry.symmetry={sym}", "load.tau_end=1.2", "load.steps=4")
        res = run(sc, folder, world)
        assert res.ok
        rows[sym] = res.rows[-1]
    assert rows["half"]["h"] > 5 and rows["half"]["g"] > 50  # a furrow to measure
    assert rows["full"]["contact_reaction_total"] == pytest.approx(2 * rows["half"]["contact_reaction_total"], rel=1e-6)
    for key in ("h", "g", "h_over_g", "yolk_pressure", "min_det_F", "max_penetration"):
        assert rows["full"][key] == pytest.approx(rows["half"][key], rel=1e-6, abs=1e-8), key
    # the membrane leaves the rotation about z; the full body's one pin carries no load
    assert rows["full"]["pin_reaction"] < 1e-6


@pytest.mark.mpi
@pytest.mark.slow
def test_ranks_agree_with_the_membrane(tmp_path_factory):
    world = MPI.COMM_WORLD
    sc = scene(COARSE_3D, *MEMBRANE, "geometry.symmetry=half")
    folder = world.bcast(str(tmp_path_factory.mktemp("w")) if world.rank == 0 else None)
    par_run, ser_run = run(sc, folder, world), run(sc, tmp_path_factory.mktemp(f"s{world.rank}"), MPI.COMM_SELF)
    assert par_run.ok and ser_run.ok
    par, ser = par_run.rows, ser_run.rows
    assert len(par) == len(ser)
    for p, s in zip(par, ser):
        for key in ("h", "g", "yolk_pressure", "contact_held", "contact_free", "active_set_changes"):
            assert p[key] == pytest.approx(s[key], rel=1e-7, abs=1e-9), key
        # the last residual of a step can land within round-off of snes_rtol |R0|, where the
        # ranks' summation order decides whether one more iteration is taken
        assert abs(p["newton_iterations"] - s["newton_iterations"]) <= 1


@pytest.mark.slow
def test_unsettled_active_set_fails_clearly(tmp_path):
    sc = scene(COARSE_3D, *MEMBRANE, "geometry.symmetry=quarter", "vitelline.max_sweeps=1", "load.max_cuts=1")
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.status == "failed" and "active set did not settle" in res.reason


def test_furrow_closes_on_the_mirror_plane(tmp_path):
    # a strong wedge on the 2D half ring closes the furrow: the flanks meet at x = 0
    sc = scene(COARSE_2D, "active.rate_ac=1.0", "load.tau_end=1.6", "load.steps=8",
               "load.check_node_det_F=false")  # the coarse shell's corners fold from tau 1.2
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.ok
    last = res.rows[-1]
    assert last["furrow_closed"] == 1.0 and last["contact_held"] > 0
    assert last["max_penetration"] <= sc.vitelline.tolerance


@pytest.mark.slow
def test_faceted_membrane_needs_more_newton_work(tmp_path):
    """The paper's claim: a faceted membrane (kinked normals, no curvature) makes sliding
    contact harder for Newton than the smooth B-spline one."""
    work = {}
    for surface in ("bspline", "faceted"):
        sc = scene(COARSE_2D, *MEMBRANE, f"vitelline.surface={surface}", "load.tau_end=0.4", "load.steps=2")
        res = run(sc, tmp_path / surface, MPI.COMM_WORLD)
        attempts = res.record["steps"] + res.record["failed_attempts"]
        work[surface] = sum(len(a["residuals"]) for a in attempts)
        for row in res.rows:
            assert row["max_penetration"] <= sc.vitelline.tolerance
    assert work["faceted"] > work["bspline"]


@pytest.mark.slow
def test_penalty_tends_to_the_nullspace_solution(tmp_path):
    exact = run(scene(COARSE_2D, *MEMBRANE), tmp_path / "ns", MPI.COMM_WORLD).rows[-1]
    pens, diffs = [], []
    for factor in (1e3, 1e5):  # pressures of penalty E / thickness per um of penetration
        res = run(scene(COARSE_2D, *MEMBRANE, "vitelline.method=penalty", f"vitelline.penalty={factor}"),
                  tmp_path / f"p{factor}", MPI.COMM_WORLD)
        assert res.ok
        pens.append(max(r["max_penetration"] for r in res.rows))
        diffs.append(abs(res.rows[-1]["h"] - exact["h"]))
    assert pens[0] > 20 * pens[1] > 0 and diffs[1] < diffs[0]
    assert exact["max_penetration"] <= 1e-9  # the null-space method has none
