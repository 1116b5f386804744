"""The closure point located by bisection inside the load step where the flanks first meet."""

from __future__ import annotations

import math

import pytest
from mpi4py import MPI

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
    coarse, fine = _closure(8, tmp_path / "coarse"), _closure(80, tmp_path / "fine")
    grid = _closure(80, tmp_path / "grid", tolerance=0.0)  # the fine grid's own first closed step
    located = coarse.rows[-1]["closure_tau"]
    assert abs(located - fine.rows[-1]["closure_tau"]) <= 0.01
    first_closed = grid.rows[-1]["closure_tau"]
    assert first_closed - 0.02 - 0.01 <= located <= first_closed + 0.01  # the fine grid brackets it within 0.02
    lo, hi = coarse.record["closure_bisection"]["bracket"]
    assert hi - lo <= 0.02 and lo < located < hi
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
    assert "the flanks closed" in res.record["stopped"] and res.record["tau_reached"] == pytest.approx(1.4)
    assert (tmp_path / "solution.xdmf").read_text().count('Value="1.4') >= 1  # the fields of the last step
