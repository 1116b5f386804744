"""The closure point located by bisection inside the load step where the flanks first meet."""

from __future__ import annotations

import json
import math
import re

import pytest
from mpi4py import MPI

import vfurrow_fenicsx as vf
from conftest import COARSE_2D, scene
from vfurrow_fenicsx.runs.runner import resume, run

# the flanks meet near tau 1.22; the coarse shell's apical corners fold from tau 1.2 (omega_ac 1.2),
# which the closure's mechanics here do not mind
CLOSES = [*COARSE_2D, "active.rate_ac=1.0", "load.tau_end=1.6", "load.check_node_det_F=false"]


def _closure(steps: int, folder, tolerance: float = 0.01):
    res = run(scene(CLOSES, f"load.steps={steps}", f"load.closure_tolerance={tolerance}"), folder, MPI.COMM_WORLD)
    assert res.ok
    return res


@pytest.mark.slow
def test_the_located_closure_agrees_with_ten_times_finer_load_steps(tmp_path):
    # the fine grid's steps (0.02) within twice its tolerance: its closure step is its own bracket
    coarse, fine = _closure(8, tmp_path / "coarse"), _closure(80, tmp_path / "fine", tolerance=0.0101)
    grid = _closure(80, tmp_path / "grid", tolerance=0.0)  # the fine grid's own first closed step
    located = coarse.rows[-1]["closure_tau"]
    assert abs(located - fine.rows[-1]["closure_tau"]) <= 0.01 + 0.0101  # each within its tolerance
    first_closed = grid.rows[-1]["closure_tau"]
    assert first_closed - 0.02 - 0.01 <= located <= first_closed + 0.01  # the fine grid brackets it within 0.02
    lo, hi = coarse.record["closure_bisection"]["bracket"]
    assert hi - lo <= 0.02 and lo < located < hi
    # the fine grid's closure step, as short as a bracket: its middle, no solve (not its closed
    # end, which is up to twice the tolerance past the meeting)
    short = fine.record["closure_bisection"]
    assert short["solves"] == 0 and short["bracket"][1] == pytest.approx(first_closed)
    assert short["bracket"][1] - short["bracket"][0] == pytest.approx(0.02)
    assert fine.rows[-1]["closure_tau"] == pytest.approx(first_closed - 0.01)
    # the run goes on from the step's own state: the bisection changes nothing else
    plain = _closure(8, tmp_path / "plain", tolerance=0.0)
    assert plain.rows[-1]["closure_tau"] == pytest.approx(1.4)
    for a, b in zip(coarse.rows, plain.rows):
        for k in a:
            if k not in ("closure_tau", "residual"):
                assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), (k, a[k], b[k])


def test_no_closure_no_bisection(tmp_path):
    res = run(scene(COARSE_2D), tmp_path, MPI.COMM_WORLD)
    assert res.ok and "closure_bisection" not in res.record
    assert all(math.isnan(r["closure_tau"]) for r in res.rows)


@pytest.mark.slow
def test_a_resumed_run_keeps_the_located_closure(tmp_path):
    first = run(scene(CLOSES, "load.steps=8", "load.tau_end=1.4"), tmp_path, MPI.COMM_WORLD)
    located = first.rows[-1]["closure_tau"]
    assert first.ok and 1.2 < located < 1.4
    more = resume(tmp_path, ["load.tau_end=1.6", "load.steps=8"])
    assert more.ok and more.rows[-1]["closure_tau"] == located and more.record["closure_bisection"]["closure_tau"] == located


