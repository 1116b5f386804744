"""End-to-end behaviour of runs: convergence, invariants, failures and what they leave."""

import json
import re

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.model.active import ActiveStrainLimitError
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run


def _final_shape(sc):
    sim = Simulation(sc, MPI.COMM_SELF)
    sim.stepper().run()  # the model's own step: closure and membrane sweeps included
    X = sim.V.tabulate_dof_coordinates()[:, : sim.mesh.geometry.dim]
    x = X + sim.u.x.array.reshape(X.shape)
    pressure = sim.yolk.pressure(float(sim.yolk.multiplier.value))
    sim.destroy()
    return x, pressure


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D])
@pytest.mark.slow
def test_shape_does_not_depend_on_E(base):
    extra = ["geometry.symmetry=quarter"] if base is COARSE_3D else []
    soft, p_soft = _final_shape(scene(base, *extra, "material.E=1e3", "yolk.method=penalty"))
    stiff, p_stiff = _final_shape(scene(base, *extra, "material.E=1e6", "yolk.method=penalty"))
    assert np.max(np.abs(soft - stiff)) / np.max(np.abs(soft)) < 1e-6
    # the same shape carries stresses and a yolk pressure proportional to E
    assert p_stiff == pytest.approx(1000 * p_soft, rel=1e-6) and abs(p_soft) > 1e-3


def _orders(residuals, floor):
    r = [v for v in residuals if v > floor]
    return [np.log(r[k + 1] / r[k]) / np.log(r[k] / r[k - 1]) for k in range(1, len(r) - 1)]


@pytest.mark.parametrize("method", ["lagrange", "penalty"])
@pytest.mark.slow
def test_newton_converges_quadratically_with_the_yolk(method, tmp_path):
    sc = scene(COARSE_3D, "geometry.symmetry=quarter", f"yolk.method={method}", "load.steps=1",
               "solver.petsc_options.snes_linesearch_type=basic",
               "solver.petsc_options.snes_rtol=1e-14", "solver.petsc_options.snes_atol=1e-11")
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.ok
    residuals = res.record["steps"][0]["residuals"]
    assert residuals[-1] < 1e-9 * residuals[0]
    orders = _orders(residuals, 1e-8)
    assert max(orders[-2:]) > 1.8, (residuals, orders)


@pytest.mark.slow
def test_half_and_full_bodies_agree(tmp_path):
    for base in (COARSE_2D, COARSE_3D):
        rows = {}
        for sym in ("full", "half"):
            sc = scene(base, f"geometry.symmetry={sym}", "load.tau_end=1.2", "load.steps=4")
            # a folder per scene: a run over another scene's completed one is refused (FolderTakenError)
            rows[sym] = run(sc, tmp_path / f"{sc.geometry.dimension}d_{sym}", MPI.COMM_WORLD).rows[-1]
        assert rows["half"]["h"] > 1 and rows["half"]["g"] > 10  # a furrow to measure
        for key in ("h", "g", "h_over_g", "yolk_volume", "yolk_pressure", "min_det_F", "min_det_Fe", "omega_ac"):
            scale = 2.0 if key == "yolk_volume" else 1.0
            assert rows["full"][key] == pytest.approx(scale * rows["half"][key], rel=1e-7, abs=1e-9), key


