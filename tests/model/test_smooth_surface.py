"""The smooth contact surface of a 3D self-contact (model/smooth_surface.py): the curved patches
pass through the corners tangent to the nodal normals and meet along the edges; a node's gap to
a patch has its exact gradient and Hessian (finite differences over the whole stencil: the node,
the facet's corners and the corners' neighbours), and over a pyramid's apex its Hessian is the
patches' curvature, not the 1 / g of the faceted surface's vertex."""

import numpy as np
import pytest

from vfurrow_fenicsx.model.self_contact import find_pairs, pair_terms
from vfurrow_fenicsx.model.smooth_surface import closest_points, nodal_normals, node_triangles, patch_terms


def _dome(n=5, seed=0):
    """A curved, slightly rough grid of n x n nodes (2 um square, saddle-like), its triangles
    facing +z (sign 1), and a free node appended (index n * n) with no facet of its own."""
    xx, yy = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    x = np.stack([xx.ravel(), yy.ravel(), 0.4 * xx.ravel() ** 2 + 0.2 * yy.ravel() ** 2 - 0.3 * xx.ravel() * yy.ravel()], 1)
    x += 0.03 * np.random.default_rng(seed).standard_normal(x.shape)
    idx = np.arange(n * n).reshape(n, n)
    facets = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = idx[i, j], idx[i, j + 1], idx[i + 1, j + 1], idx[i + 1, j]
            facets += [(a, b, c), (a, c, d)]
    return np.vstack([x, np.zeros(3)]), np.array(facets)


@pytest.mark.parametrize("where", ["inside", "near an edge", "near a vertex"])
def test_the_patch_gap_terms_are_the_derivatives_of_the_gap_over_its_whole_stencil(where):
    x, facets = _dome()
    around = node_triangles(facets, len(x))
    tri = facets[[12]]
    w = {"inside": [0.3, 0.3, 0.4], "near an edge": [0.49, 0.49, 0.02], "near a vertex": [0.97, 0.02, 0.01]}[where]
    s = len(x) - 1
    x[s] = np.array(w) @ x[tri[0]] + [0.005, -0.002, 0.03]
    slave = np.array([s])

    def terms(z):
        return patch_terms(z.reshape(-1, 3), slave, tri, facets, around, 1.0)

    st, g, u, G, H = terms(x.ravel())
    assert st[0, 0] == s and list(st[0, 1:4]) == list(tri[0]) and len(set(st[0])) == st.shape[1] > 4
    assert u.sum() == pytest.approx(1) and np.abs(u - w).max() < 0.1  # near the flat foot
    dofs = (3 * st[0][:, None] + np.arange(3)).ravel()
    h = 1e-6
    dG, dH = np.zeros_like(G[0]), np.zeros_like(H[0])
    for k, dof in enumerate(dofs):
        e = np.zeros(x.size)
        e[dof] = h
        plus, minus = terms(x.ravel() + e), terms(x.ravel() - e)
        dG[k] = (plus[1][0] - minus[1][0]) / (2 * h)
        dH[k] = (plus[3][0] - minus[3][0]) / (2 * h)
    assert np.abs(G[0] - dG).max() < 1e-8 and np.abs(H[0] - dH).max() < 1e-6 * np.abs(H[0]).max()
    assert np.array_equal(H[0], H[0].T)
    # a rigid translation moves no gap; the stencil's ring nodes (the nodal normals) have terms too
    assert np.abs(G[0].reshape(-1, 3).sum(axis=0)).max() < 1e-12
    assert np.abs(G[0][12:]).max() > 1e-3


def test_the_patches_pass_through_the_corners_on_their_nodal_normals_and_meet_along_the_edges():
    x, facets = _dome()
    x = x[:-1]
    normals = nodal_normals(x, facets, 1.0)
    # two triangles sharing the edge (a, c) of a grid square: the node 0.01 um above the edge's
    # point at a third along it has the same closest point and gap on both patches (position-continuous)
    t1, t2 = facets[12], facets[13]
    a, c = t1[0], t1[2]
    point = x[a] + (x[c] - x[a]) / 3
    gaps = [closest_points((point + 1e-6 * normals[a])[None], x[t][None], normals[t][None], 1.0) for t in (t1, t2)]
    assert gaps[0][0][0] == pytest.approx(gaps[1][0][0], abs=1e-3)
    # over a corner, along its nodal normal: the gap is the height above it (the patch is
    # tangent to the node's plane there), whichever patch of the corner's
    for t in np.flatnonzero((facets == a).any(axis=1)):
        g, u, found = closest_points((x[a] + 0.01 * normals[a])[None], x[facets[t]][None],
                                     normals[facets[t]][None], 1.0)
        assert found[0] and g[0] == pytest.approx(0.01, abs=1e-12) and u[0, list(facets[t]).index(a)] == pytest.approx(1)


def test_over_a_pyramids_apex_the_smooth_gap_has_the_patches_curvature_not_one_over_g():
    """The faceted surface's gap round a convex vertex is the distance to the point, whose Hessian
    is (I - e e^T) / g (100 per um at 0.01 um: the size-10 full body's lips stalled there); on the
    patches it is the surface's curvature, about 1 / um, continuous from patch to patch round
    the apex (tangent-continuous at the node), with the same pairs found as on the facets."""
    x = np.array([[1, 1, 0.3], [0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0],
                  [1, 1, 1.0], [3, 1, 1.5], [1, 3, 1.5]], dtype=float)
    facets = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 7, 6]])
    around = node_triangles(facets, len(x))
    hessians = []
    for dx in (-1e-3, 1e-3):  # either side of the apex's edge towards (2, 0, 0)
        x[5] = [1 + dx, 1 - 1e-3, 0.31]
        faceted = pair_terms(x[5], x[facets[0]], 1.0)
        assert np.abs(faceted[3][:3, :3]).max() > 30  # the ball round the apex
        found = find_pairs(x, facets, 1.0, 0.5, 0.1, nodal_normals(x, facets, 1.0))
        p = np.flatnonzero(found.slave == 5)
        assert len(p) == 1 and found.gap[p[0]] == pytest.approx(0.01, abs=1e-4)
        _, g, _, G, H = patch_terms(x, found.slave[p], found.facet[p], facets, around, 1.0)
        assert np.abs(H[0][:3, :3]).max() < 3
        hessians.append((G[0][:3], H[0][:3, :3]))
    (G0, H0), (G1, H1) = hessians
    assert np.abs(G1 - G0).max() < 0.01 and np.abs(H1 - H0).max() < 1

