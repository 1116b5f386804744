"""Sensitivities (issue 25, part 1): every adjoint dJ/dp against a central difference of full runs,
the non-differentiable points said as such, 1 and 2 ranks alike, the CLI's sensitivities.csv."""

from __future__ import annotations

import csv
import math
import shutil

import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs import sensitivity as sens
from vfurrow_fenicsx.runs.columns import SENSITIVITY_COLUMNS
from vfurrow_fenicsx.runs.runner import run

MEMBRANE = ["vitelline.enabled=true", "output.xdmf=false"]  # the membrane, the mirror plane's closure and the yolk


def _finite_differences(base, overrides, keys, values, tmp_path, rel=1e-4):
    """dJ/dp of the last step's observables by central differences of full runs (p +- rel |p|)."""
    out = {}
    for key in keys:
        p = values[key]
        h = rel * abs(p) if p else rel
        ends = []
        for v in (p + h, p - h):
            folder = tmp_path / "fd"
            shutil.rmtree(folder, ignore_errors=True)
            res = run(scene(base, *overrides, f"{key}={v!r}"), folder, MPI.COMM_SELF)
            assert res.ok, res.reason
            ends.append(res.rows[-1])
        out[key] = {name: (ends[0][name] - ends[1][name]) / (2 * h) for name in sens.DEFAULT_OBSERVABLES}
    return out


