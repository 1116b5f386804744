"""Where a triangulated surface passes through itself (3D): the state test of the crossings checks.

Owns :class:`SurfaceCrossings`: the pairs of an edge and a triangle of one surface (sharing no
node) where the edge passes through the triangle, each with its depth, the least distance the
edge would have to move to clear the triangle: across the triangle's plane (the nearer of its two
ends' distances to it) or off the triangle's side (its distance to the nearest of the triangle's
edges). A node pushed through a facet by d crosses at depth d; two convex ridges pressed through
each other, every node outside the other surface, cross at the distance between the two ridge
edges. The pairs to test are those of triangles whose bounding boxes meet, from dolfinx's
bounding-box tree (``dolfinx.geometry``) of an auxiliary triangle mesh of the surface on
``MPI.COMM_SELF`` (every rank holds the whole surface, as its probe does), moved to each state:
spheres round each edge's and each facet's centre (a k-d tree) met in 177,000 pairs on the default
preset's half body (3,036 triangles, 16 um along the body and 2-8 um round it), the boxes in 23,000
pairs of triangles, and each edge is tested from one of its triangles only: the two checks take
0.046 of that body's run (0.15 with the spheres; bench/crossings.py, bench/README.md section 13a,
sixth addendum). The same boxes, grown by half a reach, give the self-contact's edge-edge
candidates (:meth:`SurfaceCrossings.near_edges`, ``self_contact.edges``).

Why not the section: a 3D body's apical section is a material curve, and where its two flanks
touch obliquely (a tilted furrow) their points at the same reference z are at different deformed
z, so the curve projected on its plane crosses itself where the surfaces do not (the size-10 full
body on its stable branch at tau 1.307: two segments crossing in (x, y) 0.82 um apart in z), and a
crossing away from the observed section is not seen at all. And why a depth: a node-to-facet
penalty keeps each node off the other surface, not each edge, so two convex lips meeting edge
across edge go through each other by about the clearance (0.0115 um there), which is the contact's
resolution, as a node's penetration is (``self_penetration``).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import basix.ufl
import numpy as np
import ufl
from dolfinx import geometry
from dolfinx import mesh as dmesh
from mpi4py import MPI

from .sections import segment_distances


def surface_edges(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The edges (E, 2) of a triangulation, each once, its nodes in increasing order (sorted),
    and each triangle's three edges (F, 3) as rows of them (opposite its corners 2, 0 and 1)."""
    edges = np.sort(np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    base = int(edges.max(initial=0)) + 1
    key, inverse = np.unique(edges[:, 0].astype(np.int64) * base + edges[:, 1], return_inverse=True)
    return np.column_stack([key // base, key % base]), inverse.reshape(3, -1).T


class SurfaceCrossings:
    """The crossing test of one triangulated surface (its triangles as rows of node indices)."""

    def __init__(self, triangles: np.ndarray, nodes: int):
        self.triangles = np.asarray(triangles, dtype=np.int64)
        self.edges, self.triangle_edges = surface_edges(self.triangles)
        # each edge is tested from one of its two triangles, the first: if the edge passes through
        # a triangle, so does that triangle's box meet the other's, and no test is made twice
        first = np.full(len(self.edges), len(self.triangles), dtype=np.int64)
        np.minimum.at(first, self.triangle_edges.ravel(), np.repeat(np.arange(len(self.triangles)), 3))
        self._tests_edge = first[self.triangle_edges] == np.arange(len(self.triangles))[:, None]
        self._mesh = None
        if len(self.triangles):
            element = basix.ufl.element("Lagrange", "triangle", 1, shape=(3,))
            self._mesh = dmesh.create_mesh(MPI.COMM_SELF, self.triangles, ufl.Mesh(element), np.zeros((nodes, 3)))
            self._node = self._mesh.geometry.input_global_indices  # its geometry's rows, as surface nodes
            self._triangle = np.asarray(self._mesh.topology.original_cell_index, dtype=np.int64)

    def _boxes_meet(self, x: np.ndarray, padding: float = 0.0) -> np.ndarray:
        """The pairs (i < j) of triangles whose bounding boxes, each grown by ``padding``, meet at
        positions x."""
        self._mesh.geometry.x[:] = x[self._node]
        tree = geometry.bb_tree(self._mesh, 2, padding=padding)
        pairs = self._triangle[geometry.compute_collisions_trees(tree, tree)]
        return pairs[pairs[:, 0] < pairs[:, 1]]

    def depths(self, x: np.ndarray, part: tuple[int, int] = (0, 1)) -> np.ndarray:
        """The depth (um) of every pair of an edge and a triangle at positions x (N, 3) that share
        no node and where the edge passes through the triangle's inside; with ``part`` (k, m), of
        the k-th of m shares of the pairs of triangles whose boxes meet (each rank its share)."""
        if self._mesh is None:
            return np.zeros(0)
        first, second = self._boxes_meet(x)[part[0]::part[1]].T
        # each triangle's edges that share no node with the other triangle, against it
        same = self.triangles[first][:, :, None] == self.triangles[second][:, None, :]
        e, t = [], []
        for mine, other, corner_there in ((first, second, same.any(axis=2)), (second, first, same.any(axis=1))):
            # side k of a triangle joins its corners k and k + 1 (surface_edges)
            free = ~(corner_there | np.roll(corner_there, -1, axis=1)) & self._tests_edge[mine]
            e.append(self.triangle_edges[mine][free])
            t.append(np.broadcast_to(other[:, None], free.shape)[free])
        return self._through(x, np.concatenate(e), np.concatenate(t))

    def near_edges(self, x: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
        """The pairs of edges (rows of ``edges``) that share no node and may come within ``reach``
        of each other at positions x (their triangles' boxes, grown by reach / 2, meet), each pair
        once: each edge from one of its triangles, the first."""
        if self._mesh is None:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        first, second = self._boxes_meet(x, reach / 2).T
        e = np.broadcast_to(self.triangle_edges[first][:, :, None], (len(first), 3, 3))
        f = np.broadcast_to(self.triangle_edges[second][:, None, :], (len(first), 3, 3))
        tested = self._tests_edge[first][:, :, None] & self._tests_edge[second][:, None, :]
        e, f = e[tested], f[tested]
        ends_e, ends_f = self.edges[e], self.edges[f]
        apart = ((ends_e[:, :1] != ends_f) & (ends_e[:, 1:] != ends_f)).all(axis=1)
        return e[apart], f[apart]

    def _through(self, x: np.ndarray, e: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The depths of the pairs (edge e, triangle t) where the edge passes through the triangle."""
        corners = x[self.triangles]
        normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        normal /= np.linalg.norm(normal, axis=1)[:, None]
        level = np.einsum("ij,ij->i", normal, corners[:, 0])
        a, b, n, at = x[self.edges[e, 0]], x[self.edges[e, 1]], normal[t], level[t]
        side_a = np.einsum("ij,ij->i", a, n) - at
        side_b = np.einsum("ij,ij->i", b, n) - at
        keep = np.flatnonzero(side_a * side_b < 0)  # the edge's ends on the two sides of the plane
        a, b, side_a, side_b = a[keep], b[keep], side_a[keep], side_b[keep]
        A, B, C = (corners[t[keep], k] for k in range(3))
        # where the edge meets the plane, strictly inside the triangle (Moeller-Trumbore)
        d, e1, e2 = b - a, B - A, C - A
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        ok = np.abs(det) > 1e-14 * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * np.linalg.norm(d, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = a - A
            u = np.einsum("ij,ij->i", tv, pv) / det
            qv = np.cross(tv, e1)
            v = np.einsum("ij,ij->i", d, qv) / det
            hit = ok & (u > 0) & (v > 0) & (u + v < 1)
        if not hit.any():
            return np.zeros(0)
        a, b, A, B, C = a[hit], b[hit], A[hit], B[hit], C[hit]
        across = np.minimum(np.abs(side_a[hit]), np.abs(side_b[hit]))
        off = np.min([segment_distances(a, b, P, Q) for P, Q in ((A, B), (B, C), (C, A))], axis=0)
        return np.minimum(across, off)

    def count(self, x: np.ndarray, depth: float, comm=None) -> int:
        """How many pairs of an edge and a triangle cross deeper than ``depth`` (um). With ``comm``
        (every rank holding the whole surface), each rank tests its share and the count is summed:
        the same on every rank."""
        if comm is None or comm.size == 1:
            return int(np.count_nonzero(self.depths(x) > depth))
        return comm.allreduce(int(np.count_nonzero(self.depths(x, (comm.rank, comm.size)) > depth)))
