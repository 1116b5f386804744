"""The smooth contact surface of a 3D self-contact (``self_contact.shape: smooth``).

Owns the curved triangle through each surface triangle's three corners and their nodal normals,
and a node's gap to it with the gap's exact gradient and Hessian in the positions of every node
the gap depends on: the node, the triangle's corners and the corners' neighbours, whose facets
make the nodal normals. The patch is the cubic point-normal (PN) triangle (Vlachos, Peters, Boyd
and Mitchell, I3D 2001): its edge control points are the corners' thirds projected onto the
corner's tangent plane, so the patch passes through the corners with the nodal normal there (the
surface is tangent-continuous at every node, position-continuous along the edges, whose curve
depends on the edge's two nodes only), and its curvature is that of the nodal normals' turn over
an edge, some um, not 1/g of a faceted surface's edge (docs/model.md section 9). The nodal
normal is the area-weighted mean of the node's facets' normals, S / |S|, S the sum of their
unnormalised normals. Everything is a polynomial of the positions but the normalisations, so a
second-order forward derivative (``model.jets``) carries the value, the gradient and the Hessian.

The gap of a node x_s to a patch x(u) (u = (u_1, u_2), u_0 = 1 - u_1 - u_2 its barycentric
coordinates, extended beyond the triangle as the same polynomial) is g = (x_s - x(u*)) . nu(u*),
u* the closest point (f = |x_s - x(u)|^2 / 2 stationary in u, found by Newton from the foot on
the flat triangle), nu the patch's outward unit normal. At u* the gap is stationary in u
(x_s - x = g nu, and nu . d nu = 0), so dg/dz = g_z at fixed u, and d2g/dz2 = g_zz + g_zu u_z
with u_z = -f_uu^-1 f_uz (z the stencil's positions): tested against finite differences."""

from __future__ import annotations

import numpy as np

from .jets import Jet, cross, dot, unit

#: the closest point's Newton iterations at most, and its step (in u) at most per iteration
CLOSEST_ITERATIONS = 30
CLOSEST_STEP = 0.5


#: the cubic patch's control points by their exponents of (u_0, u_1, u_2), and the multinomial weights
_CUBIC = [(3, 0, 0), (0, 3, 0), (0, 0, 3), (2, 1, 0), (1, 2, 0), (0, 2, 1), (0, 1, 2), (1, 0, 2), (2, 0, 1),
          (1, 1, 1)]
_QUADRATIC = [(2, 0, 0), (0, 2, 0), (0, 0, 2), (1, 1, 0), (0, 1, 1), (1, 0, 1)]


def _factorial_weight(a) -> float:
    f = [1, 1, 2, 6]
    return f[sum(a)] / (f[a[0]] * f[a[1]] * f[a[2]])


def _control_points(P: list[Jet], N: list[Jet]) -> dict:
    """The PN triangle's ten control points from its corners P and unit nodal normals N."""
    b = {(3, 0, 0): P[0], (0, 3, 0): P[1], (0, 0, 3): P[2]}
    for i in range(3):
        for j in range(3):
            if i != j:
                e = [0, 0, 0]
                e[i], e[j] = 2, 1
                b[tuple(e)] = (P[i] * 2.0 + P[j] - dot(P[j] - P[i], N[i]) * N[i]) * (1 / 3)
    E = sum((b[e] for e in _CUBIC[3:9]), start=b[_CUBIC[3]] * 0.0) * (1 / 6)
    b[(1, 1, 1)] = E * 1.5 - (P[0] + P[1] + P[2]) * (0.5 / 3)
    return b


def _monomial(u: list[Jet], a) -> Jet | float:
    out = 1.0
    for k in range(3):
        for _ in range(a[k]):
            out = u[k] * out
    return out


def _patch(b: dict, u1: Jet, u2: Jet):
    """x(u) and its tangents dx/du_1, dx/du_2 (u_0 = 1 - u_1 - u_2)."""
    u = [1.0 - u1 - u2, u1, u2]
    x = sum(b[a] * (_monomial(u, a) * _factorial_weight(a)) for a in _CUBIC)
    tangents = []
    for i in (1, 2):
        t = None
        for a in _QUADRATIC:
            hi, lo = list(a), list(a)
            hi[i] += 1
            lo[0] += 1
            term = (b[tuple(hi)] - b[tuple(lo)]) * (_monomial(u, a) * (3 * _factorial_weight(a)))
            t = term if t is None else t + term
        tangents.append(t)
    return x, tangents[0], tangents[1]


