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

from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from petsc4py import PETSc
from scipy.spatial import cKDTree

from .sections import segment_crossings

#: a node is tested against a segment only where their normals are further apart than 90 deg:
#: n_node . n_segment below this
FACING = 0.0
#: how far past its ends (in units of its length) a segment still catches a node, so that a node
#: pressing on a vertex between two segments is caught by one of them
XI_MARGIN = 0.05


def pair_terms(xs: np.ndarray, xa: np.ndarray, xb: np.ndarray, sign: float):
    """g, xi, the gradient G (6,) and the Hessian H (6, 6) of g for node xs against segment
    [xa, xb] whose outward normal is ``sign`` times the right-hand normal of b - a (2D)."""
    e = xb - xa
    L = float(np.hypot(*e))
    t = e / L
    n = sign * np.array([t[1], -t[0]])
    r = xs - xa
    xi, g = float(r @ t) / L, float(r @ n)
    G = np.concatenate([n, -(1 - xi) * n, -xi * n])
    Tv = np.concatenate([t, -(1 - xi) * t, -xi * t])
    N0 = np.concatenate([np.zeros(2), -n, n])
    H = -(np.outer(Tv, N0) + np.outer(N0, Tv) + (g / L) * np.outer(N0, N0)) / L
    return g, xi, G, H


@dataclass
class SurfacePairs:
    """The active pairs of one surface at a state: slave node, segment's nodes, gap, xi (positions in the surface's order)."""

    slave: np.ndarray
    a: np.ndarray
    b: np.ndarray
    gap: np.ndarray
    xi: np.ndarray


class SurfaceSelfContact:
    """One surface's self-contact: its nodes in order round the section, their weights and
    their place in the displacement's dofs, on every rank."""

    def __init__(self, u: fem.Function, probe, weights_local: np.ndarray, locked_local: np.ndarray, closed: bool,
                 outward: float, stiffness: float, depth: float, clearance: float):
        V = u.function_space
        comm = V.mesh.comm
        imap = V.dofmap.index_map
        self.u, self.comm, self.bs = u, comm, V.dofmap.index_map_bs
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
        self.closed, self.sign, self.depth, self.clearance = closed, outward, depth, clearance
        n = len(order)
        seg = np.arange(n if closed else n - 1)
        self.seg_a, self.seg_b = seg, (seg + 1) % n
        self.n = n

    def pairs(self, x: np.ndarray) -> SurfacePairs:
        """The active pairs at positions x (the same on every rank)."""
        a, b = x[self.seg_a], x[self.seg_b]
        e = b - a
        L = np.linalg.norm(e, axis=1)
        tree = cKDTree(x)
        mids = 0.5 * (a + b)
        near = tree.query_ball_point(mids, r=0.5 * L + self.depth + 1e-9)
        slaves, segs = [], []
        for j, found in enumerate(near):
            if found:
                slaves.append(np.asarray(found, dtype=np.int64))
                segs.append(np.full(len(found), j, dtype=np.int64))
        if not slaves:
            return SurfacePairs(*(np.zeros(0, dtype=np.int64),) * 3, np.zeros(0), np.zeros(0))
        s, j = np.concatenate(slaves), np.concatenate(segs)
        ia, ib = self.seg_a[j], self.seg_b[j]
        t_seg = e / L[:, None]
        n_seg = self.sign * np.stack([t_seg[:, 1], -t_seg[:, 0]], axis=1)
        # a node's normal: the mean of its segments' (an end of an open surface has one)
        n_node = np.zeros_like(x)
        np.add.at(n_node, self.seg_a, n_seg)
        np.add.at(n_node, self.seg_b, n_seg)
        n_node /= np.linalg.norm(n_node, axis=1)[:, None]
        # never the node's own segments; otherwise only a segment that faces it: on a smooth
        # surface the neighbours' normals are near its own, across a fold or a closing furrow
        # they are opposed (the V at the tip of a fold included)
        keep = (s != ia) & (s != ib) & (np.einsum("ij,ij->i", n_node[s], n_seg[j]) < FACING)
        s, j, ia, ib = s[keep], j[keep], ia[keep], ib[keep]
        t, nrm = t_seg[j], n_seg[j]
        r = x[s] - a[j]
        xi = np.einsum("ij,ij->i", r, t) / L[j]
        g = np.einsum("ij,ij->i", r, nrm)
        on = (xi >= -XI_MARGIN) & (xi <= 1 + XI_MARGIN) & (g < self.clearance) & (g > -self.depth)
        s, ia, ib, g, xi = s[on], ia[on], ib[on], g[on], xi[on]
        if len(s):  # each slave's least penetrated segment
            k = np.lexsort((-g, s))
            first = np.r_[True, s[k][1:] != s[k][:-1]]
            k = k[first]
            s, ia, ib, g, xi = s[k], ia[k], ib[k], g[k], xi[k]
        return SurfacePairs(s, ia, ib, g, xi)

    def add_residual(self, x: np.ndarray, b: np.ndarray) -> SurfacePairs:
        found = self.pairs(x)
        arr = b.reshape(-1, self.bs)
        for s, ia, ib in zip(found.slave, found.a, found.b):
            nodes = (s, ia, ib)
            if not any(self.owned[i] for i in nodes):
                continue
            g, _, G, _ = pair_terms(x[s], x[ia], x[ib], self.sign)
            force = self.spring[s] * (g - self.clearance) * G.reshape(3, 2)
            for i, f in zip(nodes, force):
                if self.owned[i]:
                    arr[self.local_node[i], :2] += f * self.free[i]
        return found

    def add_jacobian(self, x: np.ndarray, K) -> int:
        found = self.pairs(x)
        added = 0
        for s, ia, ib in zip(found.slave, found.a, found.b):
            nodes = np.array([s, ia, ib])
            rows = self.owned[nodes]
            if not rows.any():
                continue
            g, _, G, H = pair_terms(x[s], x[ia], x[ib], self.sign)
            block = self.spring[s] * (np.outer(G, G) + (g - self.clearance) * H)
            mask = np.concatenate([self.free[i] for i in nodes]).astype(float)
            block *= np.outer(mask, mask)
            for r, i in enumerate(nodes):
                if not rows[r]:
                    continue
                K.setValuesBlocked([int(self.global_node[i])], [int(v) for v in self.global_node[nodes]],
                                   block[2 * r: 2 * r + 2, :].ravel(), addv=PETSc.InsertMode.ADD_VALUES)
                added += 1
        return added


class SelfContact:
    """The self-contact of the surfaces a scene asks for (an energy term of the bordered
    problem: :class:`~vfurrow_fenicsx.solver.reduction.EnergyTerm`)."""

    def __init__(self, sim, bcs, surfaces: list[str], penalty: float, depth: float, clearance: float):
        self.u = sim.u
        V = sim.V
        comm = V.mesh.comm
        self.comm = comm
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
                                                    stiffness, depth, clearance))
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

    def crossings(self) -> dict[str, int]:
        """Pairs of segments of each surface that cross at the current state (from the fields)."""
        out = {}
        for surface in self.surfaces:
            x = self._positions(surface)
            a, b = x[surface.seg_a], x[surface.seg_b]
            out[surface.surface] = segment_crossings(a, b)
        return out
