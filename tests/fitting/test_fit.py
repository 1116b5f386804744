"""Fits (issue 25, part 2): a synthetic target recovered from 30 % away in a handful of forward runs,
resumed without a run, the confidence as said, a bad fit file in one line, 1 and 2 ranks alike."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import ConfigError
from vfurrow_fenicsx.fitting.file import FIT_CSV, FIT_JSON, RUNS, load_fit
from vfurrow_fenicsx.fitting.runner import FitError, confidence, fit
from vfurrow_fenicsx.runs.runner import run

MEMBRANE = ["vitelline.enabled=true", "output.xdmf=false"]
TRUE = {"active.alpha": 4.0, "active.rate_ac": 0.6}
START = {"active.alpha": 5.2, "active.rate_ac": 0.42}  # 30 % away from each
TAUS = (0.3, 0.6)  # 0.3 is off the steps' grid (0.2, 0.4, 0.6): load.stops ends a step there


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def target(tmp_path_factory) -> list[dict]:
    """h and g at TAUS of the scene at TRUE, by a plain run (not the fit's own forward run)."""
    folder = tmp_path_factory.mktemp("truth")
    res = run(scene(COARSE_2D, *MEMBRANE, "load.stops=[0.3]", *(f"{k}={v}" for k, v in TRUE.items())), folder,
              MPI.COMM_SELF)
    assert res.ok, res.reason
    assert [round(r["tau"], 12) for r in res.rows] == [0.2, 0.3, 0.4, 0.6]  # the stop is a step of its own
    rows = {round(r["tau"], 12): r for r in res.rows}
    return [{"tau": tau, "h": float(rows[tau]["h"]), "g": float(rows[tau]["g"])} for tau in TAUS]


def _fit_file(tmp_path: Path, target: list[dict], **extra) -> Path:
    return _write(tmp_path / "synthetic.yaml", {
        "name": "synthetic", "scene": {}, "set": [*COARSE_2D, *MEMBRANE],
        "parameters": {k: {"bounds": [0.5 * v, 2.0 * v], "start": START[k]} for k, v in TRUE.items()},
        "target": target, **extra})


@pytest.mark.slow
def test_a_synthetic_target_is_recovered_from_30_percent_away(tmp_path, target):
    path = _fit_file(tmp_path, target)
    result = fit(path, tmp_path / "out", MPI.COMM_SELF)
    assert result.ok and result.status == "converged", result.message
    for key, value in TRUE.items():
        assert result.fitted[key] == pytest.approx(value, rel=1e-3), key
    assert result.forward_runs <= 20 and result.reused_runs == 0
    assert result.misfit < 1e-10
    # four residuals in two parameters: a residual variance, so a (small) standard error each
    assert all(0 < result.std_error[k] < 1e-3 * v for k, v in TRUE.items())
    out = tmp_path / "out"
    with open(out / FIT_CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == result.forward_runs == len(list((out / RUNS).iterdir()))
    assert [float(rows[0][k]) for k in TRUE] == [START[k] for k in TRUE]
    assert float(rows[-1]["misfit"]) == pytest.approx(result.misfit, rel=1e-6, abs=1e-18)
    assert float(rows[0]["misfit"]) > 1e3 * result.misfit and all(r["status"] == "completed" for r in rows)
    record = json.loads((out / FIT_JSON).read_text())
    assert record["status"] == "converged" and record["forward_runs"] == result.forward_runs
    assert record["parameters"]["active.alpha"]["fitted"] == result.fitted["active.alpha"]
    assert "s^2 (J^T W J)^-1" in record["confidence"]
    best = out / record["best_run"]
    assert (best / "sensitivities.csv").is_file() and (best / "run.json").is_file()

    # the same fit again with resume: every run read back, none made, the same answer
    again = fit(path, tmp_path / "out", MPI.COMM_SELF, resume=True)
    assert again.forward_runs == 0 and again.reused_runs == result.forward_runs
    assert again.fitted == result.fitted


@pytest.mark.slow
def test_the_adjoint_fit_takes_fewer_runs_than_differences_of_full_runs(tmp_path, target):
    path = _fit_file(tmp_path, target)
    adjoint = fit(path, tmp_path / "adjoint", MPI.COMM_SELF)
    differences = fit(path, tmp_path / "fd", MPI.COMM_SELF, jacobian="2-point")
    assert differences.ok and differences.fitted == pytest.approx(adjoint.fitted, rel=1e-6)
    # each Jacobian of the differences costs one run per parameter more
    assert differences.forward_runs >= adjoint.forward_runs + 2 * (adjoint.forward_runs // 2)


@pytest.mark.slow
def test_cli_fits_one_parameter_and_a_key_without_a_sensitivity_is_bad_input(tmp_path, target, capsys):
    path = _write(tmp_path / "alpha.yaml", {
        "scene": {}, "set": [*COARSE_2D, *MEMBRANE], "parameters": {"active.alpha": [2.0, 8.0]},  # starts at 4
        "target": [{"tau": 0.6, "h": target[1]["h"] * 0.9, "weight": 2.0}], "max_runs": 12})
    assert main(["fit", str(path), "--output", str(tmp_path / "one"), "-q"]) == 0
    record = json.loads((tmp_path / "one" / FIT_JSON).read_text())
    assert record["parameters"]["active.alpha"]["start"] == 4.0
    assert record["fitted_observables"]["h@0.6"] == pytest.approx(target[1]["h"] * 0.9, rel=1e-6)
    # one residual, one parameter: no residual variance, so no confidence (said as null)
    assert record["parameters"]["active.alpha"]["std_error"] is None or math.isnan(
        record["parameters"]["active.alpha"]["std_error"])
    coarse = _write(tmp_path / "coarse.yaml", {
        "scene": {}, "set": [*COARSE_2D, *MEMBRANE], "parameters": {"mesh.size": [8.0, 16.0]},
        "target": [{"tau": 0.6, "h": 5.0}]})
    with pytest.raises(FitError, match="mesh.size: a key of the discretisation, not of the model"):
        fit(coarse, tmp_path / "coarse", MPI.COMM_SELF)
    capsys.readouterr()
    assert main(["fit", str(coarse), "--output", str(tmp_path / "coarse2")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "mesh.size" in err and err.count("\n") == 1
    closing = _write(tmp_path / "closing.yaml", {
        "scene": {}, "set": [*COARSE_2D, *MEMBRANE], "parameters": {"geometry.thickness": [20.0, 40.0]},
        "target": [{"closure_tau": 1.4}]})
    with pytest.raises(FitError, match="geometry.thickness moves the reference body: its derivative is a difference"):
        fit(closing, tmp_path / "closing", MPI.COMM_SELF)


# the coarse ring closes near tau 1.22 at rate_ac 1 (tests/runs/test_closure.py): the closure located to 1e-8
CLOSES = [*COARSE_2D, "active.rate_ac=1.0", "load.tau_end=2.4", "load.steps=12", "load.check_node_det_F=false",
          "load.closure_tolerance=1e-8", "output.xdmf=false"]


@pytest.mark.slow
def test_a_synthetic_closure_tau_is_recovered_from_30_percent_away(tmp_path):
    truth = run(scene(CLOSES, "load.stop_at_closure=true"), tmp_path / "truth", MPI.COMM_SELF)
    assert truth.ok and truth.rows[-1]["furrow_closed"] == 1.0
    located = truth.rows[-1]["closure_tau"]
    path = _write(tmp_path / "closure.yaml", {
        "name": "closure", "scene": {}, "set": CLOSES,
        "parameters": {"active.rate_ac": {"bounds": [0.5, 2.0], "start": 0.7}}, "target": [{"closure_tau": located}]})
    f = load_fit(path)
    sc, _ = f.scene_at({"active.rate_ac": 0.7})
    assert f.closure and f.taus == [] and sc.load.stop_at_closure and sc.load.tau_end == 2.4
    result = fit(path, tmp_path / "out", MPI.COMM_SELF)
    assert result.ok, result.message
    assert result.fitted["active.rate_ac"] == pytest.approx(1.0, rel=1e-3)
    assert result.forward_runs <= 10
    record = json.loads((tmp_path / "out" / FIT_JSON).read_text())
    assert record["fitted_observables"]["closure_tau"] == pytest.approx(located, rel=1e-6)
    with open(tmp_path / "out" / FIT_CSV, newline="") as fcsv:
        rows = list(csv.DictReader(fcsv))
    assert "closure_tau" in rows[0] and float(rows[0]["closure_tau"]) > 1.7  # 1.22 / 0.7: the start closes later
    # resumed: every run read back (the closure tau's derivatives among fit_run.json's)
    again = fit(path, tmp_path / "out", MPI.COMM_SELF, resume=True)
    assert again.forward_runs == 0 and again.fitted == result.fitted


def test_a_fit_given_as_a_mapping_is_the_fit_its_file_would_be(tmp_path):
    data = {"name": "closure", "scene": {}, "set": CLOSES,
            "parameters": {"active.rate_ac": {"bounds": [0.5, 2.0], "start": 0.7}}, "target": [{"closure_tau": 1.3}]}
    from_file, from_mapping = load_fit(_write(tmp_path / "closure.yaml", data)), load_fit(data)
    assert from_mapping.parameters == from_file.parameters and from_mapping.targets == from_file.targets
    assert from_mapping.scene_at({"active.rate_ac": 0.9})[0] == from_file.scene_at({"active.rate_ac": 0.9})[0]
    with pytest.raises(ConfigError, match=r"^fit: parameters.active.alfa: .*unknown key"):
        load_fit({**data, "parameters": {"active.alfa": [1, 2]}})


@pytest.mark.parametrize("change, message", [
    ({"parameters": {"active.alfa": [1, 2]}}, r"parameters.active.alfa: .*unknown key"),
    ({"parameters": {"active.alpha": [8, 2]}}, r"parameters.active.alpha: bounds \[lower, upper\] with lower < upper"),
    ({"parameters": {"active.alpha": {"bounds": [1, 2], "start": 5}}}, r"start 5 is outside the bounds"),
    ({"parameters": {"active.rate_el": [0.1, 0.2]}}, r"active.rate_el: the scene's value is None"),
    ({"parameters": {"material.nu": [0.1, 0.6]}}, r"parameters: .*material.nu"),
    ({"target": [{"tau": 0.6, "depth": 3.0}]}, r"target\[0\]: depth: not an observable a fit can target"),
    ({"target": [{"tau": 0.6, "h": 0}]}, r"target\[0\].h: a target of 0 has no relative misfit"),
    ({"target": [{"tau": -1, "h": 3}]}, r"target\[0\].tau: a tau > 0"),
    ({"target": [{"tau": 0.6, "h": 3, "weight": {"g": 2}}]}, r"target\[0\].weight: g: no target value"),
    ({"target": [{"h": 3}]}, r"target\[0\]: a mapping with tau"),
    ({"target": [{"tau": 0.6, "closure_tau": 1.4}]}, r"target\[0\]: closure_tau is the tau where the flanks first meet"),
    ({"target": [{"closure_tau": 1.4}, {"closure_tau": 1.5}]}, r"target\[1\]: closure_tau has a target already"),
    ({"max_runs": 0}, r"max_runs: a whole number"),
    ({"set": ["load.stops=[0.2]"]}, r"set: load.stops: set by the fit"),
    ({"sweep": {}}, r"sweep: unknown key \(a fit has"),
])
def test_a_bad_fit_file_is_one_line(tmp_path, capsys, change, message):
    data = {"scene": {}, "set": list(COARSE_2D), "parameters": {"active.alpha": [2, 8]},
            "target": [{"tau": 0.6, "h": 8.0}]}
    data.update(change)
    path = _write(tmp_path / "bad.yaml", data)
    with pytest.raises(ConfigError, match=message) as info:
        load_fit(path)
    assert "\n" not in str(info.value)
    assert main(["fit", str(path), "--output", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err
    if MPI.COMM_WORLD.rank == 0:
        assert err.startswith("error: ") and re.search(message, err) and err.count("\n") == 1
    assert not (tmp_path / "never").exists()


def test_the_fit_scene_steps_to_the_last_target_tau_with_a_stop_at_each(tmp_path):
    path = _write(tmp_path / "f.yaml", {"scene": {}, "set": ["load.tau_end=1.0", "load.steps=10"],
                                        "parameters": {"active.alpha": [2, 8]},
                                        "target": [{"tau": 0.55, "h": 3.0}, {"tau": 1.9, "g": 80.0}]})
    f = load_fit(path)
    sc, rid = f.scene_at({"active.alpha": 5.0})
    assert (sc.load.tau_end, sc.load.steps, sc.load.stops) == (1.9, 19, [0.55])  # the scene's step, 0.1
    assert sc.active.alpha == 5.0 and sc.active.rates == pytest.approx((0.6, 0.12))
    assert rid.startswith("active.alpha=5_") and f.scene_at({"active.alpha": 5.0})[1] == rid
    assert f.scene_at({"active.alpha": 5.0 + 1e-12})[1] != rid
    assert f.residual_scale() == [1 / 3.0, 1 / 80.0] and f.observables == ["h", "g"]


def test_the_confidence_is_the_scaled_inverse_of_the_normal_matrix():
    rng = np.random.default_rng(3)
    J, r = rng.normal(size=(5, 2)), rng.normal(size=5)
    covariance, s2 = confidence(J, r)
    assert s2 == pytest.approx(r @ r / 3)
    assert np.allclose(covariance, s2 * np.linalg.inv(J.T @ J))
    square, s2 = confidence(J[:2], r[:2])  # m = n: no residual variance
    assert math.isnan(s2) and np.isnan(square).all()


def test_the_shipped_fits_validate():
    for path in sorted(Path("configs/fits").glob("*.yaml")):
        f = load_fit(path)
        assert f.parameters and f.targets


@pytest.mark.mpi
@pytest.mark.slow
def test_ranks_agree(tmp_path_factory, target):
    world = MPI.COMM_WORLD
    if world.size == 1:
        pytest.skip("compares a parallel fit with a serial one: run under mpirun -n 2")
    root = Path(world.bcast(str(tmp_path_factory.mktemp("fit")) if world.rank == 0 else None, root=0))
    path = _fit_file(root, target) if world.rank == 0 else None
    path = world.bcast(path, root=0)
    parallel = fit(path, root / "world", world)
    alone = fit(path, tmp_path_factory.mktemp(f"self{world.rank}") / "out", MPI.COMM_SELF)
    assert parallel.ok and parallel.forward_runs == alone.forward_runs
    for key in TRUE:
        assert parallel.fitted[key] == pytest.approx(alone.fitted[key], rel=1e-6)
        assert parallel.fitted[key] == pytest.approx(TRUE[key], rel=1e-3)


def test_a_fields_parameter_is_a_fit_parameter(tmp_path):
    path = _write(tmp_path / "f.yaml", {
        "scene": {}, "set": [*COARSE_2D, "activation.constriction.profile=sigmoid"],
        "parameters": {"activation.constriction.half_width": [20, 80]}, "target": [{"tau": 0.6, "h": 3.0}]})
    f = load_fit(path)
    assert f.parameters[0].start == 50.0  # the schema's default half width
    sc, _ = f.scene_at({"activation.constriction.half_width": 35.0})
    assert sc.activation.constriction.half_width == 35.0


TABLE = [[0, 1.0], [30, 0.8], [60, 0.3], [90, 0.0]]  # the constriction's factor against the distance (um)


@pytest.mark.slow
def test_a_tables_single_factor_is_a_fit_parameter_recovered_from_30_percent_away(tmp_path):
    shaped = [*COARSE_2D, *MEMBRANE, "activation.constriction.profile=table", f"activation.constriction.table={TABLE}"]
    truth = run(scene(shaped), tmp_path / "truth", MPI.COMM_SELF)  # the table as written: factor 0.8 at 30 um
    assert truth.ok, truth.reason
    h = float(truth.rows[-1]["h"])
    path = _write(tmp_path / "table.yaml", {
        "name": "table", "scene": {}, "set": shaped,
        "parameters": {"activation.constriction.table.1": {"bounds": [0.2, 1.0], "start": 0.56}},
        "target": [{"tau": 0.6, "h": h}], "max_runs": 12})
    f = load_fit(path)
    sc, _ = f.scene_at({"activation.constriction.table.1": 0.56})
    assert [tuple(p) for p in sc.activation.constriction.table] == [(0, 1.0), (30, 0.56), (60, 0.3), (90, 0.0)]
    result = fit(path, tmp_path / "out", MPI.COMM_SELF)
    assert result.ok, result.message
    assert result.fitted["activation.constriction.table.1"] == pytest.approx(0.8, rel=1e-3)
    assert result.forward_runs <= 10
    # without its start the fit starts from the scene's own factor; a pair the table has not is bad input
    assert load_fit(_write(tmp_path / "own.yaml", {**yaml.safe_load(path.read_text()), "parameters": {
        "activation.constriction.table.2": [0.1, 0.5]}})).parameters[0].start == 0.3
    with pytest.raises(ConfigError, match=r"table.4: the table activation.constriction.table has 4 pairs"):
        load_fit(_write(tmp_path / "bad.yaml", {**yaml.safe_load(path.read_text()), "parameters": {
            "activation.constriction.table.4": [0.1, 0.5]}}))


@pytest.mark.slow
def test_a_geometric_key_is_fitted_by_differences_of_full_runs(tmp_path):
    """geometry.thickness has no adjoint (no shape derivative): beside an adjoint key its column of the
    Jacobian is two full runs of each iterate (to both target taus), or scipy's differences
    (the fit file's jacobian: 2-point); both recover 30 um and rate_ac 0.6 from 32 um and 0.5."""
    truth = run(scene(COARSE_2D, *MEMBRANE, "geometry.thickness=30", "load.stops=[0.3]"), tmp_path / "truth",
                MPI.COMM_SELF)
    rows = {round(r["tau"], 12): r for r in truth.rows}
    data = {"name": "thick", "scene": {}, "set": [*COARSE_2D, *MEMBRANE],
            "parameters": {"geometry.thickness": {"bounds": [25.0, 40.0], "start": 32.0},
                           "active.rate_ac": {"bounds": [0.3, 1.0], "start": 0.5}},
            "target": [{"tau": tau, "h": float(rows[tau]["h"]), "g": float(rows[tau]["g"])} for tau in (0.3, 0.6)],
            "max_runs": 30}
    runs = {}
    for jacobian in ("adjoint", "2-point"):
        result = fit({**data, "jacobian": jacobian}, tmp_path / jacobian, MPI.COMM_SELF)  # the fit file's key
        assert result.ok and result.fitted["geometry.thickness"] == pytest.approx(30.0, rel=1e-5), jacobian
        assert result.fitted["active.rate_ac"] == pytest.approx(0.6, rel=1e-5), jacobian
        runs[jacobian] = result.forward_runs
    assert runs["adjoint"] <= 10 and runs["2-point"] <= 20  # the adjoint's count leaves out its differences' runs
    with open(tmp_path / "adjoint" / RUNS / result.evaluations[0].id / "sensitivities.csv", newline="") as f:
        methods = {r["key"]: r["method"] for r in csv.DictReader(f)}
    assert methods["geometry.thickness"].startswith("central difference of full runs")
    assert methods["active.rate_ac"].startswith("adjoint")
