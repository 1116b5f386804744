"""The per-step invariants (checks.py): each check passes on a sound step, fails on a forced
violation with a one-line reason naming the check, the value and the bound, and stops the run
cleanly (status failed, exit status 1, the converged steps before it kept and readable; a check
that marks the model's limit, a node fold, ends it stopped, exit status 3)."""

import csv
import json
import math

import pytest
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.runs import checks
from vfurrow_fenicsx.runs import observables as obs
from vfurrow_fenicsx.runs.runner import run

MEMBRANE = ["vitelline.enabled=true"]
SOUND = {"step": 3, "tau": 0.6, "min_det_F": 0.8, "min_det_F_nodes": 0.7, "yolk_volume_error": 1e-14,
         "max_penetration": 1e-14}
DET_F = ["min_det_F", "min_det_F_nodes"]


def _failed(scene_, row):
    return [c for c in checks.evaluate(scene_, row) if not c.ok]


def test_the_checks_that_apply_follow_the_scene():
    names = lambda sc: [c.name for c in checks.evaluate(sc, SOUND)]  # noqa: E731
    crossings = ["basal_crossings", "apical_crossings"]
    assert names(scene(COARSE_2D)) == [*DET_F, "yolk_volume_error", *crossings,
                                       "max_penetration"]  # closure: a half ring
    # a full ring's flanks meet by self-contact, which has its own bound
    assert names(scene(COARSE_2D, "yolk.enabled=false", "geometry.symmetry=full")) == [*DET_F, *crossings,
                                                                                       "self_penetration"]
    assert names(scene(COARSE_2D, "yolk.enabled=false", "geometry.symmetry=full", "self_contact.surfaces=none")) == [
        *DET_F, *crossings]
    assert names(scene(COARSE_2D, "geometry.symmetry=full", *MEMBRANE)) == [*DET_F, "yolk_volume_error", *crossings,
                                                                            "max_penetration", "self_penetration"]


def test_a_surface_passing_through_itself_stops_the_run_with_its_remedy():
    full = scene(COARSE_2D, "geometry.symmetry=full")
    bare = scene(COARSE_2D, "geometry.symmetry=full", "self_contact.surfaces=none")
    crossed = {**SOUND, "apical_crossings": 2.0}
    assert [c.name for c in _failed(full, crossed)] == ["apical_crossings"]
    assert "larger self_contact.penalty" in _failed(full, crossed)[0].message(crossed)
    assert "without apical self-contact" in _failed(bare, crossed)[0].message(crossed)
    half = scene(COARSE_2D)  # the mirror plane holds the flanks: an apical fold of its own side
    assert "folds onto itself on the body's own side" in _failed(half, crossed)[0].message(crossed)
    pressed = {**SOUND, "self_penetration": 0.2}
    assert [c.name for c in _failed(full, pressed)] == ["self_penetration"]
    assert _failed(full, {**SOUND, "self_penetration": math.nan}) == []  # no node pressed


def test_bounds_by_method():
    assert checks.volume_bound(scene(COARSE_2D))[0] == checks.LAGRANGE_VOLUME_ERROR == 1e-6
    assert checks.volume_bound(scene(COARSE_2D, "yolk.method=penalty"))[0] == 1e-3  # the default max_volume_error
    assert checks.volume_bound(scene(COARSE_2D, "yolk.method=penalty", "yolk.max_volume_error=0.02"))[0] == 0.02
    assert checks.penetration_bound(scene(COARSE_2D, *MEMBRANE))[0] == 0.01
    assert checks.penetration_bound(scene(COARSE_2D, *MEMBRANE, "vitelline.method=penalty"))[0] == pytest.approx(0.1)
    # the lagrange bound ignores the penalty's key
    assert checks.volume_bound(scene(COARSE_2D, "yolk.max_volume_error=0.5"))[0] == 1e-6


@pytest.mark.parametrize("key, bad", [("min_det_F", -0.02), ("min_det_F", 0.0), ("min_det_F", math.nan),
                                      ("min_det_F_nodes", -0.02), ("min_det_F_nodes", math.nan),
                                      ("yolk_volume_error", -3e-6), ("yolk_volume_error", math.nan),
                                      ("max_penetration", 0.011), ("max_penetration", math.nan)])
