"""The command line's other verbs, and the errors and warnings of a run."""

import json
import re

import pytest

from vfurrow_fenicsx.cli import main


def test_version(capsys):
    assert main(["version"]) == 0
    out = capsys.readouterr().out
    for name in ("vfurrow_fenicsx", "dolfinx", "petsc", "mpi", "python"):
        assert re.search(rf"^{name}: \S", out, re.M)


def test_check_prints_the_resolved_scene(capsys):
    assert main(["check", "configs/smoke.yaml", "--set", "active.alpha=inf"]) == 0
    out = capsys.readouterr().out
    assert "alpha: inf" in out and "petsc_options:" in out and "border_width: 0.0" in out


def test_mesh_writes_tagged_xdmf(tmp_path, capsys):
    assert main(["mesh", "configs/smoke.yaml", "--output", str(tmp_path)]) == 0
    xdmf = (tmp_path / "mesh.xdmf").read_text()
    assert 'Name="regions"' in xdmf and 'Name="surfaces"' in xdmf
    assert not (tmp_path / "solution.xdmf").exists()


def test_run_writes_results(tmp_path):
    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path)]) == 0
    assert (tmp_path / "observables.csv").exists() and (tmp_path / "run.json").exists()


def test_refuses_an_old_dolfinx(monkeypatch):
    import dolfinx
    import pytest

    import vfurrow_fenicsx

    monkeypatch.setattr(dolfinx, "__version__", "0.5.2")
    with pytest.raises(vfurrow_fenicsx.DolfinxVersionError, match="needs dolfinx >= 0.11, found 0.5.2"):
        vfurrow_fenicsx.check_dolfinx()


def test_one_minimum_dolfinx():
    """pyproject.toml's dolfinx-solver-real range (the solver extra) starts at the version the code checks for."""
    import re
    import tomllib
    from pathlib import Path

    import vfurrow_fenicsx

    project = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())["project"]
    deps = [*project["dependencies"], *project["optional-dependencies"]["solver"]]
    spec = next(d for d in deps if d.startswith("dolfinx-solver-real"))
    low = tuple(int(v) for v in re.search(r">=\s*(\d+)\.(\d+)", spec).groups())
    assert low == vfurrow_fenicsx.MIN_DOLFINX


@pytest.mark.slow
def test_verbosity_flags(tmp_path, capsys):
    from mpi4py import MPI

    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path / "n")]) == 0
    normal = capsys.readouterr().out
    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path / "q"), "-q"]) == 0
    quiet = capsys.readouterr().out
    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path / "v"), "-v"]) == 0
    verbose = capsys.readouterr().out
    if MPI.COMM_WORLD.rank == 0:
        assert "step   3" in normal and "newton  0  |R|" not in normal
        assert quiet == ""
        assert "newton  0  |R|" in verbose and "step   3" in verbose
    # the run's own log keeps what the console showed
    assert "step   3" in (tmp_path / "n" / "run.log").read_text()


SHORT = ["--set", "load.tau_end=0.2", "--set", "load.steps=1"]