def _check_against_full_runs(base, overrides, tmp_path):
    res = run(scene(base, *overrides), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok, res.reason
    result = sens.sensitivity(tmp_path / "run", comm=MPI.COMM_SELF)
    values = {r["key"]: r["value"] for r in result.rows}
    # the checkpoint's state is converged (to snes_rtol: a last iteration may take it to snes_atol)
    assert result.step == len(res.rows) and result.iterations <= 1
    fd = _finite_differences(base, overrides, sorted(values), values, tmp_path)
    assert {r["observable"] for r in result.rows} == set(sens.DEFAULT_OBSERVABLES)
    for r in result.rows:
        assert r["differentiable"], r
        assert r["observable_value"] == pytest.approx(res.rows[-1][r["observable"]], rel=1e-8)
        expected = fd[r["key"]][r["observable"]]
        assert r["dJ_dp"] == pytest.approx(expected, rel=1e-4, abs=1e-9 * abs(r["observable_value"]) / r["value"]
                                           if r["value"] else 1e-12), (r["observable"], r["key"])
    return result


@pytest.mark.slow
@pytest.mark.parametrize("method, rates", [("nullspace", "active.rate_ac=0.6"), ("penalty", "active.rate_ac=0.6"),
                                           ("nullspace", "active.rate_sum=0.75")])
def test_every_sensitivity_matches_full_runs_in_2d(tmp_path, method, rates):
    result = _check_against_full_runs(COARSE_2D, [*MEMBRANE, f"vitelline.method={method}", rates], tmp_path)
    keys = {r["key"] for r in result.rows}
    rate = rates.split("=")[0]  # rate_sum and alpha give rate_ac: it is no key of its own then
    assert {"active.alpha", rate, "material.E", "material.nu", "yolk.volume_fraction"} <= keys
    assert ("active.rate_ac" in keys) == (rate == "active.rate_ac")
    assert ("vitelline.penalty" in keys) == (method == "penalty")
    by = {(r["observable"], r["key"]): r for r in result.rows}
    # the shape does not depend on E (the energy is over E), the pressure is in Pa: (E/p_y) dp_y/dE = 1
    assert by[("h", "material.E")]["dJ_dp"] == 0.0
    assert by[("yolk_pressure", "material.E")]["normalised"] == pytest.approx(1.0, rel=1e-8)


@pytest.mark.slow
def test_a_force_and_E_in_2d(tmp_path):
    """With an apical tension the shape depends on tension / E: (E/J) dJ/dE = -(T/J) dJ/dT."""
    result = _check_against_full_runs(COARSE_2D, [*MEMBRANE, "forces.apical_tension.magnitude=3000"], tmp_path)
    by = {(r["observable"], r["key"]): r for r in result.rows}
    for name in ("h", "g", "h_over_g"):
        tension = by[(name, "forces.apical_tension.magnitude")]["normalised"]
        assert tension != 0 and by[(name, "material.E")]["normalised"] == pytest.approx(-tension, rel=1e-6)


@pytest.mark.slow
def test_every_sensitivity_matches_full_runs_in_3d(tmp_path):
    _check_against_full_runs(COARSE_3D, MEMBRANE, tmp_path)


SIGMOID = ["activation.constriction.profile=sigmoid", "activation.constriction.half_width=40",
           "activation.constriction.steepness=0.1"]
GAUSSIAN_TENSION = ["forces.apical_tension.magnitude=3000", "forces.apical_tension.profile=gaussian",
                    "forces.apical_tension.width=40"]
TABLE = [[0, 1.0], [30, 0.8], [60, 0.3], [90, 0.0]]


def _check_field_keys(overrides, keys, tmp_path, override=lambda key, v: f"{key}={v!r}"):
    """The adjoint's dJ/dp of a field's keys against central differences of full runs (p +- 1e-4 p)."""
    res = run(scene(COARSE_2D, *MEMBRANE, *overrides), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok, res.reason
    result = sens.sensitivity(tmp_path / "run", comm=MPI.COMM_SELF, write=False)
    assert set(keys) <= {r["key"] for r in result.rows}  # a field's keys are among the defaults
    for key in keys:
        rows = [r for r in result.rows if r["key"] == key]
        p = rows[0]["value"]
        ends = []
        for v in (p * (1 + 1e-4), p * (1 - 1e-4)):
            folder = tmp_path / "fd"
            shutil.rmtree(folder, ignore_errors=True)
            ends.append(run(scene(COARSE_2D, *MEMBRANE, *overrides, override(key, v)), folder, MPI.COMM_SELF).rows[-1])
        for r in rows:
            assert r["differentiable"] and "central difference of the residual" in r["method"], r
            fd = (ends[0][r["observable"]] - ends[1][r["observable"]]) / (2e-4 * p)
            assert r["dJ_dp"] == pytest.approx(fd, rel=1e-4), (key, r["observable"])
    return result


@pytest.mark.slow
@pytest.mark.parametrize("overrides, keys", [
    # the rates too: a field without an onset scales the schedule's omega, which they move
    (SIGMOID, ["activation.constriction.half_width", "activation.constriction.steepness", "active.rate_ac",
               "active.alpha"]),
    (GAUSSIAN_TENSION, ["forces.apical_tension.width"])], ids=["sigmoid-strain", "gaussian-tension"])
def test_a_fields_parameters_match_full_runs_in_2d(tmp_path, overrides, keys):
    result = _check_field_keys(overrides, keys, tmp_path)
    # 2D: no axial extent and no onset, so those keys are not defaults (and are refused when asked for)
    assert not any(".axial_" in r["key"] or ".onset_" in r["key"] for r in result.rows)
    with pytest.raises(sens.SensitivityError, match="no onset"):
        sens.sensitivity(tmp_path / "run", [keys[0].rsplit(".", 1)[0] + ".onset_speed"], comm=MPI.COMM_SELF)


AXIAL_ONSET = ["activation.constriction.onset_speed=2.0", "activation.constriction.axial_from=0.2",
               "activation.constriction.axial_to=0.8"]


@pytest.mark.slow
def test_the_axial_extent_and_the_onset_match_full_runs_in_3d(tmp_path):
    """In the half body: moving one axial end or the onset's position breaks the z = 0 mirror, so the
    quarter body refuses them (its full runs at p +- h would be of the half body). The rates move a
    field with an onset through its own rate."""
    base = [*COARSE_3D, *MEMBRANE, *AXIAL_ONSET]
    quarter = Simulation(scene(base), MPI.COMM_SELF)
    try:
        assert quarter.scene.geometry.symmetry == "quarter"
        with pytest.raises(sens.SensitivityError, match="the quarter body mirrors z = 0"):
            sens.resolve_keys(quarter, ["activation.constriction.axial_from"])
        assert "activation.constriction.onset_speed" in sens.resolve_keys(quarter, None)
        # the rates too: the constriction field's onset takes its own (rate x the time since the onset)
        assert {"active.rate_ac", "active.alpha"} <= set(sens.resolve_keys(quarter, None))
    finally:
        quarter.destroy()
    keys = ["activation.constriction.axial_from", "activation.constriction.onset_position", "active.rate_ac",
            "active.alpha"]
    overrides = [*base, "geometry.symmetry=half"]
    res = run(scene(overrides), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok, res.reason
    rows = sens.sensitivity(tmp_path / "run", keys, comm=MPI.COMM_SELF, observables=["h"], write=False).rows
    for r in rows:
        p = r["value"]
        ends = []
        for v in (p * (1 + 1e-4), p * (1 - 1e-4)):
            folder = tmp_path / "fd"
            shutil.rmtree(folder, ignore_errors=True)
            ends.append(run(scene(overrides, f"{r['key']}={v!r}"), folder, MPI.COMM_SELF).rows[-1]["h"])
        assert r["differentiable"] and r["dJ_dp"] == pytest.approx((ends[0] - ends[1]) / (2e-4 * p), rel=1e-4), r["key"]


@pytest.mark.slow
def test_a_tables_factors_match_full_runs_in_2d(tmp_path):
    def override(key, v):
        table = [list(pair) for pair in TABLE]
        table[int(key.rsplit(".", 1)[1])][1] = v
        return f"activation.constriction.table={table}"

    result = _check_field_keys(["activation.constriction.profile=table", f"activation.constriction.table={TABLE}"],
                               ["activation.constriction.table.1"], tmp_path, override)
    keys = {r["key"] for r in result.rows}
    # the factor 0 of the last pair is the end of its range: not a default key, refused with why
    assert {"activation.constriction.table.0", "activation.constriction.table.2"} <= keys
    assert "activation.constriction.table.3" not in keys
    with pytest.raises(sens.SensitivityError, match="the end of its range"):
        sens.sensitivity(tmp_path / "run", ["activation.constriction.table.3"], comm=MPI.COMM_SELF)


@pytest.mark.slow
def test_a_contact_status_that_flips_within_the_step_is_not_differentiable(tmp_path, monkeypatch):
    run(scene(COARSE_2D, *MEMBRANE), tmp_path, MPI.COMM_SELF)
    smooth = sens.sensitivity(tmp_path, ["active.rate_ac"], comm=MPI.COMM_SELF, write=False)
    assert all(r["differentiable"] for r in smooth.rows)
    # half the rate less, and a lip node the membrane would have to pull is released: the active set
    # changes within that step (0.2 of it changes none)
    monkeypatch.setattr(sens, "CHECK_STEP", 0.5)
    rate = sens.sensitivity(tmp_path, ["active.rate_ac"], comm=MPI.COMM_SELF, write=False).rows
    assert not any(r["differentiable"] for r in rate)
    assert all("1 contact status flip at p - 0.5 |p|" in r["note"] for r in rate)
    monkeypatch.setattr(sens, "CHECK_STEP", 0.9)  # 0.3 +- 0.27 is no Poisson ratio
    nu = sens.sensitivity(tmp_path, ["material.nu"], comm=MPI.COMM_SELF, write=False).rows
    assert not any(r["differentiable"] for r in nu) and all("leaves the key's range" in r["note"] for r in nu)
    for a, b in zip(smooth.rows, rate):  # the number is the same; what it is worth is said
        assert a["dJ_dp"] == b["dJ_dp"]


@pytest.mark.slow
def test_no_furrow_is_a_clamp_and_an_earlier_step_is_stepped_to_again(tmp_path):
    res = run(scene(COARSE_2D, "output.xdmf=false"), tmp_path, MPI.COMM_SELF)  # no membrane: h = 0 until step 3
    assert res.rows[0]["h"] == 0
    first = sens.sensitivity(tmp_path, ["material.nu"], step=1, comm=MPI.COMM_SELF, write=False)
    assert first.tau == pytest.approx(res.rows[0]["tau"], rel=1e-12)
    by = {r["observable"]: r for r in first.rows}
    assert by["yolk_pressure"]["observable_value"] == pytest.approx(res.rows[0]["yolk_pressure"], rel=1e-9)
    assert by["yolk_pressure"]["differentiable"]
    for name in ("h", "g", "h_over_g"):
        assert not by[name]["differentiable"] and "no furrow" in by[name]["note"]


def test_the_closure_bracket_is_the_bisections_or_the_closure_steps_own():
    rows = [{"tau": 0.2, "furrow_closed": 0.0}, {"tau": 0.4, "furrow_closed": 0.0}, {"tau": 0.6, "furrow_closed": 1.0}]
    plain = sens.closure_bracket({}, rows)  # closure_tolerance 0: the first closed step's tau, within the step
    assert (plain.located, plain.open, plain.closed, plain.step) == (0.6, 0.4, 0.6, 3)
    assert plain.bound == pytest.approx(0.2)
    bisected = sens.closure_bracket({"closure_bisection": {"bracket": [0.5, 0.52], "closure_tau": 0.51}}, rows)
    assert (bisected.located, bisected.open, bisected.closed) == (0.51, 0.5, 0.52)
    assert bisected.bound == pytest.approx(0.01)
    assert sens.closure_bracket({}, rows[:2]) is None


def test_the_closure_step_and_a_located_limit_are_not_differentiable():
    rows = [{"furrow_closed": 0.0}, {"furrow_closed": 1.0}, {"furrow_closed": 1.0}]
    assert "closure step" in " ".join(sens._step_notes({"status": "completed"}, rows, 2))
    assert sens._step_notes({"status": "completed"}, rows, 3) == []
    notes = sens._step_notes({"status": "stopped", "limit": "a node fold", "steps": rows}, rows, 3)
    assert len(notes) == 1 and "a node fold" in notes[0]


@pytest.mark.slow
def test_cli_writes_sensitivities_csv(tmp_path, capsys):
    run(scene(COARSE_2D, *MEMBRANE), tmp_path / "run", MPI.COMM_SELF)
    assert main(["sensitivity", str(tmp_path / "run"), "--keys", "active.alpha", "material.nu", "--step", "2"]) == 0
    with open(tmp_path / "run" / "sensitivities.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    assert tuple(reader.fieldnames) == SENSITIVITY_COLUMNS
    assert len(rows) == 2 * len(sens.DEFAULT_OBSERVABLES) and {r["key"] for r in rows} == {"active.alpha", "material.nu"}
    assert {r["step"] for r in rows} == {"2"} and all(r["differentiable"] == "True" for r in rows)
    h = next(r for r in rows if r["observable"] == "h" and r["key"] == "active.alpha")
    p, J, d = float(h["value"]), float(h["observable_value"]), float(h["dJ_dp"])
    assert p == 4.0 and float(h["normalised"]) == pytest.approx(p / J * d, rel=1e-12) and d < 0
    assert "central difference of the residual" in h["method"]


@pytest.mark.slow
def test_a_geometric_key_is_a_difference_of_full_runs_said_as_such(tmp_path):
    """No shape derivative: geometry.thickness and geometry.diameter by central differences of two
    full runs each (1e-4), against independent differences of full runs (1e-3), at an earlier step
    (the runs stop there), beside an adjoint key."""
    run(scene(COARSE_2D, *MEMBRANE), tmp_path / "run", MPI.COMM_SELF)
    result = sens.sensitivity(tmp_path / "run", ["geometry.thickness", "geometry.diameter", "active.alpha"], step=2,
                              comm=MPI.COMM_SELF, write=False)
    by = {(r["observable"], r["key"]): r for r in result.rows}
    assert result.tau == pytest.approx(0.4) and len(result.rows) == 3 * len(sens.DEFAULT_OBSERVABLES)
    assert "central difference of the residual" in by[("h", "active.alpha")]["method"]
    for key, p in (("geometry.thickness", 32.0), ("geometry.diameter", 180.0)):
        ends = []
        for v in (p * (1 + 1e-3), p * (1 - 1e-3)):
            shutil.rmtree(tmp_path / "fd", ignore_errors=True)
            ends.append(run(scene(COARSE_2D, *MEMBRANE, "load.tau_end=0.4", "load.steps=2", f"{key}={v!r}"),
                            tmp_path / "fd", MPI.COMM_SELF).rows[-1])
        for name in ("h", "g", "yolk_pressure"):
            row = by[(name, key)]
            assert row["method"] == sens.FULL_RUN_METHOD and row["differentiable"] and row["value"] == p
            assert row["dJ_dp"] == pytest.approx((ends[0][name] - ends[1][name]) / (2e-3 * p), rel=1e-4), (key, name)
    # a key at the end of its range (border_width 0, >= 0): no number, and why; an integer key: refused
    edge = sens.sensitivity(tmp_path / "run", ["geometry.border_width"], comm=MPI.COMM_SELF, write=False).rows
    assert all(not r["differentiable"] and math.isnan(r["dJ_dp"]) and "leaves the key's range" in r["note"]
               for r in edge)
    with pytest.raises(sens.SensitivityError, match="geometry.dimension: 2 is no continuous value"):
        sens.sensitivity(tmp_path / "run", ["geometry.dimension"], comm=MPI.COMM_SELF, write=False)


def test_cli_refuses_a_folder_without_a_checkpoint_and_a_discretisation_key(tmp_path, capsys):
    folder = tmp_path / "run"
    run(scene(COARSE_2D, "output.xdmf=false", "load.steps=1", "load.tau_end=0.1"), folder, MPI.COMM_SELF)
    assert main(["sensitivity", str(folder), "--keys", "mesh.size"]) == 2
    err = capsys.readouterr().err
    assert "mesh.size: a key of the discretisation, not of the model: it has no derivative" in err
    assert main(["sensitivity", str(folder), "--keys", "geometry.profile"]) == 2
    assert "geometry.profile: 'superellipse' is no continuous value" in capsys.readouterr().err
    (folder / "checkpoint.h5").unlink()
    assert main(["sensitivity", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {folder}: no state to take sensitivities at: no checkpoint.h5") and len(err.splitlines()) == 1


@pytest.mark.mpi
@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D, [*COARSE_2D, *SIGMOID]], ids=["2d", "3d", "2d-field"])
def test_two_ranks_give_the_serial_sensitivities(tmp_path_factory, base):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel sensitivity with a serial one: run under mpirun -n 2")
    world = MPI.COMM_WORLD
    sc = scene(base, *MEMBRANE)
    folder = tmp_path_factory.mktemp("world") if world.rank == 0 else None
    folder = world.bcast(str(folder) if folder else None, root=0)
    run(sc, folder, world)
    parallel = sens.sensitivity(folder, comm=world).rows
    alone = tmp_path_factory.mktemp(f"self{world.rank}")
    run(sc, alone, MPI.COMM_SELF)
    serial = sens.sensitivity(alone, comm=MPI.COMM_SELF).rows
    assert [(r["observable"], r["key"]) for r in parallel] == [(r["observable"], r["key"]) for r in serial]
    for p, s in zip(parallel, serial):
        assert p["dJ_dp"] == pytest.approx(s["dJ_dp"], rel=1e-7, abs=1e-9), (p["observable"], p["key"])
        assert p["differentiable"] == s["differentiable"]


# the flanks meet near tau 1.22 (tests/runs/test_closure.py); a tight tolerance, so that differences of
# located closures are worth comparing: each is within +- CLOSURE_TOL of the flanks' meeting
CLOSURE_TOL = 1e-8
CLOSES = [*COARSE_2D, "active.rate_ac=1.0", "load.tau_end=1.6", "load.check_node_det_F=false", "load.steps=8",
          f"load.closure_tolerance={CLOSURE_TOL}", "load.stop_at_closure=true", "output.xdmf=false"]


@pytest.mark.slow
def test_the_closure_tau_matches_full_runs_to_the_locators_tolerance(tmp_path):
    res = run(scene(CLOSES), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok and res.rows[-1]["furrow_closed"] == 1.0
    lo, hi = res.record["closure_bisection"]["bracket"]
    result = sens.sensitivity(tmp_path / "run", ["active.alpha", "active.rate_ac", "material.nu"],
                              comm=MPI.COMM_SELF, observables=["closure_tau"])
    rel = 1e-3
    for r in result.rows:
        assert r["observable"] == "closure_tau" and r["differentiable"], r
        assert r["tau"] == lo and r["step"] == len(res.rows) and r["observable_value"] == res.rows[-1]["closure_tau"]
        assert f"{r['observable_value'] - lo:.3g} below the located closure_tau" in r["note"]
        p = r["value"]
        ends = []
        for v in (p * (1 + rel), p * (1 - rel)):
            folder = tmp_path / "fd"
            shutil.rmtree(folder, ignore_errors=True)
            ends.append(run(scene(CLOSES, f"{r['key']}={v!r}"), folder, MPI.COMM_SELF).rows[-1]["closure_tau"])
        fd = (ends[0] - ends[1]) / (2 * rel * p)
        # each located tau is within +- the tolerance, so their difference within 2 tol over 2 rel p, plus
        # the central difference's own O(rel^2) (the adjoint agrees to about 1e-5: 7e-6 for alpha)
        assert r["dJ_dp"] == pytest.approx(fd, abs=CLOSURE_TOL / (rel * p) + 1e-5 * abs(fd)), r["key"]
    by = {r["key"]: r for r in result.rows}
    # with alpha fixed the model depends on rate_ac tau alone: tau* rate_ac is constant, dtau*/drate = -tau/rate
    # exactly at the state's tau
    assert by["active.rate_ac"]["dJ_dp"] == pytest.approx(-lo / 1.0, rel=1e-8)
    assert by["active.alpha"]["dJ_dp"] > 0 > by["material.nu"]["dJ_dp"]


@pytest.mark.slow
def test_a_full_rings_closure_by_self_contact_matches_full_runs(tmp_path):
    """A full ring's flanks close by apical self-contact within its reach (1.5 c) of each other:
    the closure gap is half their distance less half the reach, a smooth function at the bracket's
    open end, differentiated as on the mirror plane and against full runs as there (the ring of
    tests/model/test_self_contact.py, its membrane and yolk; its half ring closes 0.001 later)."""
    def ring(*extra):
        return load_scene("configs/cross_section_2d.yaml",
                          ["preset=paper", "mesh.size=6", "active.alpha=2", "load.tau_end=1.71", "load.steps=9",
                           f"load.closure_tolerance={CLOSURE_TOL}", "load.stop_at_closure=true", "output.xdmf=false",
                           "geometry.symmetry=full", *extra])
    res = run(ring(), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok and res.rows[-1]["furrow_closed"] == 1.0 and res.rows[-1]["self_contact_pairs"] > 0
    result = sens.sensitivity(tmp_path / "run", ["active.alpha", "material.nu"], comm=MPI.COMM_SELF,
                              observables=["closure_tau"])
    rel = 1e-3
    for r in result.rows:
        assert r["observable"] == "closure_tau" and r["differentiable"], r
        p = r["value"]
        ends = []
        for v in (p * (1 + rel), p * (1 - rel)):
            folder = tmp_path / "fd"
            shutil.rmtree(folder, ignore_errors=True)
            ends.append(run(ring(f"{r['key']}={v!r}"), folder, MPI.COMM_SELF).rows[-1]["closure_tau"])
        fd = (ends[0] - ends[1]) / (2 * rel * p)
        assert r["dJ_dp"] == pytest.approx(fd, abs=CLOSURE_TOL / (rel * p) + 1e-4 * abs(fd)), r["key"]


def test_a_full_3d_bodys_closure_is_refused_with_its_reason():
    """A full 3D body's flanks close on each other's surface, off the section's curve, which the
    section's gradient does not follow: closure_tau is refused in one line that says so."""
    sim = Simulation(load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=20"]), MPI.COMM_SELF)
    try:
        with pytest.raises(sens.SensitivityError, match="full 3D body's flanks close on each other's surface"):
            sens.resolve_observables(sim, ["closure_tau"])
    finally:
        sim.destroy()


@pytest.mark.slow
def test_closure_tau_of_a_run_that_did_not_close(tmp_path):
    res = run(scene(COARSE_2D, "output.xdmf=false", "load.steps=2"), tmp_path, MPI.COMM_SELF)
    assert res.ok and res.rows[-1]["furrow_closed"] == 0.0
    rows = sens.sensitivity(tmp_path, ["active.alpha"], comm=MPI.COMM_SELF, write=False).rows
    assert {r["observable"] for r in rows} == set(sens.DEFAULT_OBSERVABLES)  # by default only where it closed
    rows = sens.sensitivity(tmp_path, ["active.alpha"], comm=MPI.COMM_SELF, write=False,
                            observables=["closure_tau"]).rows
    assert len(rows) == 1 and not rows[0]["differentiable"] and rows[0]["note"].startswith("not closed")
    assert math.isnan(rows[0]["dJ_dp"])
    assert main(["sensitivity", str(tmp_path), "--keys", "material.nu", "--observables", "closure_tau", "h", "-q"]) == 0
    with open(tmp_path / "sensitivities.csv", newline="") as f:
        written = {r["observable"]: r for r in csv.DictReader(f)}
    assert set(written) == {"h", "closure_tau"} and written["closure_tau"]["note"].startswith("not closed")
    assert written["closure_tau"]["differentiable"] == "False" and written["h"]["differentiable"] == "True"


@pytest.mark.mpi
def test_two_ranks_give_the_serial_closure_sensitivity(tmp_path_factory):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel sensitivity with a serial one: run under mpirun -n 2")
    world = MPI.COMM_WORLD
    sc = scene(CLOSES)
    folder = world.bcast(str(tmp_path_factory.mktemp("world")) if world.rank == 0 else None, root=0)
    run(sc, folder, world)
    keys = ["active.alpha", "material.nu"]
    parallel = sens.sensitivity(folder, keys, comm=world, observables=["closure_tau"]).rows
    alone = tmp_path_factory.mktemp(f"self{world.rank}")
    run(sc, alone, MPI.COMM_SELF)
    serial = sens.sensitivity(alone, keys, comm=MPI.COMM_SELF, observables=["closure_tau"]).rows
    for p, s in zip(parallel, serial, strict=True):
        assert p["differentiable"] and s["differentiable"]
        # the bisections of both end within the tolerance of each other; the slopes agree to that
        assert p["dJ_dp"] == pytest.approx(s["dJ_dp"], rel=1e-5), p["key"]


@pytest.mark.slow
def test_the_section_depths_match_full_runs_in_3d(tmp_path):
    """h_<s>, the depth at a material section of output.yolk_sections (observables.csv's column),
    differentiated in its own section's points: against central differences of full runs, where an
    onset makes the depth vary along the body."""
    base = [*COARSE_3D, *MEMBRANE, *AXIAL_ONSET, "output.yolk_sections=[150, 250]"]
    res = run(scene(base), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok, res.reason
    names, keys = ["h_150", "h_250"], ["active.rate_ac", "material.nu"]
    rows = sens.sensitivity(tmp_path / "run", keys, comm=MPI.COMM_SELF, observables=names, write=False).rows
    last = res.rows[-1]
    assert last["h_150"] > 0 and abs(last["h_150"] - last["h_250"]) > 1e-3 * last["h_150"]  # a depth that varies
    for r in rows:
        assert r["differentiable"] and r["observable_value"] == pytest.approx(last[r["observable"]], rel=1e-10), r
        p = r["value"]
        ends = []
        for v in (p * (1 + 1e-4), p * (1 - 1e-4)):
            shutil.rmtree(tmp_path / "fd", ignore_errors=True)
            ends.append(run(scene(base, f"{r['key']}={v!r}"), tmp_path / "fd", MPI.COMM_SELF).rows[-1][r["observable"]])
        assert r["dJ_dp"] == pytest.approx((ends[0] - ends[1]) / (2e-4 * p), rel=1e-4), (r["observable"], r["key"])
    with pytest.raises(sens.SensitivityError, match="observable h_175: no sensitivity of it; choose from .*h_150, h_250"):
        sens.sensitivity(tmp_path / "run", keys, comm=MPI.COMM_SELF, observables=["h_175"], write=False)


@pytest.mark.slow
@pytest.mark.parametrize("base, method", [(COARSE_2D, "nullspace"), (COARSE_2D, "penalty"), (COARSE_3D, "nullspace")],
                         ids=["2d-nullspace", "2d-penalty", "3d-nullspace"])
def test_the_contact_reaction_matches_full_runs(tmp_path, base, method):
    """contact_reaction_total, the held nodes' reactions (no gradient in the state is assembled):
    differentiated along each key's tangent, against central differences of full runs."""
    overrides = [*base, *MEMBRANE, f"vitelline.method={method}"]
    res = run(scene(overrides), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok and res.rows[-1]["contact_held"] > 0, res.reason
    rows = sens.sensitivity(tmp_path / "run", ["active.alpha", "material.nu"], comm=MPI.COMM_SELF,
                            observables=["contact_reaction_total", "h"], write=False).rows
    alone = sens.sensitivity(tmp_path / "run", ["active.alpha", "material.nu"], comm=MPI.COMM_SELF,
                             observables=["h"], write=False).rows
    # the adjoint rows are the same with the direct observable beside them
    assert [r["dJ_dp"] for r in rows if r["observable"] == "h"] == [r["dJ_dp"] for r in alone]
    rows = [r for r in rows if r["observable"] == "contact_reaction_total"]
    for r in rows:
        assert r["differentiable"] and r["method"] == sens.DIRECT_METHOD, r
        assert r["observable_value"] == pytest.approx(res.rows[-1]["contact_reaction_total"], rel=1e-6)
        p, ends = r["value"], []
        for v in (p * (1 + 1e-4), p * (1 - 1e-4)):
            shutil.rmtree(tmp_path / "fd", ignore_errors=True)
            ends.append(run(scene(overrides, f"{r['key']}={v!r}"), tmp_path / "fd", MPI.COMM_SELF).rows[-1]
                        ["contact_reaction_total"])
        assert r["dJ_dp"] == pytest.approx((ends[0] - ends[1]) / (2e-4 * p), rel=1e-4), r["key"]


@pytest.mark.mpi
@pytest.mark.parametrize("base, names, keys", [
    (COARSE_2D, ["h", "contact_reaction_total"], ["active.alpha", "geometry.thickness"]),
    ([*COARSE_3D, "output.yolk_sections=[150]"], ["h_150", "contact_reaction_total"], ["active.rate_ac"])],
    ids=["2d", "3d"])
def test_two_ranks_give_the_serial_reaction_depths_and_geometric_keys(tmp_path_factory, base, names, keys):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel sensitivity with a serial one: run under mpirun -n 2")
    world = MPI.COMM_WORLD
    sc = scene(base, *MEMBRANE)
    folder = world.bcast(str(tmp_path_factory.mktemp("world")) if world.rank == 0 else None, root=0)
    run(sc, folder, world)
    parallel = sens.sensitivity(folder, keys, comm=world, observables=names, write=False).rows
    alone = tmp_path_factory.mktemp(f"self{world.rank}")
    run(sc, alone, MPI.COMM_SELF)
    serial = sens.sensitivity(alone, keys, comm=MPI.COMM_SELF, observables=names, write=False).rows
    assert [(r["observable"], r["key"]) for r in parallel] == [(r["observable"], r["key"]) for r in serial]
    for p, s in zip(parallel, serial):
        assert p["differentiable"] and s["differentiable"], (p, s)
        # a geometric key differences two full runs each, converged to the Newton tolerance
        rel = 1e-5 if p["key"].startswith("geometry.") else 1e-7
        assert p["dJ_dp"] == pytest.approx(s["dJ_dp"], rel=rel, abs=1e-9), (p["observable"], p["key"])


def test_a_mesoderm_off_the_midline_has_the_centred_rings_sensitivities(tmp_path):
    """The furrow's frame of a turned ring on the membrane (its h and g read turned back) is
    differentiated as the centred full ring's: the same ring turned, the same derivatives."""
    rows = {}
    for c in (0, 20):
        folder = tmp_path / f"c{c}"
        res = run(scene(COARSE_2D, *MEMBRANE, "geometry.symmetry=full", f"geometry.mesoderm_center={c}"), folder,
                  MPI.COMM_SELF)
        assert res.ok, res.reason
        result = sens.sensitivity(folder, keys=["active.alpha", "material.nu"], observables=["h", "g"],
                                  comm=MPI.COMM_SELF)
        rows[c] = {(r["observable"], r["key"]): r["dJ_dp"] for r in result.rows}
    assert rows[20].keys() == rows[0].keys() and len(rows[0]) == 4
    for pair, value in rows[0].items():
        assert rows[20][pair] == pytest.approx(value, rel=1e-6, abs=1e-9), pair
