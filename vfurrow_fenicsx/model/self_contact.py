"""Self-contact: a surface of the epithelium touching another part of itself (2D and 3D).

Owns the contact of the apical or basal surface with itself: the furrow's two apical flanks
meeting in a full body (a half or quarter body has the mirror plane for that, ``model.contact``),
and the basal surface folding onto itself at a crease (several element layers). One mechanism
serves both, in 2D and 3D: a two-pass node-to-facet penalty, as a pressure, on the surface's
nodes (Q2 midside nodes included) and its facets: in 2D the segments of the polyline through
them, in 3D the triangles of each surface facet (a Q1 quadrilateral split into two, a Q2 one
fanned from its centre node into eight).

Every node s of the surface is tested against the facets of the same surface that are not its
own and that face it (the node's normal, the sum of its facets', and the facet's are more than
90 deg apart: on a smooth surface neighbours' normals are close, across a fold or a closing
furrow they are opposed, up to the tip of the V). With the facet's corners c_0 .. c_d-1, its
outward normal n (out of the tissue: N = c_1 - c_0 turned to the right in 2D, (c_1 - c_0) x
(c_2 - c_0) in 3D, n = N / |N|), the gap is the node's distance to the facet's closest point
(``pair_terms``): where the node's foot on the facet's plane is on the facet (barycentric
coordinates w_k >= 0), g = (x_s - c_0) . n; where it is off the facet and the node is in front of
the plane, the distance to the closest edge (3D) or vertex, so that a node's gap does not jump
when its foot passes from one facet to the next. (Each facet's gap along its own plane, which
this replaced, differs between two facets that meet at an angle: a node pressing near their
common edge or vertex switched between them from one Newton iterate to the next, and Newton
cycled: on the coarse full 3D body at tau 1.31, node 611 between two triangles sharing a
vertex, gaps 0.0095 and 0.0076 um.) Behind the plane the gap stays the plane's, within
XI_MARGIN of the facet (whether a node behind a plane and beyond its facet's edges is inside the
body is for the neighbouring facets to say). The node presses on the facet where
-depth < g < (1 + ONSET) c (``self_contact.depth``: deeper is another part of the body, not a
contact; c = ``self_contact.clearance``, 0.01 um; ONSET c the penalty's onset beyond it).
A node in front of the surface presses on every such
facet, and on the edges two of them share and their vertices, each at the distance to its closest
point and with a weight (``_overlaps``): +1 a facet, -1 a shared edge, 1 - m + e a vertex of m of
the node's facets and e of those edges. With them the node's energy, sum_c w_c k_s e(g_c), is the
integral over r of the Euler characteristic of the part of the surface within r of the node
(the nerve of its facets' pieces, which are convex): a flat surface or a convex ridge counts once,
whatever facet, edge or vertex is closest, and the two walls of a valley twice, each by its own
plane, until r reaches the valley's crease. Each term is C1 (a convex set's distance), so the
energy is C1 where the closest feature changes; one pair per node, the closest facet (the rule
this replaced), had a kink on a valley's bisector, where its force turned from one wall's normal
to the other's: the 2.25 um graded full 3D body's lip nodes sat there, node over the other
lip's valleys, and its held solves never settled (bench/README.md section 13a). A node behind a
facet's plane (past the surface: a distance no longer says on which side) takes the closest facet
it is in front of, else the least penetrated, alone; not a node behind a plane only beyond the
facet's edges and in front of a neighbouring facet with its foot on it, which is round a convex
edge, outside (``_round_an_edge``). A pair's energy is its weight times
k_s e(g), e = (c - g)^2 / 2 (plus a constant) below (1 - ONSET) c, zero above (1 + ONSET) c, a
cubic between them whose second derivative ramps from 0 to 1 (``penalty_law``: C2, where the plain
quadratic's stiffness jumped from 0 to k_s at g = c, and Newton's matrix held no pair for a node
resting just outside the clearance), k_s = ``self_contact.penalty`` A_s / T, A_s the reference surface area (2D:
length) the node carries (its lumped surface weight) and T the thickness, so the penalty is the
same pressure law as the membrane's
(``model.contact.PenaltyContact``): contact pressure = penalty E |g - c| / T. With r = x_s - c_0,
on the facet's inside, with its in-plane part r_t = r - g n, D_r = dr/dz, J = dN/dz (z the
pair's coordinates: the node's, then the corners') and P = I - n n^T,

    G = dg/dz = D_r^T n + J^T r_t / |N| = (n, -w_0 n, ..., -w_d-1 n),
    H = d2g/dz2 = (D_r^T P J + J^T P D_r) / |N| - J^T (n r_t^T + r_t n^T + g P) J / |N|^2
                  + (B + B^T) / |N|,

B the second derivative of N contracted with r_t (zero in 2D, where N is linear in the corners;
in 3D r_t . (de_1 x de_2)). Beyond the facet's edges, the distance g = |q| to the line through
the feature's m points a_k (an edge, m = 2, or a vertex, m = 1), q = x_s - sum_k w_k a_k with
the foot's w minimising |q|: with e = q / g, M = [I, -w_0 I, ..], P = I - e e^T, the feature's
edges E from a_0, U = M^T E and V = (dM/dw_1)^T e, the envelope theorem gives G = M^T e (again
(e, -w_k e)) and, the foot moving with z, H = M^T P M / g - (U - g V) (E^T E)^-1 (U - g V)^T / g
(a vertex: H = M^T P M / g); the rows of the facet's other corners are zero. (Across such a
convex feature the energy's Hessian is -k_s (c - g) / g: the node rests on a ball of radius g,
and the tissue's stiffness must outweigh that.) Then R += k_s e'(g) G and K += k_s (e''(g) G G^T
+ e'(g) H): the gradient and Hessian of the energy (``pair_terms``,
tested against finite differences). The clearance is why a surface in contact does not cross
itself: a penalty lets a node in by p T / (penalty E) (about 1e-3 um), so without it two flanks
pressed together would overlap by that much; with it they stop c - p T / (penalty E) apart (a
pressure below the onset's, ONSET c penalty E / T, leaves them a little further apart), and
a crossing of the surface (``apical_crossings``, ``basal_crossings``; in 3D ``model.crossings``,
deeper than the penalty's bound: two convex lips pressed edge across edge, each node outside the
other, pass through each other by about c, which these pairs do not see; the edge-edge terms
below do) means the penalty was overcome. Both flanks are slaves in turn, so the forces are symmetric and the matrix a Hessian
(the LDL^T factorisation stays valid). Dirichlet components take no force.

The pairs are searched at every residual, but through one Newton solve a node in contact keeps
every cell (facet, edge, vertex) it has met in the solve, each on the feature it was met with (the
facet's plane, an edge's line or a vertex), and its weight then (``hold``; a node behind a plane
keeps the facet of its only pair; a cell that comes within the clearance later joins with its
own): the distance to the closest point is C1 but
not C2 where a node's foot passes from a facet's inside to its edge or vertex (its Hessian jumps
there by k_s (c - g) / g, the curvature of the distance to a line or a point), and a node resting
there, as the mirror-symmetric lip nodes of a full body do, made Newton cycle between the two sides
for ever (the size-10 full 3D body at tau 1.28: |R| 9.7e-7 and 3.3e-6 in turn, the Newton matrix's
negative pivots 14 and 15 in turn, docs/model.md section 9). Held, the energy of a solve is a
smooth function and these terms its exact gradient and Hessian; the solve ends when the pairs
picked afresh at its converged state leave the residual converged too (where they changed only at
such a tie they do: the gradient is continuous), else the next solve goes on from there
(``EquilibriumProblem.solve``, at most ``HELD_SOLVES``). Where the equilibrium sits on the line
where the features change (the mirror-symmetric lips of a full body rest vertex on vertex) the
solves move the state back and forth by nanometres while the afresh residual, the contact's
stiffness times that, stays above the tolerance: a solve that moves no node by more than
SETTLED of the clearance ends the step (``settled``). Where no state near the tie is in
equilibrium the cycle moves further between the solves and the attempt fails (reason -500: the
size-10 full body from tau 1.35 with one pair per node, before the weighted pairs above).

A penalty sees a node only once it is within the clearance, so Newton's step, made with a matrix
that holds no pair for a node still in front of a facet, can take it through the facet in one
iteration (on the coarse 3D full body, 0.3-0.6 um on the first contact, then lines of nodes 15
um deep, where the largest plane gap, the rule before the closest point, picked a facet tilted
56 deg from the wall's normal and the pair pushed the lips sideways). So each Newton step is
shortened before it is taken (``step_fraction``, the solver's line-search pre-check): along the
straight move from the iterate to Newton's, no node in front of a facing facet comes nearer than
SHARE_KEPT of its gap, and no node in contact goes more than half its way to the depth (where
the chord of the gap between the move's ends meets that floor, counted where the node's foot is
then on the facet, within STEP_MARGIN). A node then meets the surface inside the clearance, on
the facet in front of it, as continuous collision detection in barrier methods has it (IPC),
without the barrier.

``self_contact.edges`` (3D, faceted; an experiment, off by default): two edges of the surface that
cross each other's path press on each other too (``edge_energy``, ``SurfaceSelfContact.edge_terms``),
with the same law in the signed distance between their lines, faded out over EDGE_END of each edge
at its ends (there the end node's node-to-facet pairs hold it) and for near-parallel edges
(EDGE_PARALLEL, where the closest points are not unique): C2, exact terms through ``model.jets``.

``self_contact.shape: smooth`` (3D): the facets a node presses on are the curved patches of
``model.smooth_surface`` through the nodal normals, not the flat triangles: the search, the held
pairs and the pairs' terms measure the patch's gap, whose terms reach the corners' rings (the
nodal normals'); a node keeps its patch while its closest point stays on that patch's facet
(``_keep_patches``: the patches meet at an angle along an edge's inside), and the step limit and
the state check keep the facets' planes.

Every rank holds the whole surface (a curve of a few thousand nodes in 2D; in 3D the surface's
nodes, tens of thousands), finds the same pairs and adds the rows it owns: the result does not
depend on the rank count. The pairs couple nodes that the mesh does not, so the matrix gains
entries (``add_jacobian`` allows them; the factorisation is then set up again).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import math
from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from .jets import Jet, cross, dot, fade, unit
from .sections import segment_distances
from .smooth_surface import closest_points, nodal_normals, node_triangles, patch_bulge, patch_terms

#: a node is tested against a facet only where their normals are further apart than 90 deg:
#: n_node . n_facet below this
FACING = 0.0
#: how far outside a facet (in barycentric coordinates) a node behind its plane is still taken
#: as behind it (in front of the plane, a node beyond the facet's edges has the distance to them)
XI_MARGIN = 0.05
#: the default depth is at most this many reference facet edges of the surface: the search's
#: candidates grow with the depth (a full ring's single layer would otherwise search 16 um round
#: every node, 6 ms a call), and a node a Newton step takes deeper than that through its surface
#: is left to the crossing checks, which stop the run
DEPTH_SEGMENTS = 4
#: on the smooth surface, how far beyond its facet (in barycentric coordinates) a node's closest
#: point on its held patch may be before it moves on to the patch it presses on then
HELD_REACH = 0.5
#: a Newton step keeps a node in front of a facet at least this share of its gap
SHARE_KEPT = 0.2
#: the foot's margin outside a facet within which a step's crossing of its plane counts
STEP_MARGIN = 0.25
#: a held solve that moves no node by more than this share of the clearance has settled (``SelfContact.settled``)
SETTLED = 3e-2
#: the penalty's onset, as a share of the clearance: the energy's stiffness in the overlap c - g
#: ramps from zero at a gap of (1 + ONSET) c to its full value at (1 - ONSET) c (``penalty_law``)
ONSET = 0.5


def penalty_law(g: np.ndarray, clearance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A pair's energy per unit spring as a function of its gap g, with its first and second
    derivatives in g: e = (c - g)^2 / 2 + eps^2 / 6 below (1 - ONSET) c, zero above (1 + ONSET) c,
    and between them the cubic (c + eps - g)^3 / (12 eps) (eps = ONSET c) whose second derivative
    ramps linearly, so that e is C2. A node then feels the surface gradually: with the plain
    quadratic (its stiffness jumping from 0 to k_s at g = c) a node resting just outside the
    clearance had no pair in Newton's matrix and its step pushed it microns through the other lip
    (the 2.25 um graded full 3D body at tau 1.4614: gaps 1.005-1.08 c, steps then shortened to
    0.003-0.06 of Newton's; docs/model.md section 9)."""
    eps = ONSET * clearance
    overlap = clearance - np.asarray(g, dtype=float)
    ramp = np.clip(overlap + eps, 0.0, None)
    deep = overlap >= eps
    energy = np.where(deep, overlap ** 2 / 2 + eps ** 2 / 6, ramp ** 3 / (12 * eps))
    slope = -np.where(deep, overlap, ramp ** 2 / (4 * eps))
    stiffness = np.where(deep, 1.0, ramp / (2 * eps))
    return energy, slope, stiffness