def test_each_check_fails_on_its_violation_alone(key, bad):
    sc = scene(COARSE_2D, *MEMBRANE)
    assert _failed(sc, SOUND) == []
    failed = _failed(sc, {**SOUND, key: bad})
    assert [c.name for c in failed] == [key]
    message = failed[0].message({**SOUND, key: bad})
    assert message.startswith(f"check {key} failed at tau = 0.6 (step 3): ") and "\n" not in message
    assert f"{checks.volume_bound(sc)[0]:.3g}" in message or key != "yolk_volume_error"


def test_the_checks_that_mark_the_models_limit_raise_a_model_limit():
    """A node fold, and the basal surface through itself with no basal self-contact to hold it, are
    the model's limit (the run ends stopped, by the exception's type); every other check a failure."""
    from vfurrow_fenicsx.solver.errors import ModelLimit

    half = scene(COARSE_2D)  # one layer, a half ring: no self-contact
    held = scene(COARSE_2D, "mesh.layers=2", "geometry.border_width=8")  # its basal surface has self-contact
    assert held.self_contact_surfaces == ["basal"]
    for sc, row, limit in ((half, {**SOUND, "min_det_F_nodes": -0.01}, checks.NODE_FOLD),
                           (half, {**SOUND, "basal_crossings": 2.0}, checks.BASAL_THROUGH_ITSELF),
                           (held, {**SOUND, "basal_crossings": 2.0}, None),
                           (half, {**SOUND, "min_det_F": -0.01}, None),
                           (half, {**SOUND, "apical_crossings": 2.0}, None)):
        with pytest.raises(checks.InvariantError) as caught:
            checks.after_step(sc, row)
        assert isinstance(caught.value, ModelLimit) == (limit is not None), row
        assert limit is None or caught.value.what == limit


def test_the_bounds_are_inclusive_to_round_off():
    sc = scene(COARSE_2D, *MEMBRANE)
    assert _failed(sc, {**SOUND, "max_penetration": 0.01, "yolk_volume_error": -1e-6}) == []
    assert [c.name for c in _failed(sc, {**SOUND, "max_penetration": 0.0100001})] == ["max_penetration"]


def _assert_clean_stop(res, folder, check: str, kept: int, status: str = "failed"):
    """Failed (or ``status``) on ``check``, with ``kept`` converged steps in every file."""
    assert res.status == status and res.reason.startswith(f"check {check} failed at tau = ") and "\n" not in res.reason
    assert len(res.rows) == kept
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == status and record["reason"] == res.reason
    assert record["converged_steps"] == kept == len(record["steps"])
    assert record["tau_reached"] == (res.rows[-1]["tau"] if kept else 0.0)
    if kept:
        with (folder / "observables.csv").open() as f:
            assert len(list(csv.DictReader(f))) == kept


@pytest.fixture
def break_observable(monkeypatch):
    """Make one observable return ``value`` from tau > 0.3 on (the second of COARSE_2D's steps)."""
    def patch(name, value):
        original = obs.OBSERVABLES[name]
        monkeypatch.setitem(obs.OBSERVABLES, name, lambda step: value if step.tau > 0.3 else original(step))
    return patch


