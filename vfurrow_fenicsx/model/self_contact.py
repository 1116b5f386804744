"""Self-contact: a surface of the epithelium touching another part of itself (2D).

Owns the contact of the apical or basal surface with itself: the furrow's two apical flanks
meeting in a full ring (a half ring has the mirror plane for that, ``model.contact``), and
the basal surface folding onto itself at a crease (several element layers). One mechanism
serves both: a two-pass node-to-segment penalty, as a pressure, on the polyline through the
surface's nodes (Q2 midside nodes included).

Every node s of the surface is tested against the segments [a, b] of the same surface that
are not its own and that face it (the node's normal, the mean of its segments', and the
segment's are more than 90 deg apart: on a smooth surface neighbours' normals are close, across
a fold or a closing furrow they are opposed, up to the tip of the V). With
t = (b - a) / L, the outward normal n (out of the tissue, fixed by the surface's orientation),
xi = (x_s - a) . t / L and the gap g = (x_s - a) . n, the node presses on the segment where
-0.05 <= xi <= 1.05 and -depth < g < c (``self_contact.depth``: deeper is another part of the
body, not a contact; c = ``self_contact.clearance``, 0.01 um). Of those segments a node takes
the one of largest gap. Its energy is k_s (g - c)^2 / 2 with k_s = ``self_contact.penalty`` A_s / T, A_s the reference
surface length the node carries (its lumped surface weight) and T the thickness, so the
penalty is the same pressure law as the membrane's (``model.contact.PenaltyContact``):
contact pressure = penalty E |g| / T. With G = dg/d(x_s, a, b) = (n, -(1 - xi) n, -xi n),
T_v = (t, -(1 - xi) t, -xi t) and N_0 = (0, -n, n), the exact derivatives are

    R += k_s (g - c) G,   K += k_s (G G^T + (g - c) H_g),
    H_g = -(T_v N_0^T + N_0 T_v^T + (g / L) N_0 N_0^T) / L,

the gradient and Hessian of the energy (``pair_terms`` gives g, G and H_g; tested against
finite differences). The clearance is why a surface in contact does not cross itself: a penalty
lets a node in by p T / (penalty E) (about 1e-3 um), so without it two flanks pressed together
would overlap by that much; with it they stop c - p T / (penalty E) apart, and a crossing of
the surface (``apical_crossings``, ``basal_crossings``) means the penalty was overcome.
Both flanks are slaves in turn, so the forces are symmetric and the matrix a Hessian (the
LDL^T factorisation stays valid). The pairs follow the current positions at every residual,
as the membrane penalty's set does. Dirichlet components take no force.

Every rank holds the whole surface (it is a curve: a few thousand nodes), finds the same
pairs and adds the rows it owns: the result does not depend on the rank count. The pairs
couple nodes that the mesh does not, so the matrix gains entries (``add_jacobian`` allows
them; the factorisation is then set up again).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from petsc4py import PETSc
from scipy.spatial import cKDTree

#: a node is tested against a segment only where their normals are further apart than 90 deg:
#: n_node . n_segment below this
FACING = 0.0
#: how far past its ends (in units of its length) a segment still catches a node, so that a node
#: pressing on a vertex between two segments is caught by one of them
XI_MARGIN = 0.05
#: the default depth is at most this many reference segments of the surface: the search's
#: candidates grow with the depth (a full ring's single layer would otherwise search 16 um round
#: every node, 6 ms a call), and a node a Newton step takes deeper than that through its surface
#: is left to the crossing checks, which stop the run
DEPTH_SEGMENTS = 4


def pair_terms(xs: np.ndarray, xa: np.ndarray, xb: np.ndarray, sign: float):
    """g, xi, the gradient G (6,) and the Hessian H (6, 6) of g for node xs against segment
    [xa, xb] whose outward normal is ``sign`` times the right-hand normal of b - a (2D). Given
    (P, 2) arrays, the P pairs at once: g, xi (P,), G (P, 6), H (P, 6, 6)."""
    one = np.ndim(xs) == 1
    xs, xa, xb = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (xs, xa, xb))
    e = xb - xa
    L = np.hypot(e[:, 0], e[:, 1])
    t = e / L[:, None]
    n = sign * np.stack([t[:, 1], -t[:, 0]], axis=1)
    r = xs - xa
    xi = np.einsum("ij,ij->i", r, t) / L
    g = np.einsum("ij,ij->i", r, n)
    w = np.stack([np.ones_like(xi), -(1 - xi), -xi], axis=1)  # the three nodes' weights
    G = (w[:, :, None] * n[:, None, :]).reshape(-1, 6)
    Tv = (w[:, :, None] * t[:, None, :]).reshape(-1, 6)
    N0 = np.concatenate([np.zeros_like(n), -n, n], axis=1)
    H = -(Tv[:, :, None] * N0[:, None, :] + N0[:, :, None] * Tv[:, None, :]
          + (g / L)[:, None, None] * N0[:, :, None] * N0[:, None, :]) / L[:, None, None]
    if one:
        return float(g[0]), float(xi[0]), G[0], H[0]
    return g, xi, G, H


@dataclass
class SurfacePairs:
    """The active pairs of one surface at a state: slave node, segment's nodes, gap, xi (positions in the surface's order)."""

    slave: np.ndarray
    a: np.ndarray
    b: np.ndarray
    gap: np.ndarray
    xi: np.ndarray


def find_pairs(x: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray, sign: float, depth: float,
               clearance: float) -> SurfacePairs:
    """The active pairs of the polyline through ``x`` (N, 2) with segments [seg_a, seg_b]: every
    node against the facing segments that are not its own, within ``depth`` behind and
    ``clearance`` in front, the one of largest gap per node (numpy and scipy only; the search is
    one k-d tree query of the segments' midpoints against the nodes, so it grows as N log N)."""
    a, b = x[seg_a], x[seg_b]
    e = b - a
    L = np.linalg.norm(e, axis=1)
    t_seg = e / L[:, None]
    n_seg = sign * np.stack([t_seg[:, 1], -t_seg[:, 0]], axis=1)
    reach = 0.5 * L + depth + 1e-9  # a node further from a segment's midpoint cannot be on it
    near = cKDTree(0.5 * (a + b)).sparse_distance_matrix(cKDTree(x), float(reach.max()), output_type="ndarray")
    j, s = near["i"].astype(np.int64), near["j"].astype(np.int64)
    # the cheap tests first: most candidates are the segment's neighbours along a smooth
    # surface, which lie beyond its ends (xi outside the segment)
    r = x[s] - a[j]
    xi = np.einsum("ij,ij->i", r, t_seg[j]) / L[j]
    on = (xi >= -XI_MARGIN) & (xi <= 1 + XI_MARGIN)
    j, s, r, xi = j[on], s[on], r[on], xi[on]
    g = np.einsum("ij,ij->i", r, n_seg[j])
    ia, ib = seg_a[j], seg_b[j]
    on = (g < clearance) & (g > -depth) & (s != ia) & (s != ib)  # never the node's own segments
    j, s, ia, ib, g, xi = j[on], s[on], ia[on], ib[on], g[on], xi[on]
    # only a segment that faces the node: on a smooth surface the neighbours' normals are near
    # its own (the node's normal: the mean of its segments'), across a fold or a closing furrow
    # they are opposed (the V at the tip of a fold included)
    n_node = np.zeros((len(s), 2))
    before, after = _segments_of(s, seg_a, seg_b, len(x))
    for k in (before, after):
        has = k >= 0
        n_node[has] += n_seg[k[has]]
    facing = np.einsum("ij,ij->i", n_node, n_seg[j]) < FACING * np.linalg.norm(n_node, axis=1)
    s, ia, ib, g, xi = s[facing], ia[facing], ib[facing], g[facing], xi[facing]
    if len(s):  # each slave's least penetrated segment
        k = np.lexsort((-g, s))
        k = k[np.r_[True, s[k][1:] != s[k][:-1]]]
        s, ia, ib, g, xi = s[k], ia[k], ib[k], g[k], xi[k]
    return SurfacePairs(s, ia, ib, g, xi)


def _segments_of(nodes: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The segment ending at and the one starting from each of ``nodes`` (-1 at an open end)."""
    ending, starting = np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64)
    ending[seg_b] = np.arange(len(seg_b))
    starting[seg_a] = np.arange(len(seg_a))
    return ending[nodes], starting[nodes]


class SurfaceSelfContact:
    """One surface's self-contact: its nodes in order round the section, their weights and
    their place in the displacement's dofs, on every rank."""

    def __init__(self, u: fem.Function, probe, weights_local: np.ndarray, locked_local: np.ndarray, closed: bool,
                 outward: float, stiffness: float, depth: float | None, half_layer: float, clearance: float):
        V = u.function_space
        comm = V.mesh.comm
        imap = V.dofmap.index_map
        self.bs = V.dofmap.index_map_bs
        self.probe = probe
        self.surface = probe.surface
        local_nodes = probe.nodes
        glob = imap.local_to_global(local_nodes.astype(np.int32)).astype(np.int64)
        ranks = np.concatenate(comm.allgather(np.full(len(local_nodes), comm.rank, dtype=np.int32)))
        order = np.argsort(probe.structure[:, 0], kind="stable")  # round the section, by circumferential index
        self.order = order
        self.X = probe.X[order][:, :2]
        self.global_node = np.concatenate(comm.allgather(glob))[order]
        self.owned = (ranks == comm.rank)[order]
        self.local_node = np.full(len(order), -1, dtype=np.int64)
        self.local_node[self.owned] = np.concatenate(comm.allgather(local_nodes.astype(np.int64)))[order][self.owned]
        self.free = ~np.concatenate(comm.allgather(locked_local))[order]          # (N, 2) components without a Dirichlet row
        self.spring = stiffness * np.concatenate(comm.allgather(weights_local))[order]  # k_s per node
        self.sign, self.clearance = outward, clearance
        n = len(order)
        seg = np.arange(n if closed else n - 1)
        self.seg_a, self.seg_b = seg, (seg + 1) % n
        if depth is None:  # half an element layer, at most DEPTH_SEGMENTS of the surface's segments
            segments = np.linalg.norm(self.X[self.seg_b] - self.X[self.seg_a], axis=1)
            depth = min(half_layer, DEPTH_SEGMENTS * float(np.median(segments)))
        self.depth = depth
        self._last: tuple[np.ndarray, SurfacePairs] | None = None

    def pairs(self, x: np.ndarray) -> SurfacePairs:
        """The active pairs at positions x (the same on every rank); the last state's are kept, as
        the Newton matrix is asked for at the state of the residual before it."""
        if self._last is None or not np.array_equal(self._last[0], x):
            self._last = (x.copy(), find_pairs(x, self.seg_a, self.seg_b, self.sign, self.depth, self.clearance))
        return self._last[1]

    def _terms(self, x: np.ndarray, found: SurfacePairs):
        """The pairs that touch an owned node: their three nodes (P, 3), gap, G and H."""
        nodes = np.stack([found.slave, found.a, found.b], axis=1)
        mine = self.owned[nodes].any(axis=1)
        nodes = nodes[mine]
        g, _, G, H = pair_terms(x[nodes[:, 0]], x[nodes[:, 1]], x[nodes[:, 2]], self.sign)
        return nodes, g, G, H

    def add_residual(self, x: np.ndarray, b: np.ndarray) -> SurfacePairs:
        found = self.pairs(x)
        if not len(found.slave):
            return found
        nodes, g, G, _ = self._terms(x, found)
        force = (self.spring[nodes[:, 0]] * (g - self.clearance))[:, None, None] * G.reshape(-1, 3, 2)
        force *= self.free[nodes]
        owned = self.owned[nodes]
        arr = b.reshape(-1, self.bs)
        np.add.at(arr[:, :2], self.local_node[nodes[owned]], force[owned])
        return found

    def add_jacobian(self, x: np.ndarray, K) -> int:
        found = self.pairs(x)
        if not len(found.slave):
            return 0
        nodes, g, G, H = self._terms(x, found)
        blocks = self.spring[nodes[:, 0], None, None] * (G[:, :, None] * G[:, None, :]
                                                         + (g - self.clearance)[:, None, None] * H)
        mask = self.free[nodes].reshape(-1, 6).astype(float)
        blocks *= mask[:, :, None] * mask[:, None, :]
        added = 0
        add = PETSc.InsertMode.ADD_VALUES
        for nodes_p, block in zip(nodes, blocks):
            cols = self.global_node[nodes_p].astype(PETSc.IntType)
            owned = self.owned[nodes_p]
            if owned.all():  # the usual case: the pair's three block rows at once
                K.setValuesBlocked(cols, cols, block.ravel(), addv=add)
                added += 3
                continue
            for r in np.flatnonzero(owned):  # each rank adds the rows it owns, and no other
                K.setValuesBlocked(cols[r: r + 1], cols, block[2 * r: 2 * r + 2, :].ravel(), addv=add)
                added += 1
        return added


class SelfContact:
    """The self-contact of the surfaces a scene asks for (an energy term of the bordered
    problem: :class:`~vfurrow_fenicsx.solver.reduction.EnergyTerm`)."""

    def __init__(self, sim, bcs, surfaces: list[str], penalty: float, depth: float | None, clearance: float):
        V = sim.V
        geo = sim.scene.geometry
        full = geo.symmetry == "full"
        stiffness = penalty / geo.thickness
        bs = V.dofmap.index_map_bs
        locked = np.zeros(len(sim.u.x.array), bool)
        for bc in bcs:
            locked[bc.dof_indices()[0]] = True
        locked = locked.reshape(-1, bs)
        self.surfaces: list[SurfaceSelfContact] = []
        for name in surfaces:
            probe = sim.apical if name == "apical" else sim.basal
            weights = sim.surface_weights(name, probe.nodes)
            # the nodes run counterclockwise (circumferential index from the ventral midline
            # towards +x): the right-hand normal points out of the ring, out of the tissue
            # apically, into the tissue's inside (the yolk) basally
            outward = 1.0 if name == "apical" else -1.0
            self.surfaces.append(SurfaceSelfContact(sim.u, probe, weights, locked[probe.nodes], full, outward,
                                                    stiffness, depth, geo.thickness / (2 * sim.scene.mesh.layers),
                                                    clearance))
        self.pairs: dict[str, SurfacePairs] = {}
        self._allowed = False

    def _positions(self, surface: SurfaceSelfContact) -> np.ndarray:
        return surface.X + surface.probe.displacement()[surface.order, :2]

    def add_residual(self, u, b: np.ndarray) -> None:
        for surface in self.surfaces:
            self.pairs[surface.surface] = surface.add_residual(self._positions(surface), b)

    def add_jacobian(self, u, K) -> None:
        if not self._allowed:  # the pairs couple nodes that the mesh does not
            K.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
            self._allowed = True
        for surface in self.surfaces:
            surface.add_jacobian(self._positions(surface), K)
        K.assemble()

    def touching(self, surface: str) -> bool:
        """Whether a node of ``surface`` presses on another part of it at the current fields."""
        return any(len(c.pairs(self._positions(c)).slave) for c in self.surfaces if c.surface == surface)

    def counts(self) -> int:
        """Active pairs over the surfaces (the same on every rank)."""
        return sum(len(p.slave) for p in self.pairs.values())

    def max_penetration(self) -> float:
        """um: how far the deepest active pair's node is past the surface it presses on (negative
        while the clearance keeps it off; NaN with no pair)."""
        return max((float(-p.gap.min()) for p in self.pairs.values() if len(p.gap)), default=float("nan"))