def test_a_ray_stops_where_the_flanks_close(tmp_path):
    """load.stop_at_closure ends the run (completed) at the closing step, written as its last."""
    res = run(scene(CLOSES, "load.steps=8", "load.stop_at_closure=true"), tmp_path, MPI.COMM_WORLD)
    assert res.ok and res.rows[-1]["tau"] == pytest.approx(1.4) and len(res.rows) == 7
    assert res.record["ended_before_tau_end"].startswith("the flanks closed (closure_tau 1.2")
    assert res.record["tau_reached"] == pytest.approx(1.4)
    assert (tmp_path / "solution.xdmf").read_text().count('Value="1.4') >= 1  # the fields of the last step
    written = json.loads((tmp_path / "run.json").read_text())
    assert "stopped" not in written and "stopped" not in written["closure_bisection"]  # not a status: no status's word
    assert written["closure_bisection"]["ended_early"] is None  # the bracket reached its tolerance

    # the same record as versions before 2026-12-24 wrote it: read back under today's names
    old = json.loads(json.dumps(written))
    old["stopped"] = old.pop("ended_before_tau_end")
    old["closure_bisection"]["stopped"] = old["closure_bisection"].pop("ended_early")
    old_folder = tmp_path / "old"
    if MPI.COMM_WORLD.rank == 0:
        old_folder.mkdir()
        (old_folder / "run.json").write_text(json.dumps(old))
    MPI.COMM_WORLD.barrier()
    record = vf.read_run(old_folder).record
    assert record["ended_before_tau_end"] == written["ended_before_tau_end"] and "stopped" not in record
    assert record["closure_bisection"] == written["closure_bisection"] and record["status"] == "completed"

    # going on past the closure: the run reaches tau_end, and its record no longer says it ended before
    more = resume(tmp_path, ["load.stop_at_closure=false"])
    assert more.ok and more.record["tau_reached"] == pytest.approx(1.6) and "ended_before_tau_end" not in more.record


def _ray(folder, *sets):
    return run(scene(CLOSES, "load.stop_at_closure=true", "load.check_node_det_F=true", *sets), folder, MPI.COMM_WORLD)


@pytest.mark.slow
def test_a_ray_whose_cells_fold_first_ends_at_the_located_fold_whatever_the_step(tmp_path):
    """Here the corners fold (tau about 1.2) before the flanks meet (1.22): with stop_at_closure the
    folding step is bisected like the closing one, so the ending and its tau do not depend on the
    load step; before, the run ended at the step before the fold, a whole step early."""
    coarse, fine = _ray(tmp_path / "coarse", "load.steps=8"), _ray(tmp_path / "fine", "load.steps=40")
    for res in (coarse, fine):
        assert res.stopped and res.reason.startswith("check min_det_F_nodes failed") and "Located between" in res.reason
        assert res.reason.endswith("The run stopped before the flanks closed.")
        assert math.isnan(res.rows[-1]["closure_tau"]) and all(r["min_det_F_nodes"] > 0 for r in res.rows)
        assert any(a["reason"] == "refused" for a in res.record["failed_attempts"])
    located = re.search(r"Located between tau = ([0-9.]+) \(the last step kept\) and ([0-9.]+)\.", coarse.reason)
    lo, hi = float(located[1]), float(located[2])
    assert hi - lo <= 0.02 and coarse.rows[-1]["tau"] == pytest.approx(lo)
    assert abs(coarse.rows[-1]["tau"] - fine.rows[-1]["tau"]) <= 0.02


def test_a_ray_that_closes_inside_its_folding_step_closes(tmp_path):
    """The 2D reference ring at alpha 3.17 (a ray of closure_map_2d): the step to tau 1.2 folds a
    cell, but bisecting it finds the flanks closed at 1.13 with every node's det F > 0."""
    from vfurrow_fenicsx.config import load_scene

    sc = load_scene("configs/cross_section_2d.yaml", [
        "preset=paper", "mesh.size=6", "active.alpha=3.17159", "active.rate_norm=1", "load.tau_end=2.5", "load.steps=25",
        "load.stop_at_closure=true", "output.xdmf=false"])
    res = run(sc, tmp_path, MPI.COMM_WORLD)
    assert res.ok and "the flanks closed" in res.record["ended_before_tau_end"]
    assert res.rows[-1]["closure_tau"] == pytest.approx(1.131, abs=0.011)
    assert [a["tau"] for a in res.record["failed_attempts"] if a["reason"] == "refused"] == [pytest.approx(1.2)]
    assert all(r["min_det_F_nodes"] > 0 for r in res.rows)