@pytest.mark.mpi
@pytest.mark.slow
def test_an_inverted_element_stops_the_run_and_keeps_the_steps_before(shared_path, break_observable, capsys):
    break_observable("min_det_F", -0.05)
    res = run(scene(COARSE_2D), shared_path / "run", MPI.COMM_WORLD)
    _assert_clean_stop(res, shared_path / "run", "min_det_F", kept=1)
    assert "min_det_F = -0.05, must be > 0" in res.reason and "tau = 0.4 (step 2)" in res.reason
    # the command line: exit status 1, the reason as its one error line
    capsys.readouterr()
    assert main(["run", "configs/smoke.yaml", "--output", str(shared_path / "cli"), "-q"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    if MPI.COMM_WORLD.rank == 0:
        assert len(err) == 1 and err[0].startswith("error: check min_det_F failed at tau = 0.4")
    assert main(["plot", str(shared_path / "cli"), "--output", str(shared_path / "p_")]) == 0  # readable


@pytest.mark.mpi
def test_a_cell_inverted_at_its_corners_stops_the_run(shared_path, capsys):
    """The paper's wedge, Q1, one layer, to tau 2.4: det F turns negative at the apical corners in
    the step to tau 2.1 while every quadrature point stays well above 0; the node check refuses
    that step and bisects it, and the run stops at the located fold (between 1.969 and 1.978): the
    model's limit, status stopped, exit status 3, not a failure."""
    sets = [*COARSE_2D, "load.tau_end=2.4", "load.steps=8", "load.min_step=0.01", "active.wedge=paper"]
    res = run(scene(sets), shared_path / "run", MPI.COMM_WORLD)
    _assert_clean_stop(res, shared_path / "run", "min_det_F_nodes", kept=8, status="stopped")
    assert res.stopped and not res.ok and res.exit_status == 3 and res.record["limit"] == checks.NODE_FOLD
    assert "at tau = 1.97812 (step 9): min_det_F_nodes = -0.00" in res.reason and "load.tau_end" in res.reason
    assert res.reason.endswith("Located between tau = 1.96875 (the last step kept) and 1.97812. "
                               "The run stopped before the flanks closed.")
    assert [a["tau"] for a in res.record["failed_attempts"] if a["reason"] == "refused"][0] == pytest.approx(2.1)
    nodes = [r["min_det_F_nodes"] for r in res.rows]
    assert all(r["min_det_F"] > 0.3 for r in res.rows) and 0 < nodes[-1] < 0.1
    assert all(r["min_det_F_nodes"] < r["min_det_F"] for r in res.rows[1:])  # the corners lead
    assert nodes == sorted(nodes, reverse=True)
    capsys.readouterr()
    argv = ["run", "configs/smoke.yaml", *[a for s in sets for a in ("--set", s)], "--output", str(shared_path / "cli"), "-q"]
    assert main(argv) == 3
    err = capsys.readouterr().err.strip().splitlines()
    if MPI.COMM_WORLD.rank == 0:
        assert len(err) == 1 and err[0].startswith("warning: stopped: check min_det_F_nodes failed at tau = 1.97812")


def test_an_unsolved_exact_yolk_constraint_stops_the_run(tmp_path, break_observable):
    break_observable("yolk_volume_error", 2e-6)  # above the 1e-6 of the exact multiplier
    res = run(scene(COARSE_2D), tmp_path, MPI.COMM_WORLD)
    _assert_clean_stop(res, tmp_path, "yolk_volume_error", kept=1)
    assert "= 2e-06, bound 1e-06" in res.reason


def test_a_penalty_yolk_beyond_its_bound_stops_the_run(tmp_path):
    # the penalty 1e3 errs by ~1e-5 at the first step: a tiny bound fails it there
    res = run(scene(COARSE_2D, "yolk.method=penalty", "yolk.max_volume_error=1e-9"), tmp_path, MPI.COMM_WORLD)
    _assert_clean_stop(res, tmp_path, "yolk_volume_error", kept=0)
    assert "bound 1e-09 (yolk.max_volume_error; raise yolk.penalty (now 1000)" in res.reason
    assert (tmp_path / "run.json").is_file()


def test_a_membrane_penetration_beyond_the_tolerance_stops_the_run(tmp_path, break_observable):
    break_observable("max_penetration", 0.05)  # the null-space method: bound vitelline.tolerance = 0.01
    res = run(scene(COARSE_2D, *MEMBRANE), tmp_path, MPI.COMM_WORLD)
    _assert_clean_stop(res, tmp_path, "max_penetration", kept=1)
    assert "max_penetration = 0.05, bound 0.01 (vitelline.tolerance" in res.reason


def test_a_weak_penalty_membrane_stops_the_run(tmp_path):
    # a real violation: the penalty 1e-2 lets the ring sink ~1 um into the membrane at once
    res = run(scene(COARSE_2D, *MEMBRANE, "vitelline.method=penalty", "vitelline.penalty=0.01"), tmp_path,
              MPI.COMM_WORLD)
    _assert_clean_stop(res, tmp_path, "max_penetration", kept=0)
    assert "bound 0.1 (10 x vitelline.tolerance; raise vitelline.penalty (now 0.01))" in res.reason


def test_a_node_inversion_is_put_down_to_the_wedge_only_near_its_limit():
    """An elongation-dominated ray folds at omega_ac of a few hundredths: not the wedge's doing."""
    sc = scene(COARSE_2D, "active.wedge=paper")
    near = checks.node_inversion_reason(sc, {"omega_ac": 1.15, "omega_el": 0.29})
    far = checks.node_inversion_reason(sc, {"omega_ac": 0.047, "omega_el": 0.54})
    assert "1 - omega_ac is negative" in near and "omega_el = 0.29" in near
    assert "wedge asks" not in far and "omega_ac = 0.047, omega_el = 0.54" in far
    assert "wedge asks" not in checks.node_inversion_reason(scene(COARSE_2D, "active.wedge=exponential"),
                                                            {"omega_ac": 1.15, "omega_el": 0.29})
