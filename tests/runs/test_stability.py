"""The fast classes of the stability matrix (configs/studies/stability_2d.yaml, docs/stability.md)
on the 2D ring of configs/cross_section_2d.yaml: every case converges (step cuts allowed) or
stops cleanly (status failed, a one-line reason, exit status 1, every converged step kept and
passing the checks); none ends with a wrong answer and a zero exit."""

import csv
import json

import pytest
from mpi4py import MPI

from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.material import NeoHookean
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs import checks
from vfurrow_fenicsx.runs.runner import run

BASE = "configs/cross_section_2d.yaml"
PAPER = ["preset=paper", "mesh.size=6"]  # the ring of docs/stability.md: the paper's discretisation at size 6


def _run(folder, *overrides, xdmf=False):
    sc = load_scene(BASE, [*PAPER, *overrides, f"output.xdmf={'true' if xdmf else 'false'}"])
    res = run(sc, folder, MPI.COMM_WORLD)
    _assert_clean(res, sc, folder)
    return res


def _assert_clean(res, sc, folder):
    """Completed to tau_end, or failed with a one-line reason; the files agree with the rows,
    and every kept row passes every check."""
    record = json.loads((folder / "run.json").read_text())
    assert res.status in ("completed", "failed") and record["status"] == res.status
    if res.ok:
        assert record["tau_reached"] == pytest.approx(sc.load.tau_end)
    else:
        assert res.reason and "\n" not in res.reason and not res.reason.startswith("internal error")
    assert record["converged_steps"] == len(res.rows) == len(record["steps"])
    if res.rows:
        with (folder / "observables.csv").open() as f:
            assert [float(r["tau"]) for r in csv.DictReader(f)] == pytest.approx([r["tau"] for r in res.rows])
    for row in res.rows:
        assert [c.name for c in checks.evaluate(sc, row) if not c.ok] == []


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("ref")).rows[-1]


@pytest.mark.parametrize("alpha", ["0", "20", "inf"])
@pytest.mark.slow
def test_alpha_extremes_converge_to_shallower_furrows(tmp_path, reference, alpha):
    extra = ["active.rate_el=0.15"] if alpha == "0" else []
    res = _run(tmp_path, f"active.alpha={alpha}", *extra)
    assert res.ok
    assert 5 < res.rows[-1]["h"] < reference["h"]  # alpha = 4 is the deepest of the three


@pytest.mark.slow
def test_the_whole_tau_range_in_one_load_step(tmp_path, reference):
    res = _run(tmp_path, "load.steps=1")
    assert res.ok and res.record["failed_attempts"]  # it gets there by cutting the step
    assert res.rows[-1]["h"] == pytest.approx(reference["h"], rel=1e-5)  # and to the 19-step answer


@pytest.mark.parametrize("E", [1.0, 1.0e6])
@pytest.mark.slow
def test_young_modulus_extremes_give_the_same_shape(tmp_path, reference, E):
    res = _run(tmp_path, f"material.E={E}")
    assert res.ok
    final = res.rows[-1]
    assert final["h"] == pytest.approx(reference["h"], rel=1e-8)
    assert final["g"] == pytest.approx(reference["g"], rel=1e-8)
    assert final["yolk_pressure"] == pytest.approx(reference["yolk_pressure"] * E / 1000.0, rel=1e-6)


@pytest.mark.slow
def test_nu_0499_converges_or_stops_cleanly(tmp_path):
    res = _run(tmp_path, "material.nu=0.499")
    assert res.record["failed_attempts"]  # near incompressibility costs step cuts either way
    if not res.ok:
        assert res.reason.startswith(("Newton failed", "the contact active set did not settle"))
        assert res.rows and res.rows[-1]["tau"] > 1.0


