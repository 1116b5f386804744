"""A mesoderm off the ventral midline (geometry.mesoderm_center): the scene runs on the full ring or
body, its mesh, regions and profiles are turned with the mesoderm, its pin holds no more than the
rigid motions, and on a body of revolution it is the centred scene turned: the same h, g and (2D)
closure tau, closed by self-contact without a crossing (checked from the written fields); a 3D
body, its rotation held opposite the furrow, gives the centred body's answer at every centre."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import written_crossings
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model.geometry import (
    MESODERM,
    furrow_angle,
    rigid_pins,
    rotation_hold_point,
    turned,
    ventral_angle,
)
from vfurrow_fenicsx.model.meshing import build_arrays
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
    body = load_scene("configs/alpha4.yaml", ["geometry.mesoderm_center=20"])
    assert body.geometry.symmetry == "full" and "auto: the full body (geometry.mesoderm_center = 20" in body.body_reason
    with pytest.raises(ConfigError, match="not mirror-symmetric about it: use geometry.symmetry full or auto, not "
                                          "quarter"):
        load_scene("configs/alpha4.yaml", ["geometry.mesoderm_center=20", "geometry.symmetry=quarter"])


@pytest.mark.parametrize("centre", [20, -70, 120, 180])
def test_a_ring_is_held_where_its_tissue_does_not_slide(centre):
    """Without the membrane the point opposite the furrow in x and y and the furrow's centre along
    its tangent; with it the point opposite the furrow along its tangent; the faceted polygon
    needs no hold. Both points are nodes of the ring, which is the centred one turned."""
    sc = _scene(centre, "geometry.symmetry=full")
    geo, R = sc.geometry, sc.geometry.diameter / 2
    c = np.radians(centre)
    opposite = (R * np.sin(c + np.pi), -R * np.cos(c + np.pi), 0.0)
    [(pinned, held)] = rigid_pins(geo, None)
    assert pinned == pytest.approx(opposite) and held == (0, 1)
    point, tangent = rotation_hold_point(geo, None)
    assert point == pytest.approx((R * np.sin(c), -R * np.cos(c), 0.0))
    assert tangent == pytest.approx((np.cos(c), np.sin(c), 0.0)) and np.dot(point, tangent) == pytest.approx(0.0, abs=1e-12)
    assert rigid_pins(geo, "bspline") == [] and rotation_hold_point(geo, "bspline")[0] == pytest.approx(opposite)
    assert rotation_hold_point(geo, "faceted") is None and rigid_pins(geo, "faceted") == []
    arrays = build_arrays(geo, sc.mesh, sc.varying_fields)
    centred = build_arrays(_scene(0, "geometry.symmetry=full").geometry, sc.mesh, sc.varying_fields)
    assert turned(arrays.nodes, c) == pytest.approx(centred.nodes, abs=1e-9)
    for p in (opposite, point):
        assert np.min(np.linalg.norm(arrays.nodes - np.array(p), axis=1)) < 1e-9


@pytest.mark.parametrize("centre", [35, -70])
def test_without_the_membrane_an_off_midline_ring_is_the_centred_one_moved(tmp_path, centre):
    """Its pin and its hold carry only the rigid motions however far the ring moves (an x held at
    a point off the axes once carried 286 pN/um and moved h by 1.6 %; node lines moved onto pin
    points at coordinate axes' ends changed h and g by 0.1 %)."""
    rows = {}
    for c in (0, centre):
        res = run(_scene(c, "geometry.symmetry=full", "vitelline.enabled=false", "load.tau_end=1.71",
                         "load.steps=9"), tmp_path / f"c{c}", MPI.COMM_SELF)
        assert res.ok, res.reason
        rows[c] = res.rows[-1]
    assert abs(rows[centre]["pin_reaction"]) < 1e-6
    for key in ("h", "g"):
        assert rows[centre][key] == pytest.approx(rows[0][key], rel=1e-8)


@pytest.mark.mpi
@pytest.mark.slow
def test_an_off_midline_furrow_closes_by_self_contact_at_the_centred_rings_tau(shared_path):
    # at the default penalty: the turned ring is the centred one turned, node for node (when node
    # lines were moved onto pin points, Newton failed at the first contact at 1e4: docs/model.md 9)
    keys = ["geometry.symmetry=full", "load.tau_end=1.68", "load.steps=9"]
    world = MPI.COMM_WORLD
    results = {}
    for c in (0, 20):
        folder = shared_path / f"c{c}"
        res = run(_scene(c, *keys), folder, world)
        assert res.ok, res.reason
        results[c] = (res.rows[-1], folder)
    centred, turned = results[0][0], results[20][0]
    assert turned["furrow_closed"] == 1.0 and turned["self_contact_pairs"] > 0
    assert turned["closure_tau"] == pytest.approx(centred["closure_tau"], abs=1e-9)
    assert turned["h"] == pytest.approx(centred["h"], rel=1e-8) and turned["g"] == pytest.approx(centred["g"], rel=1e-8)
    assert abs(turned["pin_reaction"]) < 1e-6 and turned["apical_crossings"] == 0
    if world.rank == 0:
        written = read_run(results[20][1])
        first = written.section("apical", 0)
        centre_line = first.X[np.flatnonzero(first.circ == 0)[0]]
        assert np.degrees(np.arctan2(centre_line[0], -centre_line[1])) == pytest.approx(20.0)  # the mesh is turned
        assert set(written_crossings(results[20][1], "apical", False)) == {0}


BODY = ["preset=paper", "mesh.size=20", "geometry.symmetry=full"]


def _body(centre, *extra):
    return load_scene("configs/alpha4.yaml", [*BODY, f"geometry.mesoderm_center={centre}", *extra])


@pytest.mark.parametrize("centre", [20, -70, 35])
def test_a_3d_body_is_the_centred_one_turned_and_held_opposite_its_furrow(centre):
    sc = _body(centre)
    arrays = build_arrays(sc.geometry, sc.mesh, sc.varying_fields)
    centred = build_arrays(_body(0).geometry, sc.mesh, sc.varying_fields)
    # every node is the centred body's turned by the centre angle (no node line moved for a pin)
    assert np.array_equal(arrays.structure, centred.structure)
    assert turned(arrays.nodes, np.radians(centre)) == pytest.approx(centred.nodes, abs=1e-9)
    assert np.array_equal(arrays.cell_tags, centred.cell_tags)
    X, structure = arrays.nodes, arrays.structure
    line = X[(structure[:, 0] == 0) & (np.hypot(X[:, 0], X[:, 1]) > 1.0)]  # the trunk's index 0
    assert np.degrees(ventral_angle(line[:, 0], line[:, 1])) == pytest.approx(np.full(len(line), centre))
    corners = X[arrays.cells[:, :8]].mean(axis=1)
    meso = arrays.cell_tags == MESODERM
    assert np.all(np.degrees(np.abs(furrow_angle(sc.geometry, corners[meso, 0], corners[meso, 1])))
                  < sc.geometry.mesoderm_half_angle)
    # the rotation is held opposite the furrow, along the tangent round the axis, at a node
    point, tangent = rotation_hold_point(sc.geometry)
    assert np.degrees(ventral_angle(point[0], point[1])) == pytest.approx(centre - 180 if centre > 0 else centre + 180)
    assert point[2] == 0.0 and np.dot(point, tangent) == pytest.approx(0.0, abs=1e-12)
    assert np.min(np.linalg.norm(X - np.array(point), axis=1)) < 1e-9
    a = sc.geometry.length / 2
    assert rigid_pins(sc.geometry, None) == [((0.0, 0.0, -a), (0, 1, 2)), ((0.0, 0.0, a), (0, 1))]
    assert rigid_pins(sc.geometry, "bspline") == [] and rotation_hold_point(_body(0).geometry) is None


@pytest.mark.parametrize("membrane", [True, False])
def test_a_3d_body_turned_with_its_mesoderm_gives_the_centred_furrow(tmp_path, membrane):
    """The centred full body's state turned: h and g to the solver's tolerance at every centre,
    with and without the membrane, and the hold carries no force. (A pin at a coordinate axis's
    end, where the tissue slides, turned the body by 4-13 deg and cost 0.05 % to 2 % of g where it
    moved node lines onto the pin.)"""
    rows = {}
    centres = (20, -70) if membrane else (35,)
    for c in (0, *centres):
        keys = ["load.tau_end=0.8", "load.steps=2", f"vitelline.enabled={str(membrane).lower()}"]
        res = run(_body(c, *keys), tmp_path / f"c{c}", MPI.COMM_SELF)
        assert res.ok, res.reason
        rows[c] = res.rows[-1]
    for c in centres:
        for key in ("h", "g"):
            assert rows[c][key] == pytest.approx(rows[0][key], rel=1e-8)
        assert abs(rows[c]["pin_reaction"]) < 1e-6 and rows[c]["apical_crossings"] == 0
        assert rows[c]["furrow_closed"] == 0.0


@pytest.mark.slow
def test_a_3d_furrow_off_the_midline_closes_by_self_contact_as_the_centred_body(tmp_path):
    """A mesoderm 20 deg off the midline on the full body (auto): its flanks close by self-contact
    (facets, the coarse body of docs/model.md section 9) at the centred quarter body's closure tau
    on its mirror plane (within the closure tolerance either side: 1.2365, the middle of its short
    closure step, against the quarter's bisected 1.2340; located to 0.001 the centred full body
    meets at 1.2299 and the quarter at 1.2308), with no written crossing."""
    keys = ["mesh.size=20", "active.alpha=1", "active.wedge=exponential", "load.tau_end=1.3", "load.steps=4"]
    rows = {}
    for c in (0, 20):
        sc = load_scene("configs/alpha4.yaml", [*keys, f"geometry.mesoderm_center={c}"])
        assert sc.geometry.symmetry == ("quarter" if c == 0 else "full")
        assert sc.self_contact_surfaces == ([] if c == 0 else ["apical"])  # auto: the full body's flanks
        res = run(sc, tmp_path / f"c{c}", MPI.COMM_SELF)
        assert res.ok, res.reason
        rows[c] = res.rows[-1]
    assert rows[20]["furrow_closed"] == 1.0 and rows[20]["self_contact_pairs"] > 0
    assert abs(rows[20]["closure_tau"] - rows[0]["closure_tau"]) <= 2 * _body(0).load.closure_tolerance
    assert set(written_crossings(tmp_path / "c20", "apical", False)) == {0}


@pytest.mark.mpi
def test_the_3d_rotation_hold_gives_the_centred_furrow_on_any_number_of_ranks(shared_path):
    """The hold's node is owned by one rank, which alone adds its spring (on 2 ranks too)."""
    world = MPI.COMM_WORLD
    rows = {}
    for c in (0, 20):
        res = run(_body(c, "load.tau_end=0.8", "load.steps=2"), shared_path / f"c{c}", world)
        assert res.ok, res.reason
        rows[c] = res.rows[-1]
    for key in ("h", "g"):
        assert rows[20][key] == pytest.approx(rows[0][key], rel=1e-8)
    assert abs(rows[20]["pin_reaction"]) < 1e-6
