"""A triangulated surface through itself (model.crossings): the 3D crossings checks' state test."""

import numpy as np
import pytest

from vfurrow_fenicsx.model.crossings import SurfaceCrossings, surface_edges


def crossing_depths(x, t):
    return SurfaceCrossings(t, len(x)).depths(x)


def surface_crossings(x, t, depth, comm=None):
    return SurfaceCrossings(t, len(x)).count(x, depth, comm)


def _sheet(n: int, z: float, offset: int = 0):
    """A flat n x n grid of unit squares at height z, each split into two triangles."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    x = np.column_stack([i.ravel(), j.ravel(), np.full(i.size, z)]).astype(float)
    k = lambda a, b: offset + a * (n + 1) + b  # noqa: E731
    tris = []
    for a in range(n):
        for b in range(n):
            tris += [(k(a, b), k(a + 1, b), k(a + 1, b + 1)), (k(a, b), k(a + 1, b + 1), k(a, b + 1))]
    return x, np.array(tris)


def _two_sheets(gap: float):
    """Two sheets, the upper one ``gap`` up and shifted so that its nodes are over the centroids
    of the lower one's triangles (2/3, 1/3 across a square)."""
    x1, t1 = _sheet(4, 0.0)
    x2, t2 = _sheet(4, gap, offset=len(x1))
    x2[:, :2] += [2 / 3 - 1, 1 / 3 - 1]
    return np.vstack([x1, x2]), np.vstack([t1, t2])


def test_the_edges_of_a_triangulation_are_each_once():
    x, t = _sheet(2, 0.0)
    edges, of_triangle = surface_edges(t)
    # 3 x 2 rows and columns of unit edges on a 2 x 2 grid, 12, and a diagonal in each square, 4
    assert len(edges) == 16 and len(np.unique(edges, axis=0)) == 16
    for k, row in enumerate(t):  # each triangle's three edges: its sides
        sides = {tuple(sorted(p)) for p in ((row[0], row[1]), (row[1], row[2]), (row[2], row[0]))}
        assert {tuple(edges[i]) for i in of_triangle[k]} == sides


def test_a_surface_clear_of_itself_has_no_crossing_however_close():
    x, t = _two_sheets(1e-4)
    assert len(crossing_depths(x, t)) == 0
    assert surface_crossings(x, t, 0.0) == 0


@pytest.mark.parametrize("depth", [0.05, 0.1])
def test_a_node_through_the_surface_crosses_at_its_depth(depth):
    """A node of the upper sheet (1 um up), over a lower triangle's centroid (its inradius 0.29),
    pushed down through it by ``depth``: each of its six edges (to neighbours still 1 um up)
    passes through the lower sheet near the node and would clear it by moving its end back by
    ``depth``."""
    x, t = _two_sheets(1.0)
    node = 25 + 3 * 5 + 3  # at (2 + 2/3, 2 + 1/3)
    x[node, 2] = -depth
    found = crossing_depths(x, t)
    assert len(found) >= 6  # its six edges, each through one or two triangles below
    assert found.max() == pytest.approx(depth, rel=1e-12)
    assert surface_crossings(x, t, 0.5 * depth) == len(found)
    assert surface_crossings(x, t, 2.0 * depth) == 0


@pytest.mark.parametrize("overlap", [0.0115, 0.2])
def test_two_ridges_pressed_through_each_other_cross_at_their_edges_distance(overlap):
    """Two roofs, their ridges crossing at right angles, pressed into each other by ``overlap``:
    every node is outside the other roof (a node-to-facet contact sees nothing), yet each ridge
    passes through the other's two faces, at the distance between the ridge edges."""
    slope = 0.5
    lower = np.array([[-1, 0, 0.0], [1, 0, 0.0], [0, -1, -slope], [0, 1, -slope]])  # ridge along x, up to z = 0
    upper = np.array([[0, -1, -overlap], [0, 1, -overlap], [-1, 0, slope - overlap], [1, 0, slope - overlap]])
    x = np.vstack([lower, upper])
    t = np.array([[0, 1, 2], [1, 0, 3], [4, 5, 6], [5, 4, 7]])
    found = crossing_depths(x, t)
    assert len(found) == 4  # each ridge through the other roof's two faces
    np.testing.assert_allclose(found, overlap, rtol=1e-12)
    assert surface_crossings(x, t, 0.1) == (4 if overlap > 0.1 else 0)