#: the share of an edge at each of its ends over which an edge-edge term fades out: there the
#: node-to-facet terms of its end node hold it (``edge_energy``)
EDGE_END = 0.2
#: sin^2 of the angle between two edges from which an edge-edge term fades in, and by which it is
#: whole: near-parallel edges have no single closest pair of points (their nodes' terms hold them)
EDGE_PARALLEL = (0.01, 0.04)


def edge_energy(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, outward: np.ndarray,
                clearance: float) -> tuple[np.ndarray, Jet]:
    """The edge-edge term of edges ab and cd (rows (P, 3) each) per unit spring, over their twelve
    coordinates (a, b, c, d): g, the distance between their lines, positive where ab is on the side
    of ``outward`` (cd's surface's outward normal, held constant) and w penalty_law(g) as a jet,
    where w = f(s) f(1 - s) f(t) f(1 - t) p(sin^2), f the step over EDGE_END of an edge's length
    from its end and p over EDGE_PARALLEL: s and t the closest points' places along the edges
    (the lines' distance is the segments' where both are inside), so the term is C2 in the
    positions and vanishes before either closest point reaches an end, where the end node's own
    pairs hold, and for near-parallel edges (whose rows are zero: their closest points are not
    unique). Returns g (P,) and the jet."""
    a, b, c, d = (np.asarray(v, float) for v in (a, b, c, d))
    d1, d2 = b - a, d - c
    cross_12 = np.cross(d1, d2)
    sine2 = np.einsum("ij,ij->i", cross_12, cross_12) / (np.einsum("ij,ij->i", d1, d1) * np.einsum("ij,ij->i", d2, d2))
    angled = np.flatnonzero(sine2 > EDGE_PARALLEL[0])
    g_all = np.full(len(a), np.inf)
    out = Jet(np.zeros((len(a), 1)), np.zeros((len(a), 1, 12)), np.zeros((len(a), 1, 12, 12)))
    if len(angled):
        g, jet = _edge_energy(a[angled], b[angled], c[angled], d[angled], np.asarray(outward)[angled], clearance)
        g_all[angled] = g
        out.v[angled], out.d[angled], out.h[angled] = jet.v, jet.d, jet.h
    return g_all, out


def _edge_energy(a, b, c, d, outward, clearance) -> tuple[np.ndarray, Jet]:
    """``edge_energy`` of edges that are not parallel."""
    n = len(a)
    seeds = []
    for k, x in enumerate((a, b, c, d)):
        dx = np.zeros((n, 3, 12))
        dx[:, [0, 1, 2], [3 * k, 3 * k + 1, 3 * k + 2]] = 1.0
        seeds.append(Jet(np.asarray(x, float), dx))
    A, B, C, D = seeds
    d1, d2, r = B - A, D - C, A - C
    aa, bb, cc, ad, bd = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, r), dot(d2, r)
    den = aa * cc - bb * bb
    inverse = den.apply(lambda v: 1 / v, lambda v: -1 / v ** 2, lambda v: 2 / v ** 3)
    s = (bb * bd - cc * ad) * inverse
    t = (aa * bd - bb * ad) * inverse
    sine2 = den * (aa * cc).apply(lambda v: 1 / v, lambda v: -1 / v ** 2, lambda v: 2 / v ** 3)
    normal = unit(cross(d1, d2))
    side = np.sign(np.einsum("ij,ij->i", normal.v, outward))[:, None]
    g = dot(r, normal) * side
    weight = (fade(s, 0.0, EDGE_END) * fade(-s, -1.0, EDGE_END) * fade(t, 0.0, EDGE_END)
              * fade(-t, -1.0, EDGE_END) * fade(sine2, EDGE_PARALLEL[0], EDGE_PARALLEL[1] - EDGE_PARALLEL[0]))
    e, e1, e2 = penalty_law(g.v, clearance)
    law = g.apply(lambda v: e, lambda v: e1, lambda v: e2)
    return g.v[:, 0], weight * law


def _cross_matrix(v: np.ndarray) -> np.ndarray:
    """[v]x for each row of v (P, 3): [v]x w = v x w."""
    z = np.zeros(len(v))
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], 1), np.stack([v[:, 2], z, -v[:, 0]], 1),
                     np.stack([-v[:, 1], v[:, 0], z], 1)], axis=1)


def _normals(C: np.ndarray, sign: float) -> np.ndarray:
    """N (F, d), the unnormalised outward normal of each facet with corners C (F, d, d)."""
    e1 = C[:, 1] - C[:, 0]
    if C.shape[2] == 2:
        return sign * np.stack([e1[:, 1], -e1[:, 0]], axis=1)
    return sign * np.cross(e1, C[:, 2] - C[:, 0])


