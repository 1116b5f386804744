"""A run says where its equilibrium stops being stable: the full 3D body's symmetric furrow is a
saddle (an antisymmetric mode its half body's mirror plane excludes) where the half body is stable,
with the same state; on 1 and 2 ranks."""

import json
import math

import pytest
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.results import RunFolder
from vfurrow_fenicsx.runs.columns import NEGATIVE_DIRECTIONS, first_unstable
from vfurrow_fenicsx.runs.runner import resume, run

# the coarse full body of docs/model.md section 9 (alpha 1, exponential wedge), two load steps to tau 1.2
COARSE = ["mesh.size=20", "active.alpha=1", "active.wedge=exponential", "self_contact.surfaces=apical",
          "load.tau_end=1.2", "load.steps=2", "output.xdmf=false"]


@pytest.mark.mpi
@pytest.mark.slow
def test_the_full_body_is_a_saddle_where_its_half_body_is_stable(shared_path):
    tmp_path = shared_path
    full = run(load_scene("configs/alpha4.yaml", [*COARSE, "geometry.symmetry=full"]), tmp_path / "full", MPI.COMM_WORLD)
    half = run(load_scene("configs/alpha4.yaml", [*COARSE, "geometry.symmetry=half"]), tmp_path / "half", MPI.COMM_WORLD)
    assert full.status == half.status == "completed"
    taus = [r["tau"] for r in full.rows]
    assert [r["tau"] for r in half.rows] == taus
    # the same (mirror-symmetric) state in both: the full body's extra negative direction is antisymmetric
    assert abs(full.rows[-1]["h"] - half.rows[-1]["h"]) <= 1e-8 * half.rows[-1]["h"]
    assert [r[NEGATIVE_DIRECTIONS] for r in half.rows] == [0.0] * len(taus)
    assert [r[NEGATIVE_DIRECTIONS] for r in full.rows] == [0.0] * (len(taus) - 1) + [1.0]
    assert first_unstable(taus, [r[NEGATIVE_DIRECTIONS] for r in full.rows]) == (1.2, 1)
    record = json.loads((tmp_path / "full" / "run.json").read_text())
    assert record["unstable_from"] == {"tau": 1.2, NEGATIVE_DIRECTIONS: 1}
    assert "unstable_from" not in json.loads((tmp_path / "half" / "run.json").read_text())
    # read back without the solver
    assert RunFolder(tmp_path / "full").unstable_tau == 1.2 and math.isnan(RunFolder(tmp_path / "half").unstable_tau)
    assert "unstable: 1 direction(s) of negative energy curvature" in (tmp_path / "full" / "run.log").read_text()


def test_the_rule_of_the_first_unstable_step():
    assert first_unstable([0.5, 1.0, 1.5], [0.0, 2.0, 1.0]) == (1.0, 2)
    nan_tau, none = first_unstable([0.5, 1.0], [0.0, math.nan])  # not known is not unstable
    assert math.isnan(nan_tau) and none == 0


def test_a_run_that_stops_after_a_saddle_says_so():
    from vfurrow_fenicsx.runs.runner import _stability_said

    assert _stability_said([{"tau": 0.5, NEGATIVE_DIRECTIONS: 0.0}]) == ""
    assert _stability_said([{"tau": 0.5, NEGATIVE_DIRECTIONS: math.nan}]) == ""
    said = _stability_said([{"tau": 1.25, NEGATIVE_DIRECTIONS: 2.0}])
    assert said == (" The last converged state (tau 1.25) was unstable: 2 direction(s) of negative energy "
                    "curvature (negative_directions).")


@pytest.mark.mpi
@pytest.mark.slow
def test_the_stable_branch_leaves_the_saddle_for_the_tilted_furrow(shared_path):
    """load.branch: stable pushes the saddle along its unstable mode (30 um: the push that reaches it on
    this mesh, bench/README.md 13a, fifth addendum) to a stable equilibrium: the furrow tilted to one
    side, shallower at the ventral midline than the symmetric saddle's at the same tau."""
    tilted = [*COARSE, "geometry.symmetry=full", "load.tau_end=1.1"]
    found = run(load_scene("configs/alpha4.yaml", tilted), shared_path / "found", MPI.COMM_WORLD)
    stable = run(load_scene("configs/alpha4.yaml", [*tilted, "load.branch=stable", "load.branch_pushes=[30]"]),
                 shared_path / "stable", MPI.COMM_WORLD)
    assert found.status == stable.status == "completed"
    assert found.rows[-1]["tau"] == stable.rows[-1]["tau"] == 1.1
    assert found.rows[-1][NEGATIVE_DIRECTIONS] == 1.0 and stable.rows[-1][NEGATIVE_DIRECTIONS] == 0.0
    assert stable.rows[-1]["h"] < 0.95 * found.rows[-1]["h"]  # 59.7 against 64.7 um
    assert all(r[NEGATIVE_DIRECTIONS] == 0.0 for r in stable.rows)
    assert "left the saddle: pushed" in (shared_path / "stable" / "run.log").read_text()
    switches = json.loads((shared_path / "stable" / "run.json").read_text())["branch_switches"]
    assert len(switches) == 1 and switches[0]["tau"] == 1.1 and abs(switches[0]["push"]) == 30.0
    assert switches[0]["curvature"] < 0 and switches[0]["negative_directions"] == [1, 0]
    assert "branch_switches" not in json.loads((shared_path / "found" / "run.json").read_text())
    # a resumed run keeps the switches made before its checkpoint and goes on from the tilted furrow
    longer = resume(shared_path / "stable", ["load.tau_end=1.2"], MPI.COMM_WORLD)
    assert longer.ok and longer.rows[-1]["tau"] == pytest.approx(1.2) and longer.rows[-1][NEGATIVE_DIRECTIONS] == 0.0
    assert json.loads((shared_path / "stable" / "run.json").read_text())["branch_switches"] == switches