@pytest.mark.slow
def test_locking_shows_as_a_q1_q2_gap_that_grows_with_nu(tmp_path):
    """One Q1 layer against one Q2 layer at tau = 1: within 2 % at nu = 0.3, over 20 % at 0.45."""
    h = {}
    for nu in ("0.3", "0.45"):
        for degree in ("1", "2"):
            res = _run(tmp_path / f"{nu}_{degree}", f"material.nu={nu}", f"mesh.degree={degree}", "load.tau_end=1.0",
                       "load.steps=10")
            assert res.ok
            h[nu, degree] = res.rows[-1]["h"]
    assert abs(h["0.3", "1"] / h["0.3", "2"] - 1) < 0.02
    assert h["0.45", "1"] / h["0.45", "2"] - 1 > 0.2


@pytest.mark.parametrize("factor", ["1.0e+8", "1.0e+4"])
@pytest.mark.slow
def test_a_stiff_yolk_penalty_is_the_exact_multiplier(tmp_path, reference, factor):
    res = _run(tmp_path, "yolk.method=penalty", f"yolk.penalty={factor}")
    assert res.ok
    assert abs(res.rows[-1]["yolk_volume_error"]) < 1e-5
    assert res.rows[-1]["h"] == pytest.approx(reference["h"], rel=1e-4)


@pytest.mark.parametrize("section, check", [("yolk", "yolk_volume_error"), ("vitelline", "max_penetration")])
def test_a_weak_penalty_stops_at_its_check_not_with_a_wrong_answer(tmp_path, section, check):
    # before the checks these completed: yolk volume -24 % and h 62.7 um (for 39.4), or the
    # ring 2.2 um inside the membrane
    res = _run(tmp_path, f"{section}.method=penalty", f"{section}.penalty=1.0e-2")
    assert not res.ok and res.reason.startswith(f"check {check} failed at tau = 0.1 (step 1)")


@pytest.mark.slow
def test_a_stiff_membrane_penalty_converges_or_stops_cleanly(tmp_path):
    res = _run(tmp_path, "vitelline.method=penalty", "vitelline.penalty=1.0e+10")
    if not res.ok:  # docs/stability.md: Newton cycles between two active sets at the first step, or, with
        # the atol of its spring (0.08), a step passes Newton whose yolk row is not solved to its check
        assert res.reason.startswith(("Newton failed", "check yolk_volume_error failed"))


def test_the_absolute_tolerance_follows_the_stiffness():
    """atol = solver.atol_displacement x the residual of a unit displacement of the stiffest dof:
    lambda / E raises it as nu -> 0.5, the penalty membrane's spring where it is stiffer; a
    scene's own snes_atol is used as it is."""
    sims = {name: Simulation(load_scene(BASE, [*PAPER, *sets]), MPI.COMM_WORLD) for name, sets in (
        ("ref", []), ("nu", ["material.nu=0.499"]), ("E", ["material.E=1e6"]),
        ("spring", ["vitelline.method=penalty", "vitelline.penalty=1e4"]),
        ("given", ["solver.petsc_options.snes_atol=1e-7"]), ("factor", ["solver.atol_displacement=1e-9"]))}
    ref = sims["ref"]
    assert ref.absolute_tolerance == pytest.approx(2.5e-11 * ref.stiffness_scale)
    assert 1e-10 < ref.absolute_tolerance < 1e-9 and ref.problem.absolute_tolerance == ref.absolute_tolerance
    lame = {nu: NeoHookean.lame(1.0, nu) for nu in (0.3, 0.499)}
    stiffer = (lame[0.499][1] + 2 * lame[0.499][0]) / (lame[0.3][1] + 2 * lame[0.3][0])  # (lambda + 2 mu) / E: 124
    assert sims["nu"].stiffness_scale / ref.stiffness_scale == pytest.approx(stiffer, rel=0.05)
    assert sims["E"].absolute_tolerance == pytest.approx(ref.absolute_tolerance, rel=1e-12)  # the energy is over E
    assert sims["spring"].stiffness_scale == pytest.approx(sims["spring"].contact.largest_spring())  # the stiffest node
    assert sims["spring"].stiffness_scale > ref.stiffness_scale
    assert sims["given"].absolute_tolerance == 1e-7 == sims["given"].problem.absolute_tolerance
    assert sims["factor"].absolute_tolerance == pytest.approx(1e-9 * ref.stiffness_scale)
    for sim in sims.values():
        sim.destroy()