@pytest.mark.slow
def test_quarter_and_half_bodies_agree(tmp_path):
    half = run(scene(COARSE_3D, "geometry.symmetry=half"), tmp_path / "h", MPI.COMM_WORLD).rows[-1]
    quarter = run(scene(COARSE_3D, "geometry.symmetry=quarter"), tmp_path / "q", MPI.COMM_WORLD).rows[-1]
    for key in ("h", "g", "yolk_pressure", "ap_length", "min_det_F"):
        assert quarter[key] == pytest.approx(half[key], rel=1e-7, abs=1e-9), key
    assert 2 * quarter["yolk_volume"] == pytest.approx(half["yolk_volume"], rel=1e-10)
    # yolk sections: the quarter's are mirrored from the anterior half; the bodies are held at
    # different points (pole vs mid-plane), so compare areas and distances between sections
    for s in (100, 140, 180, 220):
        assert quarter[f"yolk_area_{s}"] == pytest.approx(half[f"yolk_area_{s}"], rel=1e-7)
    for a, b in ((100, 140), (180, 250)):
        dq = quarter[f"section_z_{b}"] - quarter[f"section_z_{a}"]
        dh = half[f"section_z_{b}"] - half[f"section_z_{a}"]
        assert dq == pytest.approx(dh, rel=1e-7)


@pytest.mark.slow
def test_pin_reactions_stay_at_round_off(tmp_path):
    for sym in ("full", "half"):
        res = run(scene(COARSE_3D, f"geometry.symmetry={sym}"), tmp_path / sym, MPI.COMM_WORLD)
        # reactions in pN against yolk-pressure forces of order p_y * element area ~ 1e2 pN
        assert max(r["pin_reaction"] for r in res.rows) < 1e-6


@pytest.mark.slow
def test_outputs_are_written_as_the_run_goes(tmp_path):
    res = run(scene(COARSE_2D), tmp_path, MPI.COMM_WORLD)
    assert res.ok
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "completed" and record["converged_steps"] == 3
    assert all(len(s["residuals"]) == s["iterations"] + 1 for s in record["steps"])
    for key in ("scene", "versions", "dofs", "mpi_size", "wall_time", "setup_time"):
        assert key in record
    header = (tmp_path / "observables.csv").read_text().splitlines()
    assert len(header) == 4
    for col in ("step", "tau", "omega_ac", "omega_el", "yolk_volume", "yolk_volume_target", "yolk_volume_error",
                "yolk_pressure", "newton_iterations", "min_det_F"):
        assert col in header[0].split(",")
    xdmf = (tmp_path / "solution.xdmf").read_text()
    times = sorted({float(t) for t in re.findall(r'<Time Value="([^"]+)"', xdmf)})
    assert times == pytest.approx([0.2, 0.4, 0.6])
    for name in ("displacement", "region", "omega_ac", "omega_el", "von_mises", "sigma_circumferential", "det_Fe"):
        assert f'Name="{name}"' in xdmf
    # every HDF5 reference of the XDMF resolves to a dataset of the declared shape
    import xml.etree.ElementTree as ET

    import h5py

    items = [e for e in ET.parse(tmp_path / "solution.xdmf").iter("DataItem") if e.get("Format") == "HDF"]
    assert len(items) > 7 * 3
    with h5py.File(tmp_path / "solution.h5", "r") as h5:
        for item in items:
            path = item.text.strip().split(":", 1)[1]
            dims = tuple(int(v) for v in item.get("Dimensions").split())
            assert h5[path].shape == dims, path


@pytest.mark.slow
def test_paper_wedge_stops_at_its_limit(tmp_path, capsys):
    # one Q1 layer, 2-point Gauss: 1 - omega_ac / sqrt(3) < 0 once omega_ac > 1.732; in steps of 1,
    # for in steps of 0.5 the cells' corners invert first (at tau 1.25, the node check)
    argv = ["run", "configs/smoke.yaml", "--output", str(tmp_path), "--set", "active.rate_ac=1.0",
            "--set", "load.tau_end=2.0", "--set", "load.steps=2"]
    assert main(argv) == 3  # stopped at the model's limit, not failed
    err = capsys.readouterr().err
    assert "det Fa" in err and "model's limit" in err and "tau = 2" in err
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "stopped" and "det Fa" in record["reason"] and record["limit"] == "det Fa <= 0 (the wedge)"
    assert record["reason"].endswith("The run stopped before the flanks closed.")
    rows = (tmp_path / "observables.csv").read_text().splitlines()
    assert record["converged_steps"] == len(rows) - 1 >= 1
    assert float(rows[-1].split(",")[1]) == pytest.approx(1.0)  # everything up to tau = 1 is kept


