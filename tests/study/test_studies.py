"""Studies: base scenes, sweep expansion and case ids, the study folder and summary, --list,
--case, failures recorded, --resume and --jobs, on tiny 2D cases (tau 0.4 in 2 steps)."""

import csv
import dataclasses
import json
import math
import re
from pathlib import Path

import pytest
import yaml
from mpi4py import MPI

import vfurrow_fenicsx as vf
from conftest import COARSE_2D
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.study import folder as study_folder
from vfurrow_fenicsx.study import runner as study_runner
from vfurrow_fenicsx.study.file import case_slug, expand_sweep, legacy_case_id, load_study, scene_hash
from vfurrow_fenicsx.study.folder import summary_rows

TINY = [*COARSE_2D, "load.tau_end=0.4", "load.steps=2"]
FAIL = {"solver.petsc_options.snes_max_it": 1, "load.max_cuts": 0}  # Newton cannot converge, no cut allowed


def _write(path: Path, data) -> Path:
    """A YAML file written by rank 0 and seen by all."""
    if MPI.COMM_WORLD.rank == 0:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    MPI.COMM_WORLD.barrier()
    return path


def _tiny_study(folder: Path, sweep, **more) -> Path:
    return _write(folder / "tiny.yaml", {"scene": {}, "set": TINY, "sweep": sweep, **more})