@pytest.mark.parametrize("option, message", [
    ("snes_linesearch_type=foo", "error: solver.petsc_options (snes_linesearch_type=foo): PETSc rejected the Newton "
                                 "options: Unable to find requested Line Search type foo"),
    ("ksp_type=nope", "error: solver.petsc_options (ksp_type=nope): PETSc rejected the linear solver options: "
                      "Unable to find requested KSP type nope"),
])
def test_a_petsc_rejection_is_one_line_before_any_step(tmp_path, capsys, option, message):
    assert main(["run", "configs/smoke.yaml", "--set", f"solver.petsc_options.{option}", "--output", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err == message + "\n"
    assert not (tmp_path / "r").exists()


def test_an_unread_petsc_option_warns_before_the_first_step_and_fails_under_strict(tmp_path, capsys):
    misspelt = ["--set", "solver.petsc_options.snes_rtoll=1e-8", "--set", "solver.petsc_options.mat_mumps_icntll_14=50"]
    warning = "solver.petsc_options.snes_rtoll: PETSc does not read this option, it has no effect; did you mean snes_rtol?"
    assert main(["run", "configs/smoke.yaml", *misspelt, *SHORT, "--output", str(tmp_path / "w")]) == 0
    out, err = capsys.readouterr()
    assert err.splitlines()[:2] == [f"warning: {warning}", "warning: solver.petsc_options.mat_mumps_icntll_14: PETSc "
                                    "does not read this option, it has no effect; did you mean mat_mumps_icntl_13?"]
    assert "step   1" in out  # the warnings came first, then the run
    assert json.loads((tmp_path / "w" / "run.json").read_text())["warnings"][0] == warning
    assert main(["run", "configs/smoke.yaml", *misspelt, *SHORT, "--strict", "--output", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err.splitlines()[0] == f"error: {warning} (--strict)" and len(err.splitlines()) == 2
    assert not (tmp_path / "s").exists()


@pytest.mark.mpi
def test_options_petsc_reads_are_not_named():
    # MUMPS's options at factorisation, GAMG's at set-up, a viewer at the end of a solve, and the
    # defaults of a solver not in use (mat_mumps_icntl_20 with GAMG) are all read or left unsaid
    from mpi4py import MPI

    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.runs.runner import petsc_option_warnings

    lu = load_scene("configs/smoke.yaml", ["solver.petsc_options.mat_mumps_icntl_14=50", "solver.petsc_options.ksp_view=true"])
    gamg_options = ["solver.petsc_options.ksp_type=cg", "solver.petsc_options.pc_type=gamg",
                    "solver.petsc_options.pc_gamg_threshold=0.01"]
    gamg = load_scene("configs/smoke.yaml", gamg_options)
    assert petsc_option_warnings(lu, MPI.COMM_WORLD) == []
    assert petsc_option_warnings(gamg, MPI.COMM_WORLD) == []
    typo = load_scene("configs/smoke.yaml", ["solver.petsc_options.pc_gamg_treshold=0.01", *gamg_options])
    assert petsc_option_warnings(typo, MPI.COMM_WORLD) == [
        "solver.petsc_options.pc_gamg_treshold: PETSc does not read this option, it has no effect; did you mean "
        "pc_gamg_threshold?"]


def test_the_faceted_membrane_is_warned_of(capsys):
    from mpi4py import MPI

    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.logs import setup_logging
    from vfurrow_fenicsx.runs.runner import check_scene

    setup_logging()
    faceted = load_scene("configs/smoke.yaml", ["vitelline.enabled=true", "vitelline.surface=faceted"])
    [warning] = check_scene(faceted, MPI.COMM_WORLD)
    assert warning.startswith("vitelline.surface: faceted fails at the first step in 2D and 3D")
    assert "bench/README.md, section 2" in warning and "Limitations" in warning
    assert capsys.readouterr().err == f"warning: {warning}\n"
    assert check_scene(load_scene("configs/smoke.yaml", ["vitelline.enabled=true"]), MPI.COMM_WORLD) == []


def test_set_with_its_value_as_a_second_word_says_how_to_write_it(capsys):
    assert main(["check", "configs/smoke.yaml", "--set", "active.alpha", "6"]) == 2
    assert capsys.readouterr().err == "error: --set active.alpha: give KEY=VALUE as one word, e.g. --set active.alpha=6\n"
    assert main(["check", "configs/smoke.yaml", "--set", "active.alpha=6"]) == 0


def test_a_study_given_a_scene_file_says_to_run_it(capsys):
    assert main(["study", "configs/smoke.yaml", "--output", "/nonexistent/never"]) == 2
    err = capsys.readouterr().err
    assert "geometry: unknown key" in err and "this looks like a scene file, run it with" in err


def test_membrane_keys_set_without_the_membrane_are_warned_of(capsys):
    from mpi4py import MPI

    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.logs import setup_logging
    from vfurrow_fenicsx.runs.runner import check_scene

    setup_logging()
    sc = load_scene("configs/cross_section_2d.yaml", ["vitelline.enabled=false", "vitelline.unilateral_half_angle=50"])
    [warning] = check_scene(sc, MPI.COMM_WORLD)
    assert warning == "vitelline.unilateral_half_angle: set, but unused: the scene has no membrane (vitelline.enabled: false)"
    capsys.readouterr()
    # the half ring's closure on the mirror plane reads the contact's keys; the preset's own are not named
    assert load_scene("configs/cross_section_2d.yaml", ["vitelline.enabled=false", "vitelline.tolerance=0.02"]
                      ).unused_keys() == []
    none = load_scene("configs/alpha4.yaml", ["vitelline.enabled=false", "vitelline.closure=false",
                                              "vitelline.penalty=1e3", "geometry.symmetry=full"])
    assert none.unused_keys() == ["vitelline.penalty"]  # alpha4.yaml's own surface: bspline is the default
    # a 3D body's crossing checks read the tolerance (their depth) with no contact at all; a 2D ring's do not
    assert load_scene("configs/alpha4.yaml", ["vitelline.enabled=false", "vitelline.closure=false",
                                              "vitelline.tolerance=0.02", "geometry.symmetry=full"]).unused_keys() == []
    assert load_scene("configs/cross_section_2d.yaml", ["vitelline.enabled=false", "vitelline.closure=false",
                                                        "vitelline.tolerance=0.02"]).unused_keys() == ["vitelline.tolerance"]
    assert load_scene("configs/alpha4_no_vitelline.yaml").unused_keys() == []
    # the penalty's own keys with the null-space membrane (the paper's preset), named for it
    nullspace = load_scene("configs/cross_section_2d.yaml", ["preset=paper", "vitelline.penalty_step_solves=8"])
    assert nullspace.vitelline.method == "nullspace"
    assert nullspace.unused_by_reason() == {
        "the null-space contact (vitelline.method: nullspace)": ["vitelline.penalty_step_solves"]}
    # the self-contact's keys where no surface has it: a 3D half or quarter body (auto gives none)
    no_self = load_scene("configs/alpha4.yaml", ["self_contact.edges=true", "self_contact.clearance=0.02"])
    assert no_self.unused_by_reason() == {
        "no self-contact (self_contact.surfaces resolves to none)": ["self_contact.clearance", "self_contact.edges"]}
    assert load_scene("configs/alpha4.yaml", ["self_contact.edges=true", "self_contact.surfaces=apical",
                                              "geometry.symmetry=full"]).unused_keys() == []
    assert check_scene(load_scene("configs/cross_section_2d.yaml"), MPI.COMM_WORLD) == []
