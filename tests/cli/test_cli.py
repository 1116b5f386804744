"""The command line's other verbs."""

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
    """pyproject.toml's dolfinx-solver-real range starts at the version the code checks for."""
    import re
    import tomllib
    from pathlib import Path

    import vfurrow_fenicsx

    deps = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())["project"]["dependencies"]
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
