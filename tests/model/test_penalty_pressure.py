"""The penalty contact is a pressure: each apical node's spring is the penalty's stiffness per
area times the reference area the node carries, so mirrored bodies give their full body's
answer (the invariant full = half = quarter, for the penalty and the null-space membranes)."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

# a furrow to measure, the exact yolk, the membrane on, before the flanks meet
RING = [*COARSE_2D, "active.alpha=4", "yolk.enabled=true", "yolk.method=lagrange", "vitelline.enabled=true",
        "load.tau_end=1.0", "load.steps=4"]
BODY = [*COARSE_3D, "active.alpha=4", "yolk.enabled=true", "yolk.method=lagrange", "vitelline.enabled=true",
        "load.tau_end=1.0", "load.steps=4"]
COMPARED = ("h", "g", "h_over_g", "yolk_pressure", "min_det_F", "max_penetration")


def test_a_nodes_spring_is_the_pressure_on_the_area_it_carries():
    sim = Simulation(scene(RING, "vitelline.method=penalty", "vitelline.penalty=2e4"), MPI.COMM_SELF)
    contact = sim.contact
    X = sim.V.tabulate_dof_coordinates()[contact.nodes][:, :2]
    area = contact.stiffness * sim.scene.geometry.thickness / 2e4
    # Q1 facets are straight: the areas add up to the length of the apical polyline
    order = np.argsort(np.arctan2(X[:, 0], -X[:, 1]))
    polyline = np.sum(np.linalg.norm(np.diff(X[order], axis=0), axis=1))
    assert area.sum() == pytest.approx(polyline, rel=1e-12)
    # a node on the mirror plane carries half a facet, its neighbour two halves
    ventral = order[0]
    assert abs(X[ventral, 0]) < 1e-9
    assert area[ventral] == pytest.approx(0.5 * np.linalg.norm(X[order[1]] - X[ventral]), rel=1e-12)
    assert area[order[1]] == pytest.approx(0.5 * (np.linalg.norm(X[order[1]] - X[ventral])
                                                  + np.linalg.norm(X[order[2]] - X[order[1]])), rel=1e-12)
    assert contact.largest_spring() == pytest.approx(contact.stiffness.max())
    sim.destroy()


def _last_rows(shared_path, base, symmetries, method):
    world = MPI.COMM_WORLD
    rows = {}
    for sym in symmetries:
        folder = shared_path / f"{method}_{sym}"
        res = run(scene(base, f"geometry.symmetry={sym}", f"vitelline.method={method}"), folder, world)
        assert res.ok, res.reason
        rows[sym] = res.rows[-1]
    return rows


@pytest.mark.mpi
@pytest.mark.parametrize("method", ["penalty", "nullspace"])
def test_the_half_ring_gives_the_full_rings_answer(shared_path, method):
    rows = _last_rows(shared_path, RING, ("half", "full"), method)
    assert rows["half"]["h"] > 10 and rows["half"]["contact_held"] > 0  # a furrow, and a membrane that holds it
    for key in COMPARED:
        assert rows["full"][key] == pytest.approx(rows["half"][key], rel=1e-9, abs=1e-9), key


@pytest.mark.slow
@pytest.mark.parametrize("method", ["penalty", "nullspace"])
def test_quarter_and_half_bodies_give_the_full_bodys_answer(shared_path, method):
    rows = _last_rows(shared_path, BODY, ("quarter", "half", "full"), method)
    assert rows["full"]["h"] > 5
    for sym in ("quarter", "half"):
        for key in COMPARED:
            assert rows[sym][key] == pytest.approx(rows["full"][key], rel=1e-8, abs=1e-9), (sym, key)