def _barycentric(r: np.ndarray, C: np.ndarray) -> np.ndarray:
    """w (P, d): the barycentric coordinates on each facet (corners C, (P, d, d)) of the foot point
    of c_0 + r."""
    E = np.swapaxes(C[:, 1:] - C[:, :1], 1, 2)  # (P, d, d - 1): the edges from c_0
    gram = np.swapaxes(E, 1, 2) @ E
    beta = np.linalg.solve(gram, np.einsum("pdi,pd->pi", E, r)[..., None])[..., 0]
    return np.concatenate([1 - beta.sum(axis=1, keepdims=True), beta], axis=1)


def _plane_terms(xs: np.ndarray, C: np.ndarray, sign: float):
    """g, w, G and H of the gap along the facet's normal (its plane's), for (P, d) nodes against
    facets of (P, d, d) corners: the closest-feature gap where the foot is on the facet."""
    P, k, d = C.shape
    eye, Z = np.broadcast_to(np.eye(d), (P, d, d)), np.zeros((P, d, d))
    if d == 2:
        R = np.broadcast_to(sign * np.array([[0.0, 1.0], [-1.0, 0.0]]), (P, 2, 2))
        J = np.concatenate([Z, -R, R], axis=2)
    else:
        X1, X2 = sign * _cross_matrix(C[:, 1] - C[:, 0]), sign * _cross_matrix(C[:, 2] - C[:, 0])
        J = np.concatenate([Z, X2 - X1, -X2, X1], axis=2)
    N = _normals(C, sign)
    m = np.linalg.norm(N, axis=1)
    n = N / m[:, None]
    r = xs - C[:, 0]
    g = np.einsum("ij,ij->i", r, n)
    rt = r - g[:, None] * n
    Dr = np.concatenate([eye, -eye] + [Z] * (k - 1), axis=2)
    w = _barycentric(rt, C)
    # D_r^T n + J^T r_t / |N|, in its exact form: the node moves the gap by n, each corner by -w_k n
    G = np.concatenate([n[:, None, :], -w[:, :, None] * n[:, None, :]], axis=1).reshape(P, (k + 1) * d)
    proj = eye - n[:, :, None] * n[:, None, :]
    JT = np.swapaxes(J, 1, 2)
    DPJ = np.swapaxes(Dr, 1, 2) @ proj @ J
    nr = n[:, :, None] * rt[:, None, :]
    H = ((DPJ + np.swapaxes(DPJ, 1, 2)) / m[:, None, None]
         - JT @ (nr + np.swapaxes(nr, 1, 2) + g[:, None, None] * proj) @ J / (m ** 2)[:, None, None])
    if d == 3:  # r_t . (de_1 x de_2) = de_1^T M de_2
        E1 = np.concatenate([Z, -eye, eye, Z], axis=2)
        E2 = np.concatenate([Z, -eye, Z, eye], axis=2)
        B = np.swapaxes(E1, 1, 2) @ (-sign * _cross_matrix(rt)) @ E2
        H = H + (B + np.swapaxes(B, 1, 2)) / m[:, None, None]
    return g, w, G, H



def _feature_terms(xs: np.ndarray, A: np.ndarray):
    """|q|, the foot's coordinates beta on the feature, the gradient and the Hessian of the
    distance |q| from nodes xs (P, d) to the closest point of the line through the m points A
    (P, m, d) (m = 1: a vertex, 2: an edge), z = (x_s, a_0 .. a_m-1): with M = [I, -w_0 I, ..],
    e = q / |q|, P = I - e e^T, E the feature's edges from a_0, U = M^T E and V = (dM/dbeta)^T e,
    G = M^T e and H = M^T P M / |q| - (U - |q| V) (E^T E)^-1 (U - |q| V)^T / |q| (the envelope
    theorem with the foot's move: its derivation is in the module docstring)."""
    P, m, d = A.shape
    eye = np.broadcast_to(np.eye(d), (P, d, d))
    r = xs - A[:, 0]
    if m == 1:
        w = np.ones((P, 1))
        q = r
    else:
        E = A[:, 1] - A[:, 0]
        t = np.einsum("ij,ij->i", r, E) / np.einsum("ij,ij->i", E, E)
        w = np.stack([1 - t, t], axis=1)
        q = r - t[:, None] * E
    dist = np.linalg.norm(q, axis=1)
    e = q / dist[:, None]
    M = np.concatenate([eye] + [-w[:, k, None, None] * eye for k in range(m)], axis=2)  # (P, d, (m + 1) d)
    G = np.einsum("pdi,pd->pi", M, e)
    proj = eye - e[:, :, None] * e[:, None, :]
    H = np.swapaxes(M, 1, 2) @ proj @ M / dist[:, None, None]
    if m == 2:
        U = np.einsum("pdi,pd->pi", M, E)
        V = np.concatenate([np.zeros((P, d)), e, -e], axis=1)  # dM/dt = [0, I, -I]
        W = U - dist[:, None] * V
        H = H - W[:, :, None] * W[:, None, :] / (dist * np.einsum("ij,ij->i", E, E))[:, None, None]
    return dist, w, G, H


#: a pair's feature: the facet's plane (its inside), else the corners (k, k) of a vertex or (a, b) of an edge
PLANE = -1


def closest_features(xs: np.ndarray, C: np.ndarray, sign: float) -> np.ndarray:
    """The feature (P, 2) of each facet (corners C, (P, d, d)) closest to its node xs (P, d): (PLANE,
    PLANE) where the node's foot on the facet's plane is on the facet or the node is behind the
    plane, else the edge (a, b) or the vertex (k, k) of the facet's boundary closest to it."""
    P, d = xs.shape
    feature = np.full((P, 2), PLANE, np.int64)
    N = _normals(C, sign)
    n = N / np.linalg.norm(N, axis=1)[:, None]
    r = xs - C[:, 0]
    g = np.einsum("ij,ij->i", r, n)
    w = _barycentric(r - g[:, None] * n, C)
    out = np.flatnonzero((w < 0).any(axis=1) & (g > 0))
    if len(out):
        # the closest point of the facet's boundary: on each edge (2D: the segment's two ends)
        xo, Co = xs[out], C[out]
        edges = [(0, 1), (1, 2), (2, 0)] if d == 3 else [(0, 1)]
        best = np.full(len(out), np.inf)
        for a, b in edges:
            E = Co[:, b] - Co[:, a]
            t = np.clip(np.einsum("ij,ij->i", xo - Co[:, a], E) / np.einsum("ij,ij->i", E, E), 0.0, 1.0)
            dist = np.linalg.norm(xo - Co[:, a] - t[:, None] * E, axis=1)
            on = dist < best
            best[on] = dist[on]
            # the edge's inside, or the vertex it ends at (as (k, k))
            feature[out[on]] = np.where((t[on] <= 0)[:, None], [a, a], np.where((t[on] >= 1)[:, None], [b, b], [a, b]))
    return feature


def pair_terms(xs: np.ndarray, corners: np.ndarray, sign: float, feature: np.ndarray | None = None):
    """g, w, the gradient G and the Hessian H of g for node xs against the facet with ``corners``
    (d, d): a segment in 2D, a triangle in 3D, whose outward normal is ``sign`` times N (module
    docstring). In front of the facet's plane g is the distance to the facet's closest point: its
    gap along the normal where the foot is on the facet, beyond an edge or a vertex the distance
    to that edge or vertex, so that g and its gradient are continuous across the facet's edges.
    Behind the plane g is the plane's gap (whether a node behind the plane and beyond the facet's
    edges is behind the surface is the neighbouring facets' to say: :func:`find_pairs` takes such
    a pair only within XI_MARGIN of the facet). w are the closest point's (or the foot's)
    barycentric coordinates (zero off its feature). Given (P, d) nodes and (P, d, d) corners, the
    P pairs at once: g (P,), w (P, d), G (P, (d + 1) d), H (P, (d + 1) d, (d + 1) d).

    ``feature`` (P, 2) (:func:`closest_features`' codes) gives the feature instead of the closest
    one: the distance to the plane, the line through the edge or the vertex, wherever the node
    is (a smooth function: a pair held on its feature through a Newton solve, ``SurfaceSelfContact.hold``)."""
    one = np.ndim(xs) == 1
    xs = np.atleast_2d(np.asarray(xs, dtype=float))
    d = xs.shape[1]
    C = np.asarray(corners, dtype=float).reshape(len(xs), d, d)  # d corners: none is a size-0 array too
    feature = closest_features(xs, C, sign) if feature is None else np.atleast_2d(np.asarray(feature, np.int64))
    g, w, G, H = _plane_terms(xs, C, sign)
    for p, k, m in _feature_groups(feature):
        dist, beta, Gf, Hf = _feature_terms(xs[p], np.take_along_axis(C[p], k[:, :, None], axis=1))
        g[p], w[p] = dist, _on_corners(k, beta, d)
        # the feature's rows and columns in the pair's (x_s, c_0 .. c_d-1) layout
        cols = np.concatenate([np.broadcast_to(np.arange(d), (len(p), d))]
                              + [d * (1 + k[:, [c]]) + np.arange(d) for c in range(m)], axis=1)
        Gp = np.zeros((len(p), (d + 1) * d))
        np.put_along_axis(Gp, cols, Gf, axis=1)
        Hp = np.zeros((len(p), (d + 1) * d, (d + 1) * d))
        rows = np.arange(len(p))[:, None, None]
        Hp[rows, cols[:, :, None], cols[:, None, :]] = Hf
        G[p], H[p] = Gp, Hp
    H = 0.5 * (H + np.swapaxes(H, 1, 2))  # symmetric to the last bit, as the matrix must be
    if one:
        return float(g[0]), w[0], G[0], H[0]
    return g, w, G, H