def test_neighbours_sharing_a_node_are_not_a_crossing():
    """A sheet folded sharply back on itself along a line of nodes touches itself only where its
    triangles share nodes: no crossing."""
    x, t = _sheet(4, 0.0)
    fold = x[:, 0] > 2
    x[fold, 2] = 1e-3 * (x[fold, 0] - 2)
    x[fold, 0] = 2 - (x[fold, 0] - 2)
    assert len(crossing_depths(x, t)) == 0


@pytest.mark.mpi
def test_the_ranks_share_the_edges_and_count_alike():
    from mpi4py import MPI

    x, t = _two_sheets(1.0)
    x[25 + 3 * 5 + 3, 2] = -0.05
    serial = surface_crossings(x, t, 0.01)
    assert serial >= 6 and surface_crossings(x, t, 0.01, MPI.COMM_WORLD) == serial


@pytest.mark.mpi
def test_a_3d_body_crossing_itself_away_from_the_observed_section_is_counted():
    """The coarse full 3D body: its probe's triangles are its apical surface (their area the
    surface's, each turned out of the tissue), none crosses at rest, and a node pushed through the
    body's other flank, at the far end of the trunk from the observed section, is counted there
    (the section drawn in its plane, the rule until 2026-12-25, did not see it: still 0)."""
    from mpi4py import MPI

    from conftest import COARSE_3D, scene
    from vfurrow_fenicsx.model.sections import closed_order, segment_crossings
    from vfurrow_fenicsx.model.simulation import Simulation
    from vfurrow_fenicsx.runs.observables import OBSERVABLES, ObservedStep

    sim = Simulation(scene(COARSE_3D, "geometry.symmetry=full", "vitelline.enabled=false"), MPI.COMM_WORLD)
    probe = sim.apical
    X, tri = probe.X, probe.triangles
    corners = X[tri]
    normal = 0.5 * np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = sim.comm.allreduce(float(sim.surface_weights("apical", probe.nodes).sum()))
    assert np.linalg.norm(normal, axis=1).sum() == pytest.approx(area, rel=0.02)  # faceted against curved
    outward = np.einsum("ij,ij->i", normal, corners.mean(axis=1) * [1, 1, 0])
    assert (outward > 0).mean() > 0.95  # out of the tissue (the pole caps' facets face along the axis)
    step = ObservedStep(sim, 0.0, None)
    assert OBSERVABLES["apical_crossings"](step) == 0
    geo = sim.scene.geometry
    z_section = sim.scene.output.cross_section_z - geo.length / 2
    trunk = np.abs(X[:, 2]) < 0.4 * geo.length
    far = trunk & (np.abs(X[:, 2] - z_section) > 0.25 * geo.length) & (X[:, 0] > 0.9 * np.abs(X[:, :2]).max())
    node = int(np.flatnonzero(far)[0])
    move = np.zeros_like(X)
    move[node, 0] = -2 * X[node, 0] - 5.0  # through the far flank, 5 um beyond it
    values = sim.u.x.array.reshape(-1, 3)
    owned = probe.displacement()  # the gathered zeros, to find the node's local row
    assert not owned.any()
    mine = np.flatnonzero(np.all(np.isclose(sim.V.tabulate_dof_coordinates()[: len(values)], X[node]), axis=1))
    values[mine] += move[node]
    sim.u.x.scatter_forward()
    assert OBSERVABLES["apical_crossings"](ObservedStep(sim, 0.0, None)) > 0
    section = closed_order(probe.section(sim.scene.output.cross_section_z, geo.length / 2, 3), False).x[:, :2]
    assert segment_crossings(section, np.roll(section, -1, axis=0)) == 0
    sim.destroy()