def nodal_normals(x: np.ndarray, facets: np.ndarray, sign: float) -> np.ndarray:
    """(N, 3): each node's unit normal, the area-weighted mean of its facets' outward normals."""
    C = x[facets]
    N = sign * np.cross(C[:, 1] - C[:, 0], C[:, 2] - C[:, 0])
    S = np.zeros_like(x)
    np.add.at(S, facets.ravel(), np.repeat(N, 3, axis=0))
    size = np.linalg.norm(S, axis=1)[:, None]
    return np.divide(S, size, out=np.zeros_like(S), where=size > 0)  # a node of no facet: none


def patch_bulge(C: np.ndarray, Nc: np.ndarray) -> np.ndarray:
    """(F,): a bound on how far each patch (corners C, (F, 3, 3), unit nodal normals Nc) stands
    off its flat triangle's plane over the triangle: the control net's (a Bezier patch lies in
    its hull), whose edge points are off by |(P_j - P_i) . N_i| / 3 and centre by 1.5 times their
    mean."""
    w = np.stack([np.abs(np.einsum("fd,fd->f", C[:, j] - C[:, i], Nc[:, i])) for i in range(3) for j in range(3)
                  if i != j], axis=1)
    return w.max(axis=1) / 2


def closest_points(xs: np.ndarray, C: np.ndarray, Nc: np.ndarray, sign: float):
    """g (P,), u (P, 3) and whether the closest point was found (P,), for nodes xs (P, 3) against the
    patches through corners C (P, 3, 3) with unit nodal normals Nc (P, 3, 3)."""
    P = len(xs)
    if not P:
        return np.zeros(0), np.zeros((0, 3)), np.zeros(0, bool)
    b = _control_points([Jet.constant(C[:, k], 2) for k in range(3)], [Jet.constant(Nc[:, k], 2) for k in range(3)])
    # from the foot on the flat triangle
    E = np.swapaxes(C[:, 1:] - C[:, :1], 1, 2)
    beta = np.linalg.solve(np.swapaxes(E, 1, 2) @ E, np.einsum("pdi,pd->pi", E, xs - C[:, 0])[..., None])[..., 0]
    found = np.zeros(P, bool)
    seeds = np.broadcast_to(np.eye(2), (P, 1, 2, 2))
    s = Jet.constant(xs, 2)
    live = np.arange(P)
    for _ in range(CLOSEST_ITERATIONS):
        bl = {a: Jet(c.v[live], c.d[live]) for a, c in b.items()}
        u1, u2 = Jet(beta[live, :1], seeds[live, :, 0]), Jet(beta[live, 1:], seeds[live, :, 1])
        q = Jet(s.v[live], s.d[live]) - _patch(bl, u1, u2)[0]
        f = dot(q, q) * 0.5
        F, K = f.d[:, 0], f.h[:, 0]
        det = K[:, 0, 0] * K[:, 1, 1] - K[:, 0, 1] * K[:, 1, 0]
        ok = (det > 0) & (K[:, 0, 0] > 0)
        step = np.where(ok[:, None], -np.linalg.solve(np.where(ok[:, None, None], K, np.eye(2)), F[..., None])[..., 0],
                        -F / np.maximum(np.abs(K).max(axis=(1, 2)), 1e-300)[:, None])
        big = np.linalg.norm(step, axis=1)
        step *= np.minimum(1.0, CLOSEST_STEP / np.maximum(big, 1e-300))[:, None]
        beta[live] += step
        # converged: the step at round-off against the patch's parameters
        done = ok & (big < 1e-13)
        found[live[done]] = True
        live = live[~done]
        if not len(live):
            break
    u1, u2 = Jet(beta[:, :1], seeds[:, :, 0]), Jet(beta[:, 1:], seeds[:, :, 1])
    x, t1, t2 = _patch(b, u1, u2)
    g = dot(s - x, unit(cross(t1, t2)) * sign).v[:, 0]
    u = np.concatenate([1 - beta.sum(axis=1, keepdims=True), beta], axis=1)
    return g, u, found