def gaps(xs: np.ndarray, C: np.ndarray, sign: float, feature: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """g (P,) and w (P, d) of :func:`pair_terms` for nodes xs (P, d) against facets of corners C
    (P, d, d) on their ``feature`` (P, 2), without the gradient and the Hessian: what a search
    needs (the Hessians cost ten times the gaps)."""
    N = _normals(C, sign)
    n = N / np.linalg.norm(N, axis=1)[:, None]
    r = xs - C[:, 0]
    g = np.einsum("ij,ij->i", r, n)
    w = _barycentric(r - g[:, None] * n, C)
    for p, k, m in _feature_groups(feature):
        A = np.take_along_axis(C[p], k[:, :, None], axis=1)
        q = xs[p] - A[:, 0]
        if m == 1:
            beta = np.ones((len(p), 1))
        else:
            E = A[:, 1] - A[:, 0]
            t = np.einsum("ij,ij->i", q, E) / np.einsum("ij,ij->i", E, E)
            q = q - t[:, None] * E
            beta = np.stack([1 - t, t], axis=1)
        g[p], w[p] = np.linalg.norm(q, axis=1), _on_corners(k, beta, C.shape[2])
    return g, w


def _feature_groups(feature: np.ndarray):
    """(p, k, m) for the pairs p on a vertex (m = 1) and those on an edge (m = 2), k (P, m) the
    feature's corners: the pairs whose gap is not their facet's plane's."""
    vertex = feature[:, 0] == feature[:, 1]
    for pick, m in ((vertex & (feature[:, 0] != PLANE), 1), (~vertex, 2)):
        p = np.flatnonzero(pick)
        if len(p):
            yield p, feature[p, :m], m


def _on_corners(k: np.ndarray, beta: np.ndarray, d: int) -> np.ndarray:
    """(P, d): the foot's coordinates beta on a feature's corners k, as barycentric coordinates
    on the facet's d corners (zero off the feature)."""
    w = np.zeros((len(k), d))
    np.put_along_axis(w, k, beta, axis=1)
    return w


@dataclass
class SurfacePairs:
    """The active pairs of one surface at a state: slave node, its facet's corners (P, d), gap,
    the foot point's barycentric coordinates (positions in the surface's order), the facet's
    feature the gap is measured to (P, 2; :func:`closest_features`' codes), the pair's weight in
    the node's energy (P,: +1 a facet, -1 an edge two of its facets share, 1 - m + e a vertex,
    :func:`_overlaps`) and the cell of the surface it is (P, d: its nodes, sorted, padded with -1;
    all -1 for a node's only pair, :data:`ONLY`)."""

    slave: np.ndarray
    facet: np.ndarray
    gap: np.ndarray
    w: np.ndarray
    feature: np.ndarray
    coefficient: np.ndarray
    cell: np.ndarray

    def take(self, k) -> SurfacePairs:
        return SurfacePairs(*(getattr(self, f)[k] for f in FIELDS))

    @staticmethod
    def join(a: SurfacePairs, b: SurfacePairs) -> SurfacePairs:
        return SurfacePairs(*(np.concatenate([getattr(a, f), getattr(b, f)]) for f in FIELDS))

    @staticmethod
    def empty(d: int) -> SurfacePairs:
        return SurfacePairs(np.zeros(0, np.int64), np.zeros((0, d), np.int64), np.zeros(0), np.zeros((0, d)),
                            np.zeros((0, 2), np.int64), np.zeros(0), np.zeros((0, d), np.int64))

    def keys(self) -> np.ndarray:
        """(P, d + 1): the node and the cell, what a held pair is known by."""
        return np.concatenate([self.slave[:, None], self.cell], axis=1)


FIELDS = ("slave", "facet", "gap", "w", "feature", "coefficient", "cell")
#: the cell of a node's only pair: held by the node, whichever facet it is (smooth surface, or a
#: node behind a facet's plane)
ONLY = -1


def candidate_pairs(x: np.ndarray, facets: np.ndarray, reach, facing: tuple[np.ndarray, np.ndarray] | None = None,
                    node_reach=0.0) -> tuple[np.ndarray, np.ndarray]:
    """The facets j and nodes s (indices in x) whose centroid and node are within reach_j +
    node_reach_s: ``reach`` one for all facets or one per facet (F,), ``node_reach`` one for all
    nodes or one per node (N,), so that a facet a far Newton iterate stretched, or a node it moved
    far, widens its own search and not every one's (a stretched facet's radius once set the whole
    surface's reach: 27 million candidates and 12.7 GB, ``bench/README.md`` section 13a). The facets
    and the nodes are searched in classes of reach within a factor 2 of each other, each pair of
    classes by one k-d tree query at their largest reach, so the candidates grow as N log N. With
    ``facing`` (the nodes' and the facets' unit normals, ``unit_normals``) only those that may also
    face each other (n_s . n_j < FACING): the query is in the space of the positions and the
    normals times the class's reach, the node's normal against the facet's turned round, where a
    facing pair within the reach is within sqrt(3 + 2 FACING) of it and a node's neighbours along a
    smooth surface (normals alike, the most of the candidates otherwise) are further."""
    # here, not at the top: scipy.spatial takes about 0.15 s to import, and a scene without
    # self-contact never searches (bench/README.md section 12)
    from scipy.spatial import cKDTree

    reach = np.broadcast_to(np.asarray(reach, float), (len(facets),))
    node_reach = np.broadcast_to(np.asarray(node_reach, float), (len(x),))
    if not len(facets) or not len(x):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    centroids = x[facets].mean(axis=1)
    unit = max(float(reach.min()), 1e-12)  # below it, a node's own reach changes little
    facet_class = np.floor(np.log2(reach / unit)).astype(np.int64)
    node_class = np.floor(np.log2(1.0 + node_reach / unit)).astype(np.int64)
    found_j, found_s = [], []
    for cf in np.unique(facet_class):
        jj = np.flatnonzero(facet_class == cf)
        for cn in np.unique(node_class):
            ss = np.flatnonzero(node_class == cn)
            r = float(reach[jj].max() + node_reach[ss].max())
            c, xs = centroids[jj], x[ss]
            if facing is not None:
                n_node, n_facet = facing
                c, xs = np.hstack([c, -r * n_facet[jj]]), np.hstack([xs, r * n_node[ss]])
                r *= np.sqrt(3.0 + 2.0 * FACING)  # |n_s + n_j|^2 = 2 + 2 n_s . n_j < 2 + 2 FACING
            near = cKDTree(c).sparse_distance_matrix(cKDTree(xs), r, output_type="ndarray")
            found_j.append(jj[near["i"]])
            found_s.append(ss[near["j"]])
    return np.concatenate(found_j).astype(np.int64), np.concatenate(found_s).astype(np.int64)


def _radii(x: np.ndarray, facets: np.ndarray) -> np.ndarray:
    """(F,): each facet's radius, its corners' largest distance from its centroid."""
    C = x[facets]
    return np.linalg.norm(C - C.mean(axis=1)[:, None], axis=2).max(axis=1)


def unit_normals(x: np.ndarray, facets: np.ndarray, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """The nodes' normals (the normalised sum of their facets', 0 where that sum is) and the
    facets' unit normals, of the surface through x: what the facing test compares."""
    N = _normals(x[facets], sign)
    with np.errstate(invalid="ignore"):  # a facet of no area has no normal: 0, facing nothing
        n_facet = np.nan_to_num(N / np.linalg.norm(N, axis=1)[:, None])
    n_node = np.zeros_like(x)
    np.add.at(n_node, facets.ravel(), np.repeat(n_facet, facets.shape[1], axis=0))
    length = np.linalg.norm(n_node, axis=1)
    n_node[length > 0] /= length[length > 0, None]
    return n_node, n_facet


def find_pairs(x: np.ndarray, facets: np.ndarray, sign: float, depth: float, clearance: float,
               normals: np.ndarray | None = None) -> SurfacePairs:
    """The active pairs of the surface through the nodes ``x`` (N, d) with ``facets`` (F, d), node
    indices in x: every node against the facing facets that are not its own, within ``depth``
    behind and ``clearance`` in front: a node in front of them all on every one, with the edges
    and vertices they share, weighted (:func:`_overlaps`); a node behind one of their planes, and
    every node on the smooth surface, on the closest facet it is in front of, else the least
    penetrated, alone (module docstring; numpy and scipy only: the
    search is one k-d tree query of the facets' centroids against the nodes, so it grows as
    N log N). With the surface's nodal ``normals`` (3D, the smooth surface): the gap to each
    facet's curved patch through them (``model.smooth_surface``), where the node's closest point
    on it is on the facet, within XI_MARGIN."""
    C = x[facets]
    d = x.shape[1]
    # only a facet that faces the node: on a smooth surface the neighbours' normals are near
    # its own (the node's normal: the sum of its facets'), across a fold or a closing furrow
    # they are opposed (the V at the tip of a fold included); the search finds only such pairs
    n_node, n_facet = unit_normals(x, facets, sign)
    smooth = normals is not None
    if smooth:  # how far each facet's curved patch stands off its plane, at most
        bulge = patch_bulge(C, normals[facets])
    else:
        bulge = np.zeros(len(facets))
    reach = _radii(x, facets) + depth + bulge + 1e-9  # no node further is on its facet
    j, s = candidate_pairs(x, facets, reach, (n_node, n_facet))
    facing = np.einsum("ij,ij->i", n_node[s], n_facet[j]) < FACING
    j, s = j[facing], s[facing]
    # the cheap test first: off the facet's plane a little and beyond its edges
    r = x[s] - C[j, 0]
    g = np.einsum("ij,ij->i", r, n_facet[j])
    own = (facets[j] == s[:, None]).any(axis=1)  # never own facets
    candidates = (j, s, g, own)  # every facing facet, for the round-an-edge test below
    on = (g < clearance + bulge[j]) & (g > -depth - bulge[j]) & ~own
    j, s = j[on], s[on]
    if smooth:  # the patch's gap, where the closest point on it is the facet's
        feature = np.full((len(s), 2), PLANE, np.int64)
        g, w, found = closest_points(x[s], C[j], normals[facets[j]], sign)
        on = found & (g < clearance) & (g > -depth) & (w >= -XI_MARGIN).all(axis=1)
    else:
        # the distance to each facet's closest point (its inside, an edge or a vertex), never less
        # than the plane's gap: so the window is tested again
        feature = closest_features(x[s], C[j], sign)
        g, w = gaps(x[s], C[j], sign, feature) if len(s) else (np.zeros(0), np.zeros((0, d)))
        on = (g < clearance) & (g > -depth) & ((g > 0) | (w >= -XI_MARGIN).all(axis=1))
        on[on] = ~_round_an_edge(x, facets, j[on], s[on], g[on], w[on], candidates)
    j, s, g, w, feature = j[on], s[on], g[on], w[on], feature[on]
    pairs = SurfacePairs(s, facets[j], g, w, feature, np.ones(len(s)), np.sort(facets[j], axis=1))
    # one pair, its closest, for a node behind a facet's plane (where a distance is no longer
    # the surface's side) and on the smooth surface; every other node presses on every facet
    behind = np.zeros(len(x), bool)
    behind[s[g <= 0]] = True
    single = np.ones(len(s), bool) if smooth else behind[s]
    only = pairs.take(np.flatnonzero(single))
    if len(only.slave):  # in front of the surface first (the closest facet), else the least penetrated
        key = np.where(only.gap > 0, only.gap, clearance + np.abs(only.gap))
        k = np.lexsort((key, only.slave))
        only = only.take(k[np.r_[True, only.slave[k][1:] != only.slave[k][:-1]]])
        only.cell[:] = ONLY
    return SurfacePairs.join(only, _overlaps(x, sign, clearance, pairs.take(np.flatnonzero(~single))))


def _round_an_edge(x, facets, j, s, g, w, candidates) -> np.ndarray:
    """Which of the pairs (facet j, node s, gap g, foot w) put a node behind a facet's plane that
    is outside the surface: its foot beyond that facet's edges (within XI_MARGIN) and the node in
    front of a neighbouring facet (one sharing a corner with it) with its foot on that one. Round a
    convex edge or vertex the plane of a facet on one side passes under the other side's: on the
    size-10 full 3D body's tilted branch at tau 1.33 a lip node 0.67-0.83 um in front of the other
    lip's ridge facets was 0.66 um behind its flank facet's plane, and its pair pushed it out with
    66 times the clearance's force (docs/model.md section 9). ``candidates``: every facing (facet,
    node) pair the search found, with its plane gap and whether it is the node's own facet; searched
    only for the few suspects (this is on every residual's path)."""
    suspect = np.flatnonzero((g <= 0) & (w < 0).any(axis=1))
    if not len(suspect):
        return np.zeros(len(j), bool)
    cj, cs, cg, own = candidates
    mine = (cg > 0) & ~own & np.isin(cs, s[suspect])
    fj, fs = cj[mine], cs[mine]
    C = x[facets[fj]]
    on_facet = (_barycentric(x[fs] - C[:, 0], C) >= 0).all(axis=1)
    fj, fs = fj[on_facet], fs[on_facet]
    out = np.zeros(len(j), bool)
    for p in suspect:  # few: nodes beside a convex edge of the other surface
        near = fj[fs == s[p]]
        if len(near) and np.isin(facets[near], facets[j[p]]).any():
            out[p] = True
    return out


def _overlaps(x: np.ndarray, sign: float, clearance: float, faces: SurfacePairs) -> SurfacePairs:
    """``faces`` (each node against every facet within the clearance in front of it, the distance
    to each one's closest point) with the edges two of a node's facets share (weight -1) and their
    vertices (weight 1 - m + e, m of the node's facets and e of those edges round the vertex),
    each within the clearance, at the distance to its closest point: with these weights a node's
    energy sum_c w_c k_s e(g_c) (``penalty_law``) is the integral over r of the Euler characteristic of the
    part of the surface within r of the node (the nerve of its facets' parts, module docstring),
    so it counts a flat surface or a convex ridge once, whatever facet, edge or vertex is closest,
    and the two walls of a valley twice, each as a plane: C1 where the closest facet changes, which
    the single closest pair was not across a valley's bisector."""
    P, d = faces.facet.shape
    if not P:
        return faces
    n = np.int64(len(x))
    s = faces.slave.astype(np.int64)
    parts = [faces]
    shared_ends = np.zeros(0, np.int64)  # (node, vertex) keys of the shared edges' ends
    if d == 3:
        local = np.array([(0, 1), (1, 2), (2, 0)])
        ends = np.sort(faces.facet[:, local], axis=2).reshape(-1, 2)  # (3 P, 2): each facet's edges
        keys = (np.repeat(s, 3) * n + ends[:, 0]) * n + ends[:, 1]
        _, first, count = np.unique(keys, return_index=True, return_counts=True)
        i = first[count == 2]  # one of the two facets of each shared edge
        p, e = i // 3, i % 3
        a, b = local[e, 0], local[e, 1]
        corners = x[faces.facet[p]]
        A, B = corners[np.arange(len(p)), a], corners[np.arange(len(p)), b]
        t = np.einsum("ij,ij->i", x[s[p]] - A, B - A) / np.einsum("ij,ij->i", B - A, B - A)
        feature = np.where((t <= 0)[:, None], np.stack([a, a], 1),
                           np.where((t >= 1)[:, None], np.stack([b, b], 1), np.stack([a, b], 1)))
        cell = np.concatenate([ends[i], np.full((len(i), 1), -1)], axis=1)
        parts.append(_cells(x, sign, clearance, s[p], faces.facet[p], feature, -1.0, cell))
        shared_ends = np.concatenate([s[p] * n + ends[i, 0], s[p] * n + ends[i, 1]])
    keys = np.repeat(s, d) * n + faces.facet.ravel()
    vertex, first, m = np.unique(keys, return_index=True, return_counts=True)
    e = np.zeros(len(vertex))
    np.add.at(e, np.searchsorted(vertex, shared_ends), 1.0)
    weight = 1.0 - m + e
    i = first[weight != 0]
    p, k = i // d, i % d
    cell = np.concatenate([faces.facet[p, k][:, None], np.full((len(i), d - 1), -1)], axis=1)
    parts.append(_cells(x, sign, clearance, s[p], faces.facet[p], np.stack([k, k], 1), weight[weight != 0],
                        cell))
    out = parts[0]
    for part in parts[1:]:
        out = SurfacePairs.join(out, part)
    return out


def _cells(x, sign, clearance, slave, facet, feature, weight, cell) -> SurfacePairs:
    """The pairs of nodes ``slave`` with a feature of their ``facet``, those within the clearance."""
    if not len(slave):
        return SurfacePairs.empty(x.shape[1])
    g, w = gaps(x[slave], x[facet], sign, feature)
    on = g < clearance
    weight = np.broadcast_to(np.asarray(weight, float), (len(slave),))
    return SurfacePairs(slave[on], facet[on], g[on], w[on], feature[on], weight[on].copy(), cell[on])


def _gaps(xs: np.ndarray, C: np.ndarray, sign: float) -> np.ndarray:
    """g (P,) of nodes xs (P, d) against facets of corners C (P, d, d)."""
    N = _normals(C, sign)
    return np.einsum("ij,ij->i", xs - C[:, 0], N) / np.linalg.norm(N, axis=1)


#: the step limit's search is split into sub-moves once a Newton step moves a node further than
#: this many times the single search's reach (facet radius plus depth) over two: below it one search
#: of reach r + depth + 3 |dx| finds fewer candidates than K searches of reach r + depth + 3 |dx| / K
SUB_MOVES_FROM = 8
#: a Newton step that moves a node further than this many sub-moves reach is first shortened to
#: that (a far iterate's step, |R| 3e6: 2e4 sub-moves' searches kept the coarse full 3D body's step
#: limit busy for minutes)
SUB_MOVES_AT_MOST = 64


def crossing_candidates(x0: np.ndarray, dx: np.ndarray, facets: np.ndarray, depth: float,
                         facing: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The facets j and nodes s that may meet during the move from x0 by dx: every pair whose node
    comes within a facet's radius plus ``depth`` of its centroid at some share t of the move.

    A node s moves by m_s = |dx_s|; facet j's corners by at most m_j, so its centroid by at most m_j
    and its radius changes by at most 2 m_j: one search at the start with facet reach r_j + depth +
    3 m_j and node reach m_s (``candidate_pairs``) finds them all, but its candidates grow with m^2
    (an early Newton iterate moves nodes tens of um: 6.8 GB on the 2.25 um graded full 3D body,
    docs/model.md section 9). Far moves are cut into K sub-moves of at most (r + depth) / 2 each,
    searched at each sub-move's start with the reaches of its own moves, m / K, so that the
    candidates grow with m. Only pairs that may face each other at x0 (``facing``, their normals
    there: ``candidate_pairs``)."""
    n = len(x0)
    keys = np.zeros(0, np.int64)
    for _, j, s in _sub_move_candidates(x0, dx, facets, depth, facing):
        keys = np.union1d(keys, j.astype(np.int64) * n + s)  # each pair once: memory as the candidates'
    return keys // n, keys % n


def _sub_move_candidates(x0: np.ndarray, dx: np.ndarray, facets: np.ndarray, depth: float,
                         facing: tuple[np.ndarray, np.ndarray]):
    """:func:`crossing_candidates` sub-move by sub-move, in order along the move: for each, the
    share of the move at its end and the pairs (j, s) within reach in it (a pair may be within
    reach in several). A pair not met in a sub-move or before is not within reach before the next
    begins, so it cannot meet before then."""
    node_move = np.sqrt((dx ** 2).sum(axis=1))
    facet_move = node_move[facets].max(axis=1)
    move = float(node_move.max(initial=0.0))
    radii = _radii(x0, facets)
    base = float(radii.max(initial=0.0)) + depth
    K = int(np.ceil(2 * move / base - 1e-9)) if base > 0 else 1  # (a capped move: exactly SUB_MOVES_AT_MOST)
    if K <= SUB_MOVES_FROM:
        j, s = candidate_pairs(x0, facets, radii + depth + 3 * facet_move + 1e-9, facing, node_move)
        yield 1.0, j, s
        return
    for k in range(K):
        xk = x0 + (k / K) * dx
        j, s = candidate_pairs(xk, facets, _radii(xk, facets) + depth + 3 * facet_move / K + 1e-9, facing,
                               node_move / K)
        yield (k + 1) / K, j, s


def step_fraction(x0: np.ndarray, x1: np.ndarray, facets: np.ndarray, sign: float, depth: float,
                  clearance: float) -> float:
    """The largest fraction t in (0, 1] of the move from positions x0 to x1 (N, d) along which no
    node of the surface crosses a facing facet of it: a node in front of a facet (gap above the
    clearance) keeps at least SHARE_KEPT of its gap, a node in contact goes at most half its way
    to the contact's depth. The share is where the chord of the gap between the move's ends meets
    that floor, and counts only where the node's foot is then on the facet (within STEP_MARGIN).
    A move of a node further than SUB_MOVES_AT_MOST sub-moves (half the largest facet's radius plus
    the depth each) is shortened to that first."""
    dx = x1 - x0
    C0 = x0[facets]
    move = float(np.sqrt((dx ** 2).sum(axis=1)).max(initial=0.0))
    reach = SUB_MOVES_AT_MOST * (float(_radii(x0, facets).max(initial=0.0)) + depth) / 2
    cap = min(1.0, reach / move) if move > 0 else 1.0
    if cap < 1.0:  # at most SUB_MOVES_AT_MOST sub-moves' searches
        dx = cap * dx
        x1 = x0 + dx
    return cap * _step_share(x0, x1, dx, C0, facets, sign, depth, clearance)


def _step_share(x0, x1, dx, C0, facets, sign, depth, clearance) -> float:
    """:func:`step_fraction` of a move that needs at most SUB_MOVES_AT_MOST sub-moves: each
    sub-move's pairs in order along the move, until a pair meets its floor before the next
    sub-move begins (a far Newton iterate's move meets one in its first few: the later sub-moves'
    searches, each of the whole surface, are not made). A pair within reach in several sub-moves
    is tested in each, which costs less than keeping their union (sorting the pairs met so far
    again at every sub-move took most of a far move's limit). A pair's share is its gap's chord
    over the whole move, as before; a pair first found in a later sub-move whose chord would put
    its meeting earlier than that sub-move (the chord is not the gap along the move) is no longer
    taken: it was not within reach there."""
    # only a facet that faces the node at the start (as find_pairs)
    n_node, n0 = unit_normals(x0, facets, sign)
    share = math.inf
    for end, j, s in _sub_move_candidates(x0, dx, facets, depth, (n_node, n0)):
        share = min(share, _met_share(x0, x1, dx, C0, facets, sign, depth, clearance, n_node, n0, j, s))
        if share <= end:
            break
    return min(share, 1.0)


def _met_share(x0, x1, dx, C0, facets, sign, depth, clearance, n_node, n0, j, s) -> float:
    """The least share of the move at which a candidate pair (j, s) meets its floor (inf: none)."""
    keep = ~(facets[j] == s[:, None]).any(axis=1) & (np.einsum("ij,ij->i", n_node[s], n0[j]) < FACING)
    j, s = j[keep], s[keep]
    g0 = _gaps(x0[s], C0[j], sign)
    g1 = _gaps(x1[s], x1[facets[j]], sign)
    floor = np.where(g0 > clearance, SHARE_KEPT * g0, 0.5 * (g0 - depth))
    cross = (g0 > -depth) & (g1 < floor)
    j, s, g0, g1, floor = j[cross], s[cross], g0[cross], g1[cross], floor[cross]
    if not len(s):
        return math.inf
    # where the gap reaches its floor, between its ends: the gap along a straight move is a ratio
    # of polynomials in t, and a Newton step near contact is short against the facets, so the
    # chord serves (a step ended below the floor is shortened again at the next iteration)
    t = (g0 - floor) / (g0 - g1)
    xs, C = x0[s] + t[:, None] * dx[s], C0[j] + t[:, None, None] * dx[facets[j]]
    N = _normals(C, sign)
    n = N / np.linalg.norm(N, axis=1)[:, None]
    r = xs - C[:, 0]
    w = _barycentric(r - np.einsum("ij,ij->i", r, n)[:, None] * n, C)
    on = (w >= -STEP_MARGIN).all(axis=1)
    return float(t[on].min()) if on.any() else math.inf


def _rows(rows: np.ndarray, table: np.ndarray) -> np.ndarray:
    """The index in ``table`` of each of ``rows`` (both (P, L) integers), -1 where it is not there."""
    if not len(table):
        return np.full(len(rows), -1, np.int64)
    _, inverse = np.unique(np.concatenate([table, rows]), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    at = np.full(inverse.max() + 1, -1, np.int64)
    at[inverse[:len(table)][::-1]] = np.arange(len(table))[::-1]  # the first of equal rows
    return at[inverse[len(table):]]


class SurfaceSelfContact:
    """One surface's self-contact: its nodes (in order round the section in 2D), its facets,
    the nodes' weights and their place in the displacement's dofs, on every rank."""

    def __init__(self, u: fem.Function, probe, weights_local: np.ndarray, locked_local: np.ndarray,
                 triangles: np.ndarray | None, closed: bool, outward: float, stiffness: float, depth: float | None,
                 half_layer: float, clearance: float, smooth: bool = False, edge_pairs: bool = False):
        V = u.function_space
        comm = V.mesh.comm
        self.bs = dim = V.dofmap.index_map_bs
        self.probe = probe
        self.surface = probe.surface
        local_nodes = probe.nodes
        ranks = np.concatenate(comm.allgather(np.full(len(local_nodes), comm.rank, dtype=np.int32)))
        # 2D: round the section, by circumferential index (the segments join neighbours)
        order = np.argsort(probe.structure[:, 0], kind="stable") if dim == 2 else np.arange(len(ranks))
        self.order = order
        self.X = probe.X[order][:, :dim]
        self.global_node = probe.global_node[order]
        self.owned = (ranks == comm.rank)[order]
        self.local_node = np.full(len(order), -1, dtype=np.int64)
        self.local_node[self.owned] = np.concatenate(comm.allgather(local_nodes.astype(np.int64)))[order][self.owned]
        self.free = ~np.concatenate(comm.allgather(locked_local))[order]          # (N, d) components without a Dirichlet row
        self.spring = stiffness * np.concatenate(comm.allgather(weights_local))[order]  # k_s per node
        self.sign, self.clearance = outward, clearance
        n = len(order)
        if dim == 2:
            seg = np.arange(n if closed else n - 1)
            self.facets = np.stack([seg, (seg + 1) % n], axis=1)
        else:  # the probe's triangles, as positions in the surface (its order in 3D)
            self.facets = triangles
        if depth is None:  # half an element layer, at most DEPTH_SEGMENTS of the surface's facet edges
            edges = np.linalg.norm(self.X[self.facets[:, 1]] - self.X[self.facets[:, 0]], axis=1)
            depth = min(half_layer, DEPTH_SEGMENTS * float(np.median(edges)))
        self.depth = depth
        # 3D: the gap to the curved patches through the nodal normals (model.smooth_surface)
        self.smooth = smooth
        self.around = node_triangles(self.facets, n) if smooth else None
        self._patch_terms: tuple | None = None
        self._kept: tuple[np.ndarray, np.ndarray] | None = None  # the last state's pairs (slave, facet), smooth
        self._last: tuple[np.ndarray, SurfacePairs] | None = None
        self._held: SurfacePairs | None = None  # while held: every pair met in this solve, on its feature
        self.edge_pairs = edge_pairs  # 3D faceted: edges press on edges too (``edge_energy``)
        self._edge_terms: tuple | None = None  # the last state's edge-edge terms (x, terms)

    @property
    def reach(self) -> float:
        """um: the gap below which a node presses on a facet, where its penalty begins (``penalty_law``)."""
        return (1 + ONSET) * self.clearance

    def hold(self, on: bool) -> None:
        """``on``: from now on a node that the search finds in contact keeps every cell it meets, each
        on the feature (the facet's plane, an edge's line or a vertex) it was met with, until
        ``hold`` is called again (behind a plane, or on the smooth surface, the facet of its only
        pair); off: every state's pairs are its own. The distance to the closest point
        is C1 but not C2 where a node's foot crosses from a facet's inside to its edge or vertex: its
        Hessian jumps there by k_s (c - g) / g, the negative curvature of the distance to a point or
        a line, which outweighs the tissue's (the matrix gains negative pivots), and Newton cycles
        between the two sides (docs/model.md section 9). Held, the energy of a solve is a smooth
        function, whose exact gradient and Hessian these are."""
        self._held = SurfacePairs.empty(self.bs) if on else None
        self._last = None

    def pairs(self, x: np.ndarray) -> SurfacePairs:
        """The active pairs at positions x (the same on every rank); the last state's are kept, as
        the Newton matrix is asked for at the state of the residual before it. While held
        (:meth:`hold`), the nodes the search finds in contact, each with every cell it has met in
        this solve on the feature it was met with, those within the penalty's reach (:attr:`reach`,
        1.5 c) there."""
        if self._last is None or not np.array_equal(self._last[0], x):
            # the nodal normals of this state, once: the search, the kept and the held patches use them
            normals = nodal_normals(x, self.facets, self.sign) if self.smooth else None
            found = find_pairs(x, self.facets, self.sign, self.depth, self.reach, normals)
            if self.smooth:
                found = self._keep_patches(x, found, normals)
            held = self._held
            if held is not None and len(found.slave):
                # a pair is known by its node and its cell (a facet, an edge, a vertex; a node's
                # only pair by the node): those met first in this solve join the held ones
                k = _rows(found.keys(), held.keys())
                new = np.flatnonzero(k < 0)
                k[new] = len(held.slave) + np.arange(len(new))
                self._held = held = SurfacePairs.join(held, found.take(new))
                if self.smooth:  # one patch per node: the one it first pressed on
                    facet = held.facet[k]
                    g, w, ok = closest_points(x[found.slave], x[facet], normals[facet], self.sign)
                    # a cubic patch far beyond its facet is no surface: there the node moves on to the
                    # patch it presses on now, and holds that one
                    off = ~ok | (w < -HELD_REACH).any(axis=1)
                    if off.any():
                        held.facet[k[off]], held.gap[k[off]], held.w[k[off]] = (found.facet[off], found.gap[off],
                                                                              found.w[off])
                        facet = held.facet[k]
                        g[off], w[off] = found.gap[off], found.w[off]
                    on = g < self.reach
                    found = SurfacePairs(found.slave[on], facet[on], g[on], w[on], held.feature[k][on],
                                         found.coefficient[on], found.cell[on])
                else:
                    # every cell a node the search finds in contact has met in this solve, on the
                    # feature it was met with (a smooth energy: a node sliding from one facet onto the
                    # next keeps the first one's plane, and the next one's closest vertex or edge, as
                    # they were), those of its pairs' kind now (its only pair, if it is behind a plane)
                    only = np.unique(found.slave[found.cell[:, 0] == ONLY])
                    held_only = held.cell[:, 0] == ONLY
                    pick = np.flatnonzero(np.isin(held.slave, found.slave) & (np.isin(held.slave, only) == held_only))
                    terms = held.take(pick)
                    g, w = gaps(x[terms.slave], x[terms.facet], self.sign, terms.feature)
                    on = np.flatnonzero(g < self.reach)
                    found = terms.take(on)
                    found.gap, found.w = g[on], w[on]
            self._last = (x.copy(), found)
            if self.smooth:
                self._kept = (found.slave, found.facet)
        return self._last[1]

    def _keep_patches(self, x: np.ndarray, found: SurfacePairs, normals: np.ndarray) -> SurfacePairs:
        """``found`` with each node that pressed on a patch at the last state kept on it while its
        closest point is still on that patch's facet (within XI_MARGIN) and it is in the window:
        the patches meet along an edge at an angle (their surface is tangent-continuous only at
        the nodes), so near an edge a node's closest point is on both, and the nearer one's force
        differs from the other's by that angle; a choice that flips between them at every search
        is a residual that never settles (docs/model.md section 9)."""
        if self._kept is None or not len(found.slave) or not len(self._kept[0]):
            return found
        slave, facet = self._kept
        order = np.argsort(slave)
        at = np.searchsorted(slave[order], found.slave).clip(0, len(slave) - 1)
        p = np.flatnonzero(slave[order][at] == found.slave)
        before = facet[order][at[p]]
        moved = ~(np.sort(before, axis=1) == np.sort(found.facet[p], axis=1)).all(axis=1)
        p, before = p[moved], before[moved]
        if not len(p):
            return found
        g, w, ok = closest_points(x[found.slave[p]], x[before], normals[before], self.sign)
        keep = ok & (g < self.reach) & (g > -self.depth) & (w >= -XI_MARGIN).all(axis=1)
        p = p[keep]
        facet_, gap, w_ = found.facet.copy(), found.gap.copy(), found.w.copy()
        facet_[p], gap[p], w_[p] = before[keep], g[keep], w[keep]
        return SurfacePairs(found.slave, facet_, gap, w_, found.feature, found.coefficient, found.cell)

    def _terms(self, x: np.ndarray, found: SurfacePairs):
        """The pairs that touch an owned node: the nodes each one's gap depends on (P, L: the node,
        its facet's corners and, on the smooth surface, the other nodes of the corners' facets),
        gap, G, H and the pair's stiffness (its node's k_s times its weight)."""
        if self.smooth:  # the residual's and the matrix's at the same state: the patches' terms once
            cached = self._patch_terms
            if cached is None or cached[1] is not found or not np.array_equal(cached[0], x):
                st, g, _, G, H = patch_terms(x, found.slave, found.facet, self.facets, self.around, self.sign)
                mine = self.owned[st].any(axis=1)
                self._patch_terms = cached = (x.copy(), found, (st[mine], g[mine], G[mine], H[mine],
                                                                self.spring[st[mine, 0]]))
            return cached[2]
        nodes = np.concatenate([found.slave[:, None], found.facet], axis=1)
        mine = self.owned[nodes].any(axis=1)
        nodes = nodes[mine]
        g, _, G, H = pair_terms(x[nodes[:, 0]], x[nodes[:, 1:]], self.sign, found.feature[mine])
        return nodes, g, G, H, self.spring[nodes[:, 0]] * found.coefficient[mine]

    def edge_terms(self, x: np.ndarray):
        """The edge-edge terms at positions x that touch an owned node (``self_contact.edges``):
        their nodes (P, 4: the ends of the two edges), gaps, and the energy (P,), its gradient
        (P, 12) and Hessian (P, 12, 12), each the pair's spring (the mean of its four nodes' k_s) times
        ``edge_energy``'s. Two edges are tested where they face each other (their normals, the
        sums of their triangles', further apart than 90 deg), share no node and come within the
        reach; the same at the residual and the matrix of a state."""
        cached = self._edge_terms
        if cached is not None and np.array_equal(cached[0], x):
            return cached[1]
        crossings = self.probe.crossings
        e, f = crossings.near_edges(x, self.reach)
        _, n_facet = unit_normals(x, self.facets, self.sign)
        n_edge = np.zeros((len(crossings.edges), 3))
        np.add.at(n_edge, crossings.triangle_edges.ravel(), np.repeat(n_facet, 3, axis=0))
        n_edge /= np.maximum(np.linalg.norm(n_edge, axis=1), 1e-300)[:, None]
        nodes = np.concatenate([crossings.edges[e], crossings.edges[f]], axis=1)
        keep = np.einsum("ij,ij->i", n_edge[e], n_edge[f]) < FACING
        keep &= segment_distances(*(x[nodes[:, k]] for k in range(4))) < self.reach
        keep &= self.owned[nodes].any(axis=1)
        nodes, f = nodes[keep], f[keep]
        g, jet = edge_energy(*(x[nodes[:, k]] for k in range(4)), n_edge[f], self.clearance)
        on = np.flatnonzero(jet.v[:, 0] != 0.0)
        k = self.spring[nodes[on]].mean(axis=1)
        terms = (nodes[on], g[on], k * jet.v[on, 0], k[:, None] * jet.d[on, 0], k[:, None, None] * jet.h[on, 0])
        self._edge_terms = (x.copy(), terms)
        return terms

    def add_residual(self, x: np.ndarray, b: np.ndarray) -> SurfacePairs:
        found = self.pairs(x)
        d = self.bs
        if len(found.slave):
            nodes, g, G, _, k = self._terms(x, found)
            force = (k * penalty_law(g, self.clearance)[1])[:, None, None] * G.reshape(len(g), nodes.shape[1], d)
            self._add_forces(b, nodes, force)
        if self.edge_pairs:
            nodes, _, _, gradient, _ = self.edge_terms(x)
            self._add_forces(b, nodes, gradient.reshape(len(nodes), 4, d))
        return found

    def _add_forces(self, b: np.ndarray, nodes: np.ndarray, force: np.ndarray) -> None:
        """Add the forces (P, L, d) at the terms' nodes (P, L) to the owned rows of b (not to a
        Dirichlet component)."""
        force = force * self.free[nodes]
        owned = self.owned[nodes]
        np.add.at(b.reshape(-1, self.bs), self.local_node[nodes[owned]], force[owned])

    def add_jacobian(self, x: np.ndarray, K) -> int:
        found = self.pairs(x)
        added = 0
        if len(found.slave):
            nodes, g, G, H, k = self._terms(x, found)
            _, slope, stiffness = penalty_law(g, self.clearance)
            blocks = k[:, None, None] * (stiffness[:, None, None] * G[:, :, None] * G[:, None, :]
                                         + slope[:, None, None] * H)
            added += self._add_blocks(K, nodes, blocks)
        if self.edge_pairs:
            nodes, _, _, _, hessian = self.edge_terms(x)
            added += self._add_blocks(K, nodes, hessian)
        return added

    def _add_blocks(self, K, nodes: np.ndarray, blocks: np.ndarray) -> int:
        """Add the terms' Hessians (P, L d, L d) over their nodes (P, L) to the owned rows of K
        (not at a Dirichlet component): the number of block rows added."""
        d = self.bs
        mask = self.free[nodes].reshape(len(nodes), nodes.shape[1] * d).astype(float)
        blocks = blocks * (mask[:, :, None] * mask[:, None, :])
        added = 0
        add = PETSc.InsertMode.ADD_VALUES
        for nodes_p, block in zip(nodes, blocks):
            cols = self.global_node[nodes_p].astype(PETSc.IntType)
            owned = self.owned[nodes_p]
            if owned.all():  # the usual case: the pair's block rows at once
                K.setValuesBlocked(cols, cols, block.ravel(), addv=add)
                added += len(nodes_p)
                continue
            for r in np.flatnonzero(owned):  # each rank adds the rows it owns, and no other
                K.setValuesBlocked(cols[r: r + 1], cols, block[d * r: d * r + d, :].ravel(), addv=add)
                added += 1
        return added


class SelfContact:
    """The self-contact of the surfaces a scene asks for (an energy term of the bordered
    problem: :class:`~vfurrow_fenicsx.solver.reduction.EnergyTerm`)."""

    def __init__(self, sim, bcs, surfaces: list[str], penalty: float, depth: float | None, clearance: float,
                 shape: str = "faceted", edges: bool = False):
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
            probe = sim.probe(name)
            weights = sim.surface_weights(name, probe.nodes)
            if geo.dimension == 2:
                # the nodes run counterclockwise (circumferential index from the ventral midline
                # towards +x): the right-hand normal points out of the ring, out of the tissue
                # apically, into the tissue's inside (the yolk) basally
                triangles, outward = None, 1.0 if name == "apical" else -1.0
            else:  # each triangle turned out of its cell: out of the tissue on both surfaces
                triangles, outward = probe.triangles, 1.0
            self.surfaces.append(SurfaceSelfContact(sim.u, probe, weights, locked[probe.nodes], triangles, full,
                                                    outward, stiffness, depth,
                                                    geo.thickness / (2 * sim.scene.mesh.layers), clearance,
                                                    shape == "smooth", edges and geo.dimension == 3))
        self.thickness = geo.thickness
        self.clearance = clearance
        self.comm = sim.comm
        self.pairs: dict[str, SurfacePairs] = {}
        self._allowed = False

    def hold(self, on: bool) -> None:
        """Hold each node's pair on its facet and feature from its first residual on (``on``), or
        pick the closest pairs at every state again (:meth:`SurfaceSelfContact.hold`)."""
        for surface in self.surfaces:
            surface.hold(on)

    def _positions(self, surface: SurfaceSelfContact) -> np.ndarray:
        return surface.X + surface.probe.displacement()[surface.order, :surface.bs]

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

    def admissible(self, u, start: np.ndarray) -> bool:
        """Whether no node passed through its surface during the solve from the displacement
        ``start`` (u's values when it began): a node now behind a facing facet by more than the
        contact's depth (and less than the thickness), where the penalty no longer sees it, that
        was not that far behind it at the start (a Newton iterate that jumped the contact). A
        node that was already behind it is the body's own fold (the wall of a furrow behind its
        lip), not a crossing."""
        for c in self.surfaces:
            behind = find_pairs(self._positions(c), c.facets, c.sign, self.thickness, -c.depth)
            if not len(behind.slave):
                continue
            x0 = c.X + c.probe.displacement(start)[c.order, :c.bs]
            g0, _, _, _ = pair_terms(x0[behind.slave], x0[behind.facet], c.sign)
            if np.any(g0 > -c.depth):
                return False
        return True

    def settled(self, before: np.ndarray, after: np.ndarray) -> bool:
        """Whether a held solve moved the displacement (u's local values ``before`` and ``after``) by
        less than SETTLED of the clearance anywhere: the pairs' features picked afresh then changed
        at a state within that of the one the solve found (the energy is C1 where they change, its
        Hessian is not: a node resting where its closest feature changes, as the mirror-symmetric
        lips of a full body do vertex on vertex, moves the choice and the state back and forth by
        up to 1.6e-4 um (1.8e-4 um with the penalty's onset at tau 1.4625 on the default mesh),
        while its residual, the contact's stiffness times that, stays above the tolerance;
        bench/README.md section 13a)."""
        move = float(np.abs(after - before).max(initial=0.0))
        return self.comm.allreduce(move, op=MPI.MAX) < SETTLED * self.clearance

    def step_fraction(self, start: np.ndarray, trial: np.ndarray) -> float:
        """The largest fraction of the move from the displacement ``start`` to ``trial`` (u's local
        values at a Newton step's two ends) along which no surface passes through itself."""
        t = 1.0
        for c in self.surfaces:
            x0, x1 = (c.X + c.probe.displacement(v)[c.order, :c.bs] for v in (start, trial))
            # the facets' planes on the smooth surface too: the patches' gaps made each Newton
            # iterate's limit seconds and its steps no better (docs/model.md section 9)
            t = min(t, step_fraction(x0, x1, c.facets, c.sign, c.depth, c.clearance))
        return t

    @property
    def reach(self) -> float:
        """um: the gap below which a node presses on its surface (:attr:`SurfaceSelfContact.reach`,
        one clearance for all): a full body's flanks this close have closed (``model.furrow``)."""
        return self.surfaces[0].reach

    def counts(self) -> int:
        """The nodes pressed on their own surface, over the surfaces (the same on every rank)."""
        return sum(len(np.unique(p.slave)) for p in self.pairs.values())

    def max_penetration(self) -> float:
        """um: how far the deepest active pair's node is past the surface it presses on (negative
        while the clearance keeps it off; NaN with no pair)."""
        return max((float(-p.gap.min()) for p in self.pairs.values() if len(p.gap)), default=float("nan"))
