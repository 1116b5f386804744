"""A mesoderm off the ventral midline (geometry.mesoderm_center, 2D): the scene runs on the full
ring, its mesh, regions and profiles are turned with the mesoderm, its pin holds no more than the
rigid motions, and on a body of revolution it is the centred scene turned: the same h, g and
closure tau, closed by self-contact without a crossing (checked from the written fields)."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import written_crossings
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model.geometry import rigid_pins, ring_pin_angles
from vfurrow_fenicsx.results import read_run
from vfurrow_fenicsx.runs.runner import run

RING = ["preset=paper", "mesh.size=6", "active.alpha=2"]


def _scene(centre, *extra):
    return load_scene("configs/cross_section_2d.yaml", [*RING, f"geometry.mesoderm_center={centre}", *extra])


def test_an_off_midline_mesoderm_runs_on_the_full_ring_and_is_refused_elsewhere():
    sc = _scene(20)
    assert sc.geometry.symmetry == "full" and "mesoderm_center = 20" in sc.body_reason
    assert _scene(0).geometry.symmetry == "half"
    with pytest.raises(ConfigError, match="mesoderm_center: a mesoderm 20 deg off the ventral midline is not "
                                          "mirror-symmetric about it: use geometry.symmetry full or auto, not half"):
        _scene(20, "geometry.symmetry=half")
    with pytest.raises(ConfigError, match="mesoderm_center: a mesoderm off the ventral midline is built for the 2D"):
        load_scene("configs/alpha4.yaml", ["geometry.mesoderm_center=20"])


@pytest.mark.parametrize("centre, axis", [(20, (-90, 90)), (-70, (180, 0)), (120, (0, 180)), (180, (-90, 90))])
def test_the_pin_points_are_the_ends_of_the_axis_furthest_from_the_mesoderm(centre, axis):
    geo = _scene(centre).geometry
    assert np.degrees(ring_pin_angles(geo)) == pytest.approx(axis)
    R = geo.diameter / 2
    (first, held), (second, tangent) = rigid_pins(geo, None)  # no membrane: two points
    assert held == (0, 1) and np.hypot(*second[:2]) == pytest.approx(R)
    # the held component of the second point is its tangent: the rotation alone
    assert tangent == ((0,) if abs(second[1]) == R else (1,))
    assert rigid_pins(geo, "bspline") == [(first, (0,) if abs(first[1]) == R else (1,))]


@pytest.mark.parametrize("centre", [35, -70])
def test_without_the_membrane_an_off_midline_ring_is_the_centred_one_moved(tmp_path, centre):
    """Its pin holds only the rigid motions however far the ring moves (an x held at a point off
    the axes once carried 286 pN/um and moved h by 1.6 %)."""
    rows = {}
    for c in (0, centre):
        res = run(_scene(c, "geometry.symmetry=full", "vitelline.enabled=false", "load.tau_end=1.71",
                         "load.steps=9"), tmp_path / f"c{c}", MPI.COMM_SELF)
        assert res.ok, res.reason
        rows[c] = res.rows[-1]
    assert abs(rows[centre]["pin_reaction"]) < 1e-6
    for key in ("h", "g"):  # the node lines moved onto the pin points change the mesh a little
        assert rows[centre][key] == pytest.approx(rows[0][key], rel=2e-3)


@pytest.mark.mpi
@pytest.mark.slow
def test_an_off_midline_furrow_closes_by_self_contact_at_the_centred_rings_tau(shared_path):
    # the contact's onset on a mesh that is not mirror-symmetric about the furrow needs the softer
    # penalty (docs/model.md section 9: at 1e4 Newton fails at the first contact)
    keys = ["geometry.symmetry=full", "self_contact.penalty=1e2", "load.tau_end=1.68", "load.steps=9"]
    world = MPI.COMM_WORLD
    results = {}
    for c in (0, 20):
        folder = shared_path / f"c{c}"
        res = run(_scene(c, *keys), folder, world)
        assert res.ok, res.reason
        results[c] = (res.rows[-1], folder)
    centred, turned = results[0][0], results[20][0]
    assert turned["furrow_closed"] == 1.0 and turned["self_contact_pairs"] > 0
    assert abs(turned["closure_tau"] - centred["closure_tau"]) <= 2 * _scene(0).load.closure_tolerance
    assert turned["h"] == pytest.approx(centred["h"], rel=1e-3) and turned["g"] == pytest.approx(centred["g"], rel=1e-2)
    assert abs(turned["pin_reaction"]) < 1e-6 and turned["apical_crossings"] == 0
    if world.rank == 0:
        written = read_run(results[20][1])
        first = written.section("apical", 0)
        centre_line = first.X[np.flatnonzero(first.circ == 0)[0]]
        assert np.degrees(np.arctan2(centre_line[0], -centre_line[1])) == pytest.approx(20.0)  # the mesh is turned
        assert set(written_crossings(results[20][1], "apical", False)) == {0}