def _summary(folder: Path) -> list[dict[str, str]]:
    with open(folder / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------------------- base scenes
def test_base_scenes_merge_deeply_and_chain(tmp_path):
    _write(tmp_path / "a.yaml", "name: a_name\ngeometry: {dimension: 2, thickness: 20}\nmesh: {size: 10}\n"
                                "solver: {petsc_options: {snes_rtol: 1.0e-6}}\nvitelline: {enabled: true}\n")
    _write(tmp_path / "sub" / "b.yaml", "base: ../a.yaml\ngeometry: {thickness: 25}\nsolver: {petsc_options: {snes_max_it: 7}}\n")
    _write(tmp_path / "c.yaml", "base: sub/b.yaml\nmesh: {size: 14}\nvitelline:\n")
    sc = load_scene(tmp_path / "c.yaml")
    assert sc.name == "c"  # the file's own stem, not the base's name
    assert (sc.geometry.dimension, sc.geometry.thickness, sc.mesh.size) == (2, 25.0, 14.0)
    assert sc.solver.petsc_options["snes_rtol"] == 1e-6 and sc.solver.petsc_options["snes_max_it"] == 7
    assert sc.vitelline.enabled  # an empty section keeps the base's
    assert load_scene(tmp_path / "c.yaml", ["geometry.thickness=30"]).geometry.thickness == 30


def test_base_cycles_and_missing_bases_are_refused(tmp_path):
    _write(tmp_path / "x.yaml", "base: y.yaml\n")
    _write(tmp_path / "y.yaml", "base: x.yaml\n")
    with pytest.raises(ConfigError, match=r"cycle: .*x\.yaml -> .*y\.yaml -> .*x\.yaml"):
        load_scene(tmp_path / "x.yaml")
    _write(tmp_path / "z.yaml", "base: nowhere.yaml\n")
    with pytest.raises(ConfigError, match="z.yaml: base: nowhere.yaml: config file not found"):
        load_scene(tmp_path / "z.yaml")


@pytest.mark.parametrize("scene, changes", [
    ("alpha4_no_ectoderm", ["active.ectoderm=false"]),
    ("alpha4_no_vitelline", ["vitelline.enabled=false"]),
    ("alpha4_no_yolk", ["yolk.enabled=false"]),
    ("alpha4_no_yolk_no_vitelline", ["yolk.enabled=false", "vitelline.enabled=false"]),
    ("alpha4_yolk_minus", ["yolk.volume_fraction=-0.025"]),
    ("alpha4_yolk_plus", ["yolk.volume_fraction=0.025"]),
])
def test_the_alpha4_scenes_are_the_reference_with_their_changes(scene, changes):
    got = load_scene(f"configs/{scene}.yaml").to_dict()
    want = load_scene("configs/alpha4.yaml", [*changes, f"name={scene}", f"output.dir=results/{scene}"]).to_dict()
    assert got == want


# --------------------------------------------------------------------------- sweeps and ids
def test_a_plain_mapping_is_a_product():
    cases = expand_sweep({"active.alpha": [1, 2], "geometry.thickness": [28, 32]})
    assert cases == [{"active.alpha": 1, "geometry.thickness": 28}, {"active.alpha": 1, "geometry.thickness": 32},
                     {"active.alpha": 2, "geometry.thickness": 28}, {"active.alpha": 2, "geometry.thickness": 32}]
    assert expand_sweep({"product": {"active.alpha": [1, 2], "geometry.thickness": [28, 32]}}) == cases


def test_zip_cases_and_combined_blocks():
    assert expand_sweep({"zip": {"a.b": [1, 2], "c.d": [3, 4]}}) == [{"a.b": 1, "c.d": 3}, {"a.b": 2, "c.d": 4}]
    assert expand_sweep({"cases": [{}, {"a.b": 1}]}) == [{}, {"a.b": 1}]
    combined = expand_sweep([{"cases": [{"active.alpha": 0, "active.rate_el": 0.15}]},
                             {"product": {"active.alpha": [1, "inf"]}}, {"a.b": [5]}])
    assert combined == [{"active.alpha": 0, "active.rate_el": 0.15}, {"active.alpha": 1}, {"active.alpha": "inf"},
                        {"a.b": 5}]
    assert expand_sweep(None) == [{}]


@pytest.mark.parametrize("sweep, message", [
    ({"zip": {"a.b": [1, 2, 3], "c.d": [1, 2]}}, "sweep.zip: the lists must have equal lengths, got a.b 3, c.d 2"),
    ({"product": {"a.b": 1}}, "sweep.product.a.b: a non-empty list"),
    ({"a.b": []}, "sweep.a.b: a non-empty list"),
    ({"product": {"a.b": [1]}, "cases": [{}]}, "sweep: one of product, zip or cases per block"),
    ([{"cases": [3]}], r"sweep\[0\].cases\[0\]: a mapping"),
    ([], "sweep: an empty list"),
])
def test_bad_sweeps(sweep, message):
    with pytest.raises(ConfigError, match=message):
        expand_sweep(sweep)


def test_case_ids_are_readable_safe_and_stable(tmp_path):
    assert case_slug({"active.alpha": 3}) == "active.alpha=3"
    assert case_slug({"active.alpha": math.inf}) == "active.alpha=inf"
    assert case_slug({"active.alpha": 0, "active.rate_el": 0.15}) == "active.alpha=0_active.rate_el=0.15"
    assert case_slug({"vitelline.enabled": False}) == "vitelline.enabled=false"
    assert case_slug({}) == "base"
    assert case_slug({"mesh.cache_dir": "/tmp/a b"}) == "mesh.cache_dir=-tmp-a-b"
    path = _tiny_study(tmp_path, {"active.alpha": [1, 4]})
    ids = [c.id for c in load_study(path).cases]
    assert ids == [c.id for c in load_study(path).cases]
    assert [i.rsplit("_", 1)[0] for i in ids] == ["active.alpha=1", "active.alpha=4"]
    assert all(len(i.rsplit("_", 1)[1]) == 8 for i in ids) and len(set(ids)) == 2
    assert legacy_case_id(3, {"active.alpha": 3}) == "003_active.alpha=3"


def test_a_sweep_over_a_tables_single_factor(tmp_path):
    table = ["activation.constriction.profile=table", "activation.constriction.table=[[0, 1], [30, 0.8], [60, 0]]"]
    path = _write(tmp_path / "table.yaml", {"scene": {}, "set": [*TINY, *table, "activation.constriction.table.2=0.1"],
                                            "sweep": {"activation.constriction.table.1": [0.4, 0.9]}})
    cases = load_study(path).cases
    assert [c.scene.activation.constriction.table for c in cases] == [[(0, 1), (30, 0.4), (60, 0.1)],
                                                                      [(0, 1), (30, 0.9), (60, 0.1)]]
    _write(path, {"scene": {}, "set": [*TINY, "activation.constriction.table.1=0.5"]})
    with pytest.raises(ConfigError, match="set: activation.constriction.table.1: the factor of a table's pair 1, but "
                                          "activation.constriction.table is not set"):
        load_study(path)


def test_case_ids_follow_the_parameters_not_the_position(tmp_path):
    """Reordering, inserting and removing sweep values leaves every other case's id as it was;
    a change of the scene under the same overrides changes the hash."""
    ids = {c.overrides["active.alpha"]: c.id for c in load_study(_tiny_study(tmp_path, {"active.alpha": [1, 4, 6]})).cases}
    moved = load_study(_tiny_study(tmp_path, {"active.alpha": [6, 2, 1]})).cases
    assert [c.id for c in moved if c.overrides["active.alpha"] != 2] == [ids[6], ids[1]]
    assert [c.index for c in moved] == [0, 1, 2]  # the position stays the order and --case INDEX
    other = load_study(_write(tmp_path / "nu.yaml", {"scene": {"material": {"nu": 0.25}}, "set": TINY,
                                                     "sweep": {"active.alpha": [1]}})).cases[0]
    assert other.id != ids[1] and other.id.startswith("active.alpha=1_")
    assert scene_hash(other.scene) == other.id.rsplit("_", 1)[1]
    clone = other.scene.model_copy(deep=True)
    clone.name, clone.output.dir = "else", "/elsewhere"
    assert scene_hash(clone) == scene_hash(other.scene)  # name and folder are the study's
    with pytest.raises(ConfigError, match=r"cases 0 and 2 are the same case \(active.alpha=1_"):
        load_study(_tiny_study(tmp_path, {"active.alpha": [1, 2, 1]}))


# --------------------------------------------------------------------------- the study file
def test_a_study_on_a_base_file_and_on_an_inline_scene(tmp_path):
    _write(tmp_path / "scenes" / "ring.yaml", "geometry: {dimension: 2}\nmesh: {size: 12}\n")
    _write(tmp_path / "studies" / "s1.yaml", "base: ../scenes/ring.yaml\nset: [load.steps=2]\nsweep: {active.alpha: [2, 3]}\n")
    s1 = load_study(tmp_path / "studies" / "s1.yaml")
    assert s1.name == "s1" and s1.ranks == 1 and s1.keys == ["active.alpha"]
    assert [(c.scene.geometry.dimension, c.scene.load.steps, c.scene.active.alpha) for c in s1.cases] == [(2, 2, 2), (2, 2, 3)]
    assert s1.cases[0].scene.name == f"s1/{s1.cases[0].id}" and s1.cases[0].id.startswith("active.alpha=2_")
    assert s1.source["base"] == str((tmp_path / "scenes" / "ring.yaml").resolve())  # as copied to DIR/study.yaml
    _write(tmp_path / "studies" / "s2.yaml",
           "name: two\nscene: {base: ../scenes/ring.yaml, mesh: {size: 15}}\nranks: 2\nsweep: {cases: [{}]}\n")
    s2 = load_study(tmp_path / "studies" / "s2.yaml")
    assert s2.name == "two" and s2.ranks == 2 and [c.id.rsplit("_", 1)[0] for c in s2.cases] == ["base"]
    assert (s2.cases[0].scene.geometry.dimension, s2.cases[0].scene.mesh.size) == (2, 15.0)


@pytest.mark.parametrize("text, message", [
    ("scene: {}\nsweep: {active.alpha: [1, -1]}\n", r"case 1 \(active.alpha=-1\): active.alpha"),
    ("scene: {}\nsweep: {active.alfa: [1]}\n", r"case 0 \(active.alfa=1\): active.alfa: unknown key"),
    ("scene: {}\nset: [load.stepz=3]\n", "set: load.stepz: unknown key"),
    ("scene: {}\nsweep: {output.dir: [a]}\n", "output.dir: set by the study"),
    ("scene: {}\nswep: {}\n", "swep: unknown key"),
    ("sweep: {active.alpha: [1]}\n", "either base: FILE"),
    ("scene: {}\nranks: 0\n", "ranks: a whole number"),
])
def test_an_invalid_study_exits_2_with_one_line(tmp_path, capsys, text, message):
    path = _write(tmp_path / "bad.yaml", text)
    with pytest.raises(ConfigError, match=message):
        load_study(path)
    assert main(["study", str(path), "--list"]) == 2
    err = capsys.readouterr().err
    if MPI.COMM_WORLD.rank == 0:
        assert err.startswith("error: ") and re.search(message, err) and err.count("\n") == 1


@pytest.mark.slow
def test_the_shipped_studies_validate():
    for path in sorted(Path("configs/studies").glob("*.yaml")):
        load_study(path)
    for name, dimension in (("alpha_3d", 3), ("alpha_2d", 2)):
        study = load_study(f"configs/studies/{name}.yaml")
        assert len(study.cases) == 14 and {c.scene.geometry.dimension for c in study.cases} == {dimension}
        assert [c.scene.active.alpha for c in study.cases] == [*range(13), math.inf]
        assert study.cases[0].scene.active.rates == (0.0, 0.15)
    constraints = load_study("configs/studies/constraints.yaml").cases
    assert [c.scene.yolk.volume_fraction for c in constraints] == [0, 0, 0, 0, -0.025, 0.025]
    material = load_study("configs/studies/material.yaml").cases
    assert max(c.scene.material.E for c in material) / min(c.scene.material.E for c in material) >= 1e4
    assert [(c.scene.mesh.size, c.scene.mesh.degree) for c in load_study("configs/studies/resolution.yaml").cases] == \
        [(12, 1), (8, 1), (6, 1), (12, 2)]


def test_list_prints_the_cases(tmp_path, capsys):
    path = _tiny_study(tmp_path, [{"cases": [{}, FAIL]}, {"active.alpha": [1, "inf"]}])
    assert main(["study", str(path), "--list"]) == 0
    out = capsys.readouterr().out
    if MPI.COMM_WORLD.rank == 0:
        ids = [c.id for c in load_study(path).cases]
        assert out.splitlines() == [
            ids[0],
            f"{ids[1]}\tsolver.petsc_options.snes_max_it=1 load.max_cuts=0",
            f"{ids[2]}\tactive.alpha=1",
            f"{ids[3]}\tactive.alpha=inf"]
        assert [i.rsplit("_", 1)[0] for i in ids] == [
            "base", "solver.petsc_options.snes_max_it=1_load.max_cuts=0", "active.alpha=1", "active.alpha=inf"]
    assert not (tmp_path / "results").exists()


# --------------------------------------------------------------------------- the summary
def test_summary_columns_and_closure_tau(tmp_path):
    """The summary from hand-made case folders: a closing, a failed, a missing and a running case."""
    path = _tiny_study(tmp_path, [{"cases": [{"active.alpha": 2}, FAIL]}, {"active.alpha": [3, 4]}])
    study, out = load_study(path), tmp_path / "out"
    columns = "step,tau,h,newton_iterations,furrow_closed,negative_directions\n"
    for case, status, rows in ((study.cases[0], "completed", "1,0.1,3,4,0,0\n2,0.2,5,3,1,nan\n3,0.3,6,2,1,2\n"),
                               (study.cases[1], "failed", ""), (study.cases[3], "running", "1,0.1,2,5,0,0\n")):
        folder = study_folder.case_folder(out, case)
        folder.mkdir(parents=True)
        steps = [{"iterations": int(r.split(",")[3])} for r in rows.split()]
        record = {"status": status, "reason": "Newton failed\nat tau = 0.1" if status == "failed" else "", "steps": steps}
        if status != "running":
            record.update(wall_time=1.5, tau_reached=0.3 if rows else 0.0)
        (folder / "run.json").write_text(json.dumps(record))
        if rows:
            (folder / "observables.csv").write_text(columns + rows)
    names, rows = summary_rows(study, out)
    assert names == ["case", "folder", "active.alpha", "solver.petsc_options.snes_max_it", "load.max_cuts", "status",
                     "reason", "wall_time", "newton_iterations", "closure_tau", "unstable_tau", "tau_reached", "dofs",
                     "mpi_size", "peak_memory_mb", "peak_memory_total_mb", "tau", "h", "furrow_closed", "negative_directions"]
    first, failed, missing, running = rows
    assert first["folder"] == f"cases/{study.cases[0].id}" and first["active.alpha"] == "2" and "load.max_cuts" not in first
    assert (first["status"], first["wall_time"], first["newton_iterations"]) == ("completed", "1.5", "9")
    assert (first["closure_tau"], first["tau_reached"], first["tau"], first["h"], first["furrow_closed"]) == \
        ("0.2", "0.3", "0.3", "6", "1")
    assert first["unstable_tau"] == "0.3"  # the first step with a negative direction (nan: not counted)
    assert (failed["status"], failed["reason"], failed["load.max_cuts"]) == ("failed", "Newton failed at tau = 0.1", "0")
    assert failed["closure_tau"] == "" and failed["tau_reached"] == "0" and "h" not in failed
    assert missing["status"] == "missing" and missing["case"] == study.cases[2].id
    assert (running["status"], running["tau_reached"], running["closure_tau"], running["unstable_tau"]) == \
        ("running", "0.1", "", "")
    assert study_folder.write_summary(study, out) == ["completed", "failed", "missing", "running"]
    assert [r["case"] for r in _summary(out)] == [c.id for c in study.cases]


# --------------------------------------------------------------------------- running
@pytest.mark.mpi
@pytest.mark.slow
def test_a_failed_case_is_recorded_and_resume_reruns_only_it(shared_path):
    path = _tiny_study(shared_path, {"cases": [{"active.alpha": 4}, FAIL, {"active.alpha": "inf"}]})
    out = shared_path / "out"
    assert main(["study", str(path), "--output", str(out)]) == 1  # one failed: status 1, the study went on
    rows = _summary(out)
    assert [r["status"] for r in rows] == ["completed", "failed", "completed"]
    assert "Newton failed" in rows[1]["reason"] and rows[1]["tau_reached"] == "0"
    assert float(rows[0]["newton_iterations"]) > 0 and rows[0]["tau_reached"] == "0.4" and rows[0]["h"] != ""
    for case in load_study(path).cases:
        folder = out / "cases" / case.id
        assert {"run.json", "observables.csv", "run.log", "scene.yaml", "solution.xdmf"} <= {p.name for p in folder.iterdir()} \
            or case.index == 1
        assert yaml.safe_load((folder / "scene.yaml").read_text()) == json.loads((folder / "run.json").read_text())["scene"]
    assert yaml.safe_load((out / "study.yaml").read_text())["set"] == TINY
    assert load_study(out / "study.yaml").name == "tiny"  # the copy runs as the study it copies

    stamps = {c.id: (out / "cases" / c.id / "run.json").stat().st_mtime_ns for c in load_study(path).cases}
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 1
    again = {c.id: (out / "cases" / c.id / "run.json").stat().st_mtime_ns for c in load_study(path).cases}
    assert [again[k] == stamps[k] for k in stamps] == [True, False, True]  # completed skipped, failed rerun

    # the failing case repaired: resume runs it, and now every case completed
    _tiny_study(shared_path, {"cases": [{"active.alpha": 4}, {**FAIL, "solver.petsc_options.snes_max_it": 25},
                                        {"active.alpha": "inf"}]})
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 0  # a new id: the case is new
    assert [r["status"] for r in _summary(out)] == ["completed"] * 3


@pytest.mark.mpi
@pytest.mark.slow
def test_case_runs_one_case_and_updates_the_summary(shared_path):
    path = _tiny_study(shared_path, {"active.alpha": [2, 5]})
    out = shared_path / "out"
    second = load_study(path).cases[1].id
    assert main(["study", str(path), "--case", second, "--output", str(out)]) == 0
    assert [r["status"] for r in _summary(out)] == ["missing", "completed"]
    record = json.loads((out / "cases" / second / "run.json").read_text())
    assert record["mpi_size"] == MPI.COMM_WORLD.size and record["scene"]["active"]["alpha"] == 5
    assert main(["study", str(path), "--case", "0", "--output", str(out)]) == 0
    assert [r["status"] for r in _summary(out)] == ["completed", "completed"]
    assert main(["study", str(path), "--case", "7", "--output", str(out)]) == 2


@pytest.mark.mpi
@pytest.mark.slow
def test_a_study_of_some_of_its_cases_runs_them_and_lists_every_case(shared_path):
    """A slice or a filter of ``study.cases`` runs as a study: its cases found by id, not by their
    index in the whole study (which is past the end of a slice); the exit status is theirs, the
    summary lists the file's every case."""
    path = _tiny_study(shared_path, {"active.alpha": [2, 5, 8]})
    out = shared_path / "out"
    whole = load_study(path)
    some = dataclasses.replace(whole, cases=whole.cases[1:])  # indices 1 and 2 at positions 0 and 1
    result = vf.run_study(some, out)
    assert result.status == 0 and result.ok
    assert result.statuses() == {c.id: "completed" for c in whole.cases[1:]}  # this study's cases only
    rows = _summary(out)
    assert [r["case"] for r in rows] == [c.id for c in whole.cases]
    assert [r["status"] for r in rows] == ["missing", "completed", "completed"]
    assert json.loads((out / "cases" / whole.cases[2].id / "run.json").read_text())["scene"]["active"]["alpha"] == 8
    assert set(result.runs()) == {c.id for c in whole.cases[1:]}

    assert some.case("2") is some.cases[1] and some.case(whole.cases[1].id) is some.cases[0]  # the index, not the place
    with pytest.raises(ConfigError, match=r"--case 0: no such case .*\(indices 1, 2, or an id"):
        some.case(0)
    # --case of the slice: the case of that index; the summary still lists all three
    assert vf.run_study(some, out, case=2, resume=True).status == 0
    assert [r["status"] for r in _summary(out)] == ["missing", "completed", "completed"]

    first = dataclasses.replace(whole, cases=[c for c in whole.cases if c.overrides["active.alpha"] < 3])
    if MPI.COMM_WORLD.size == 1:  # --jobs: its own processes, each finding its case by id in the file
        assert vf.run_study(first, out, jobs=1).status == 0
    else:
        assert vf.run_study(first, out).status == 0
    assert [r["status"] for r in _summary(out)] == ["completed"] * 3


@pytest.mark.slow
def test_resume_reruns_a_case_whose_scene_changed(tmp_path):
    path = _tiny_study(tmp_path, {"active.alpha": [3]})
    out = tmp_path / "out"
    assert main(["study", str(path), "--output", str(out)]) == 0
    before = load_study(path).cases[0].id
    _write(path, {"scene": {"material": {"nu": 0.25}}, "set": TINY, "sweep": {"active.alpha": [3]}})
    after = load_study(path).cases[0].id
    assert after != before  # another scene, another id
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 0
    record = json.loads((out / "cases" / after / "run.json").read_text())
    assert record["scene"]["material"]["nu"] == 0.25
    assert [r["case"] for r in _summary(out)] == [after]


def _stamps(out: Path) -> dict[str, int]:
    return {f.name: (f / "run.json").stat().st_mtime_ns for f in (out / "cases").iterdir() if (f / "run.json").is_file()}


@pytest.mark.slow
def test_resume_after_reordering_and_inserting_runs_only_the_new_case(tmp_path):
    path = _tiny_study(tmp_path, {"active.alpha": [2, 6]})
    out = tmp_path / "out"
    assert main(["study", str(path), "--output", str(out)]) == 0
    first = _stamps(out)
    _tiny_study(tmp_path, {"active.alpha": [6, 4, 2]})  # reordered, a value inserted in the middle
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 0
    again, new = _stamps(out), load_study(path).cases[1].id
    assert set(again) == {*first, new} and all(again[k] == first[k] for k in first)
    assert [r["active.alpha"] for r in _summary(out)] == ["6", "4", "2"]
    assert [r["status"] for r in _summary(out)] == ["completed"] * 3


@pytest.mark.slow
def test_resume_adopts_a_folder_written_with_index_ids(tmp_path):
    """A study folder of the earlier ids (``000_active.alpha=2``): its completed cases are renamed
    and skipped; the summary then names the ids of today."""
    path = _tiny_study(tmp_path, {"active.alpha": [2, 6]})
    out = tmp_path / "out"
    assert main(["study", str(path), "--output", str(out)]) == 0
    cases = load_study(path).cases
    for case in cases:  # as the earlier version laid it out
        (out / "cases" / case.id).rename(out / "cases" / legacy_case_id(case.index, case.overrides))
    (out / "cases" / "002_active.alpha=9").mkdir()  # of no case: left alone
    stamps = _stamps(out)
    _tiny_study(tmp_path, {"active.alpha": [6, 2]})
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 0
    assert (out / "cases" / "002_active.alpha=9").is_dir()
    for case in cases:
        legacy = legacy_case_id(case.index, case.overrides)
        assert (out / "cases" / case.id / "run.json").stat().st_mtime_ns == stamps[legacy]  # not run again
    assert [r["case"] for r in _summary(out)] == [cases[1].id, cases[0].id]


@pytest.mark.slow
@pytest.mark.slow
def test_jobs_runs_cases_side_by_side_as_processes(tmp_path, capsys, monkeypatch):
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("--jobs starts its own processes: run without mpirun")
    path = _tiny_study(tmp_path, {"active.alpha": [2, 5, 8]})
    out = tmp_path / "out"
    command = study_runner.case_command

    def crash_the_last(study, out_dir, case):  # a case whose process dies without a word in run.json
        return [*command(study, out_dir, case)[:1], "-c", "raise SystemExit(7)"] if case.index == 2 else \
            command(study, out_dir, case)

    assert main(["study", str(path), "--jobs", "0", "--output", str(out)]) == 2
    monkeypatch.setattr(study_runner, "case_command", crash_the_last)
    assert main(["study", str(path), "--jobs", "2", "--output", str(out)]) == 1
    rows = _summary(out)
    assert [r["status"] for r in rows] == ["completed", "completed", "failed"]
    assert rows[2]["reason"] == "the case's process exited with status 7: no output"
    assert {json.loads((out / "cases" / r["case"] / "run.json").read_text())["mpi_size"] for r in rows[:2]} == {1}
    lines = capsys.readouterr().out.splitlines()
    progress = [line for line in lines if line.startswith("[")]
    assert [line[:6] for line in progress] == ["[1/3] ", "[2/3] ", "[3/3] "]  # in the order they finish
    assert sum(f" {load_study(path).cases[2].id} failed in " in line for line in progress) == 1
    assert all(" s; about " in line and line.endswith(" s left") for line in progress)
    assert not any("step " in line for line in lines)  # the cases' own logs stay in their run.log


def test_warnings_in_a_study_name_their_case(tmp_path, capsys):
    # an unread PETSc option (warned before the first step) and step cuts (snes_max_it 2 fails the first attempts)
    study = _tiny_study(tmp_path, {"cases": [{"solver.petsc_options.snes_rtoll": 1e-8},
                                             {"solver.petsc_options.snes_max_it": 2, "load.max_cuts": 2}]})
    assert main(["study", str(study), "--output", str(tmp_path / "out")]) == 1
    warnings = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("warning: ")]
    ids = [c.id for c in load_study(study).cases]
    assert warnings[0] == (f"warning: case {ids[0]}: solver.petsc_options.snes_rtoll: PETSc does not read this option, "
                           "it has no effect; did you mean snes_rtol?")
    cuts = [ln for ln in warnings if "cutting the step" in ln]
    assert cuts and all(ln.startswith(f"warning: case {ids[1]}: step to tau ") for ln in cuts)
    assert all(ln.startswith((f"warning: case {ids[0]}", f"warning: case {ids[1]}")) for ln in warnings)


def test_strict_stops_a_study_with_an_unread_option_before_any_case(tmp_path, capsys):
    study = _tiny_study(tmp_path, {"cases": [{}, {"solver.petsc_options.ksp_rtoll": 1e-3}]})
    assert main(["study", str(study), "--output", str(tmp_path / "out"), "--strict"]) == 2
    err = capsys.readouterr().err
    case = load_study(study).cases[1].id
    assert err == (f"error: case {case}: solver.petsc_options.ksp_rtoll: PETSc does not read this option, it has no "
                   "effect (--strict)\n")
    assert not (tmp_path / "out").exists()