@pytest.mark.slow
def test_the_scaled_tolerance_lets_a_stiff_membrane_penalty_converge(tmp_path, reference):
    """A penalty of 2e6 (node springs of about 4e5 on this 6 um ring) stalls at the first step on
    its residual's round-off floor (k x 1e-14 um) above a fixed atol of 1e-9; scaled, it
    converges to the null-space answer."""
    res = _run(tmp_path / "scaled", "vitelline.method=penalty", "vitelline.penalty=2.0e+6")
    assert res.ok and not res.record["failed_attempts"]
    assert res.record["stiffness_scale"] > 1e5  # the stiffest node's spring, not the elastic rows
    assert res.record["snes_atol"] == pytest.approx(2.5e-11 * res.record["stiffness_scale"])
    assert res.rows[-1]["h"] == pytest.approx(reference["h"], rel=1e-6)
    fixed = _run(tmp_path / "fixed", "vitelline.method=penalty", "vitelline.penalty=2.0e+6",
                 "solver.petsc_options.snes_atol=1e-9")
    assert not fixed.ok and fixed.reason.startswith("Newton failed") and not fixed.rows


@pytest.mark.slow
def test_yolk_fraction_extremes(tmp_path, reference):
    h = {}
    for f in ("-0.1", "0.1"):
        res = _run(tmp_path / f, f"yolk.volume_fraction={f}")
        assert res.ok
        final = res.rows[-1]
        assert final["yolk_volume_target"] == pytest.approx((1 + float(f)) * reference["yolk_volume_target"], rel=1e-12)
        assert abs(final["yolk_volume_error"]) < 1e-9
        h[f] = final["h"]
    assert h["-0.1"] > reference["h"] > h["0.1"]  # a smaller yolk lets the furrow go deeper


@pytest.mark.slow
def test_the_coarsest_usable_mesh(tmp_path, reference):
    res = _run(tmp_path, "mesh.size=20")
    assert res.ok and res.rows[-1]["h"] == pytest.approx(reference["h"], rel=0.02)


@pytest.mark.slow
def test_the_wedges_beyond_their_limits_stop_cleanly(tmp_path, capsys):
    """tau to 3.5: the cells' apical corners invert between tau 1.95 and 1.96 with the paper's wedge
    (2.25-2.26 with the exponential one; the folding step is bisected) while the quadrature points
    stay above 0.29: stopped at the model's limit (exit 3), the converged steps kept, readable by ``plot``."""
    out = tmp_path / "run"
    capsys.readouterr()
    sets = [a for k in [*PAPER, "load.tau_end=3.5", "load.steps=35"] for a in ("--set", k)]
    code = main(["run", BASE, *sets, "--output", str(out), "-q"])
    assert code == 3
    if MPI.COMM_WORLD.rank == 0:
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("warning: stopped: check min_det_F_nodes failed at tau = 1.9625 (step 21)")
        assert "1 - omega_ac is negative" in err[0] and err[0].endswith("Located between tau = 1.95 (the last step "
                                                                       "kept) and 1.9625. The run stopped after the "
                                                                       "flanks closed (closure_tau 1.881).")
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "stopped" and record["converged_steps"] == 20
    assert record["tau_reached"] == pytest.approx(1.95)
    assert main(["plot", str(out), "--output", str(tmp_path / "plot_")]) == 0
    res = run(load_scene(BASE, [*PAPER, "active.wedge=exponential", "load.tau_end=3.5", "load.steps=35", "output.xdmf=false"]),
              tmp_path / "exp", MPI.COMM_WORLD)
    assert res.status == "stopped" and res.reason.startswith("check min_det_F_nodes failed at tau = 2.2625 (step 24)")
    assert len(res.rows) == 23 and res.rows[-1]["tau"] == pytest.approx(2.25)
    assert all(r["min_det_F"] > 0.29 for r in res.rows)
