"""The library below the command line (``vfurrow_fenicsx.api``): load, run, resume, read back, study; the demo."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.results import ResultsError

ROOT = Path(__file__).resolve().parents[1]
SMOKE = str(ROOT / "configs" / "smoke.yaml")


def test_the_package_gives_the_library_functions():
    assert callable(vf.run) and vf.run is vf.api.run  # not the subpackage of the run layer
    names = ("load_scene", "resume", "read_run", "load_study", "run_study", "sensitivity", "load_fit", "fit")
    assert all(getattr(vf, name) is getattr(vf.api, name) for name in names)
    with pytest.raises(AttributeError):
        vf.no_such_name  # noqa: B018
    # dir() lists the library though its calls are loaded on first use
    assert set(vf.API) <= set(dir(vf)) and "annotations" not in dir(vf)
    # every name of the api module is the package's too (docs/api.md: `vf.<name>`), errors included
    assert set(vf.API) == set(vf.api.__all__)
    assert all(getattr(vf, name) is getattr(vf.api, name) for name in vf.api.__all__)


def test_load_scene_from_a_file_a_mapping_and_a_preset():
    scene = vf.load_scene(SMOKE, ["active.alpha=6"])
    assert scene.active.alpha == 6 and scene.geometry.dimension == 2
    mapping = {"geometry": {"dimension": 2}, "mesh": {"size": 15}}
    assert vf.load_scene(mapping).mesh.size == 15
    assert mapping == {"geometry": {"dimension": 2}, "mesh": {"size": 15}}  # not changed
    plain, fast = vf.load_scene({"geometry": {"dimension": 3}}), vf.load_scene({"geometry": {"dimension": 3}}, preset="fast")
    assert fast.preset == "fast" and fast.mesh.size_circumferential != plain.mesh.size_circumferential
    own = vf.load_scene({"geometry": {"dimension": 3}, "load": {"steps": 7}}, preset="fast")
    assert own.load.steps == 7  # a key the scene sets wins over the preset's
    with pytest.raises(vf.ConfigError, match="active.alfa"):
        vf.load_scene(SMOKE, ["active.alfa=6"])


def test_run_read_back_and_resume(tmp_path):
    result = vf.run(vf.load_scene(SMOKE), tmp_path / "run")
    assert result.ok and len(result.rows) == 3
    folder = vf.read_run(str(tmp_path / "run"))  # a str works as well as a Path
    obs = folder.observables
    assert isinstance(obs["h"], np.ndarray) and len(obs["h"]) == 3
    assert obs["h"][-1] == pytest.approx(result.rows[-1]["h"], rel=1e-11)
    assert folder.status == "completed" and folder.scene["geometry"]["dimension"] == 2
    assert math.isnan(folder.closure_tau)
    last, reference = folder.section("apical"), folder.section("apical", None)
    assert len(last.x) == len(reference.x) and not np.allclose(last.x, reference.x)
    more = vf.resume(tmp_path / "run", ["load.tau_end=0.8", "load.steps=4"])
    assert more.ok and [r["step"] for r in more.rows] == [1, 2, 3, 4]
    assert len(vf.read_run(tmp_path / "run").observables["tau"]) == 4
    with pytest.raises(ResultsError, match="does not exist"):
        vf.read_run(tmp_path / "nothing")


@pytest.mark.slow
def test_run_a_study(tmp_path):
    study_file = tmp_path / "sweep.yaml"
    study_file.write_text(f"base: {SMOKE}\nsweep: {{active.alpha: [2, 6]}}\n")
    study = vf.run_study(study_file, tmp_path / "out")
    assert study.ok and [row["active.alpha"] for row in study.summary()] == ["2", "6"]
    runs = study.runs()
    assert sorted(runs) == [c.id for c in study.study.cases]
    depth = {c.overrides["active.alpha"]: runs[c.id].observables["h"][-1] for c in study.study.cases}
    assert depth[2] > depth[6]  # more elongation per constriction: a deeper furrow at the same tau


@pytest.mark.slow
def test_the_demo_runs(tmp_path):
    out = tmp_path / "demo"
    done = subprocess.run([sys.executable, str(ROOT / "demos" / "alpha_sweep.py"), str(out)], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (out / "h_over_g.png").stat().st_size > 10_000
    lines = [line for line in done.stdout.splitlines() if line.startswith("alpha")]
    assert len(lines) == 5 and all("completed" in line for line in lines)


def test_log_to_console_shows_a_runs_progress(tmp_path, capsys):
    import logging

    from mpi4py import MPI

    from conftest import COARSE_2D

    package = logging.getLogger("vfurrow_fenicsx")
    handlers, level = list(package.handlers), package.level
    try:
        vf.log_to_console()
        vf.run(vf.load_scene("configs/cross_section_2d.yaml", COARSE_2D), tmp_path / "run")
        out = capsys.readouterr().out
        if MPI.COMM_WORLD.rank == 0:
            assert "step   3  tau  0.6000" in out and "completed in" in out
            # why the body is the one it is (a full 3D body: its preset's keys too, tests/model/test_self_contact.py)
            assert "  body: auto: the half ring (every scene is mirror-symmetric" in out
    finally:  # the other tests keep the logging they had
        for handler in package.handlers:
            if handler not in handlers:
                package.removeHandler(handler)
        package.setLevel(level)