@pytest.mark.slow
def test_exponential_wedge_has_no_such_limit():
    """det Fa stays positive however far the exponential wedge goes (the run itself then stops
    where the cells' corners invert: the node check, tests/runs/test_checks.py)."""
    sims = {w: Simulation(scene(COARSE_2D, f"active.wedge={w}", "active.rate_ac=1.0"), MPI.COMM_WORLD)
            for w in ("exponential", "paper")}
    sims["exponential"].check_active_limit(4.0)
    with pytest.raises(ActiveStrainLimitError, match="det Fa"):
        sims["paper"].check_active_limit(2.0)


@pytest.mark.slow
def test_failed_newton_is_cut_then_stops_cleanly(tmp_path):
    sc = scene(COARSE_2D, "solver.petsc_options.snes_max_it=1", "load.max_cuts=2")
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.status == "failed" and "Newton failed" in res.reason and "after 3 successive failed attempts" in res.reason
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "failed" and len(record["failed_attempts"]) == 3


@pytest.mark.slow
def test_step_cut_recovers(tmp_path):
    # four Newton iterations are enough for a small step but not for the whole load at once
    sc = scene(COARSE_2D, "load.steps=1", "load.tau_end=1.2", "solver.petsc_options.snes_max_it=4")
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.ok and res.record["failed_attempts"] and res.rows[-1]["tau"] == pytest.approx(1.2)


@pytest.mark.slow
def test_cut_steps_return_to_the_nominal_grid(tmp_path):
    sc = scene(COARSE_2D, "load.steps=2", "load.tau_end=1.6", "solver.petsc_options.snes_max_it=4")
    taus = [r["tau"] for r in run(sc, tmp_path, MPI.COMM_WORLD).rows]
    assert any(abs(t - 0.8) < 1e-12 for t in taus) and taus[-1] == pytest.approx(1.6) and len(taus) > 2


@pytest.mark.parametrize("overrides", [
    ["active.alpha=0", "active.rate_el=0.15"],
    ["active.alpha=inf"],
    ["active.ectoderm=false"],
    ["yolk.enabled=false"],
    ["geometry.border_width=10", "mesh.layers=2"],
    ["mesh.degree=2"],
])
@pytest.mark.slow
def test_scene_variants_run(overrides, tmp_path):
    res = run(scene(COARSE_2D, *overrides), tmp_path, MPI.COMM_WORLD)
    assert res.ok
    last = res.rows[-1]
    if "active.alpha=0" in overrides:
        assert last["omega_ac"] == 0 and last["omega_el"] > 0
    if "active.alpha=inf" in overrides:
        assert last["omega_el"] == 0 and last["omega_ac"] > 0
    if "yolk.enabled=false" in overrides:
        assert np.isnan(last["yolk_volume"])
    assert last["min_det_F"] > 0


@pytest.mark.slow
def test_peak_memory_is_the_runs_own(tmp_path):
    """A study runs cases one after another in one process: each records its own peak."""
    import numpy as np

    from vfurrow_fenicsx.runs.memory import peak_memory, reset_peak_memory

    reset_peak_memory()
    before = peak_memory(MPI.COMM_WORLD)["peak_memory_mb"]
    ballast = np.ones(300 * 2**20 // 8)  # 300 MiB, touched
    assert peak_memory(MPI.COMM_WORLD)["peak_memory_mb"] > before + 250
    del ballast
    result = run(scene(COARSE_2D), tmp_path / "run", MPI.COMM_WORLD)
    record = json.loads((tmp_path / "run" / "run.json").read_text())
    assert 0 < record["peak_memory_mb"] < before + 200  # the ballast before the run is not its peak
    assert record["peak_memory_total_mb"] >= record["peak_memory_mb"]
    assert result.ok