def node_triangles(facets: np.ndarray, n: int) -> np.ndarray:
    """(n, K): the triangles round each node, padded with -1."""
    count = np.bincount(facets.ravel(), minlength=n)
    out = np.full((n, max(int(count.max(initial=0)), 1)), -1, np.int64)
    order = np.argsort(facets.ravel(), kind="stable")
    node = facets.ravel()[order]
    first = np.r_[0, np.cumsum(count)[:-1]]
    out[node, np.arange(len(order)) - first[node]] = order // 3
    return out


def stencils(slave: np.ndarray, corners: np.ndarray, facets: np.ndarray, around: np.ndarray) -> np.ndarray:
    """(P, L): the nodes a patch gap depends on, the node and the facet's three corners first, then
    the other nodes of the corners' facets; padded with the node (whose repeats carry no terms)."""
    rows = []
    for s, c in zip(slave, corners):
        ring = facets[around[c][around[c] >= 0]].ravel()
        first = np.r_[s, c, ring]
        _, at = np.unique(first, return_index=True)
        rows.append(first[np.sort(at)])
    L = max((len(r) for r in rows), default=4)
    out = np.repeat(np.asarray(slave, np.int64)[:, None], L, axis=1)
    for p, r in enumerate(rows):
        out[p, :len(r)] = r
    return out


def patch_terms(x: np.ndarray, slave: np.ndarray, corners: np.ndarray, facets: np.ndarray, around: np.ndarray,
                sign: float):
    """For the nodes ``slave`` (P,) against the patches of the facets with ``corners`` (P, 3) of the
    surface through x (N, 3) (``facets`` its triangles, ``around`` :func:`node_triangles`): the
    stencil (P, L), g (P,), u (P, 3), G (P, 3 L) and H (P, 3 L, 3 L) of the gap (module docstring)."""
    P = len(slave)
    st = stencils(slave, corners, facets, around)
    L = st.shape[1]
    n = 3 * L + 2
    if not P:
        return st, np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3 * L)), np.zeros((0, 3 * L, 3 * L))
    normals = nodal_normals(x, facets, sign)
    _, u, _ = closest_points(x[slave], x[corners], normals[corners], sign)
    rows = np.arange(P)

    def position(node: np.ndarray) -> Jet:
        slot = np.argmax(st == node[:, None], axis=1)
        d = np.zeros((P, 3, n))
        for c in range(3):
            d[rows, c, 3 * slot + c] = 1.0
        return Jet(x[node], d)

    P3 = [position(corners[:, k]) for k in range(3)]
    N3 = []
    for k in range(3):
        tris = around[corners[:, k]]  # (P, K)
        S = None
        for t in range(tris.shape[1]):
            live = tris[:, t] >= 0
            tri = facets[np.where(live, tris[:, t], 0)]
            a, bb, c = (position(np.where(live, tri[:, i], corners[:, k])) for i in range(3))
            term = cross(bb - a, c - a) * (sign * live[:, None].astype(float))
            S = term if S is None else S + term
        N3.append(unit(S))
    e = np.zeros((P, 1, n))
    e1, e2 = e.copy(), e.copy()
    e1[:, 0, n - 2], e2[:, 0, n - 1] = 1.0, 1.0
    xp, t1, t2 = _patch(_control_points(P3, N3), Jet(u[:, 1:2], e1), Jet(u[:, 2:3], e2))
    q = position(slave) - xp
    g = dot(q, unit(cross(t1, t2)) * sign)
    f = dot(q, q) * 0.5
    m = 3 * L
    gz, gzz, gzu = g.d[:, 0, :m], g.h[:, 0, :m, :m], g.h[:, 0, :m, m:]
    uz = -np.linalg.solve(f.h[:, 0, m:, m:], f.h[:, 0, m:, :m])
    H = gzz + gzu @ uz
    return st, g.v[:, 0], u, gz, 0.5 * (H + np.swapaxes(H, 1, 2))
