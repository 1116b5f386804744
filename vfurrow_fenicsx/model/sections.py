"""Sections: material lines of the apical and basal surfaces, from the mesh's own structure.

This module owns the one definition of a material section, used by the observables
during a run and by the figures afterwards (numpy only, no dolfinx). Every node carries
the structured indices the mesh builder gave it (``meshing.STRUCTURE``: circumferential,
axial, level). A section of a surface is

- in 3D, the material line of the trunk at reference distance ``s`` from the posterior
  pole: the element of axial node lines around ``s`` is found from the lines' reference
  positions, and every circumferential line is interpolated inside it with the element's
  own 1D Lagrange basis (degree 1 or 2, nodes at equal parent spacing), at the parent
  coordinate where the reference z equals ``s``. That is the exact material line of the
  Q1/Q2 element along its edge, and it is a node line when ``s`` is one;
- in 2D, the whole ring surface.

Nodes are grouped and ordered by their integer indices only: no coordinate is rounded or
matched, so the section has the same points on every platform and rank count.

Also the geometry of sections and surfaces that needs no mesh: a curve's folds and crossings,
the area it encloses, and the distances of segments and of points from triangles
(``segment_closest``, ``segment_distances``, ``point_triangle_distances``: the closure test's,
``model.furrow``, and the contact's, ``model.self_contact``, ``model.crossings``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NOT_TRUNK = np.iinfo(np.int32).min
"""The axial index of pole-cap nodes (``meshing.STRUCTURE``): the caps have no axial lines."""


class SectionError(ValueError):
    """No material section at the requested place (a cap, or outside the body)."""


@dataclass
class Section:
    """A material section ordered by angle: circumferential index and current positions."""

    circ: np.ndarray     # (n,) int, 0 on the ventral midline, > 0 towards +x
    x: np.ndarray        # (n, 3) current positions (um)
    X: np.ndarray        # (n, 3) reference positions (um)
    mirrored: bool = False  # a quarter body's mirror image of the requested section


def _trunk_lines(X: np.ndarray, structure: np.ndarray, half_length: float):
    """The trunk's axial node lines of one surface's trunk nodes: their indices, each node's line
    and each line's reference distance from the posterior pole (one z per line: a surface of
    revolution)."""
    axial = structure[:, 1]
    lines = np.unique(axial)
    if len(lines) < 2:
        raise SectionError("the mesh has no trunk node lines")
    line_of = np.searchsorted(lines, axial)
    return lines, line_of, np.bincount(line_of, X[:, 2]) / np.bincount(line_of) + half_length


def _span(s_line: np.ndarray, half_length: float) -> tuple[float, float]:
    """From where to where (um from the posterior pole) a surface has sections; a quarter body,
    whose lines start at the middle, has the mirror images of the posterior ones too."""
    if s_line[0] > half_length * (1 - 1e-9):
        return 2 * half_length - s_line[-1], s_line[-1]
    return s_line[0], s_line[-1]


def trunk_span(X: np.ndarray, structure: np.ndarray, surface: str, half_length: float) -> tuple[float, float]:
    """The reference distances from the posterior pole (um) between which ``surface`` (3D) has
    material sections: its first and last trunk node lines. The basal trunk is the shorter where
    the outline's normal tilts towards the poles (the superellipse's blunt ends)."""
    on = (structure[:, 2] == surface_level(structure, surface)) & (structure[:, 1] != NOT_TRUNK)
    return _span(_trunk_lines(X[on], structure[on], half_length)[2], half_length)


def surface_level(structure: np.ndarray, surface: str) -> int:
    """The level index of the apical (0) or basal (largest) surface."""
    return 0 if surface == "apical" else int(structure[:, 2].max())


def material_section(X: np.ndarray, x: np.ndarray, structure: np.ndarray, surface: str,
                     s_ref: float, half_length: float, dimension: int, degree: int) -> Section:
    """The ``surface`` ('apical' or 'basal') section at ``s_ref`` um from the posterior pole.

    ``X``, ``x`` and ``structure`` are per node (any order, any subset that holds the whole
    surface: the gathered nodes of all ranks, or every node of solution.h5). In 2D ``s_ref``
    and ``half_length`` are ignored.
    """
    on = structure[:, 2] == surface_level(structure, surface)
    X, x, structure = X[on], x[on], structure[on]
    if dimension == 2:
        order = np.argsort(structure[:, 0], kind="stable")
        return Section(structure[order, 0], x[order], X[order])
    trunk = structure[:, 1] != NOT_TRUNK
    X, x, structure = X[trunk], x[trunk], structure[trunk]
    lines, line_of, s_line = _trunk_lines(X, structure, half_length)
    requested, tol = s_ref, 1e-9 * half_length
    # a quarter body holds the anterior half only: a posterior section is its mirror image
    mirrored = s_line[0] > half_length - tol and s_ref < half_length
    if mirrored:
        s_ref = 2 * half_length - s_ref
    if not s_line[0] - tol <= s_ref <= s_line[-1] + tol:
        start, end = _span(s_line, half_length)
        raise SectionError(f"no material section at {requested:g} um from the posterior pole "
                           f"(the trunk spans {start:g} to {end:g} um)")
    # elements along the axis: lines degree * e .. degree * (e + 1) of the trunk numbering
    first = lines[0]
    if (first % degree) or len(lines) % degree != 1 % degree or np.any(np.diff(lines) != 1):
        raise SectionError(f"trunk axial lines {lines[0]}..{lines[-1]} do not form whole degree-{degree} elements")
    n_elem = (len(lines) - 1) // degree
    bounds = s_line[::degree]
    e = int(np.clip(np.searchsorted(bounds, s_ref) - 1, 0, n_elem - 1))
    local = np.arange(e * degree, (e + 1) * degree + 1)  # positions in ``lines``
    t = _parent_coordinate(s_line[local], s_ref)
    weights = _lagrange(degree, t)
    circ_ref = None
    xs = np.zeros((0, 3))
    Xs = np.zeros((0, 3))
    for k, w in zip(local, weights):
        sel = np.flatnonzero(line_of == k)
        order = sel[np.argsort(structure[sel, 0], kind="stable")]
        circ = structure[order, 0]
        if circ_ref is None:
            circ_ref, xs, Xs = circ, np.zeros((len(order), 3)), np.zeros((len(order), 3))
        elif not np.array_equal(circ, circ_ref):
            raise SectionError(f"axial node lines {lines[local[0]]} and {lines[k]} hold different "
                               "circumferential lines (the mesh structure is inconsistent)")
        xs += w * x[order]
        Xs += w * X[order]
    if mirrored:
        xs[:, 2] *= -1
        Xs[:, 2] *= -1
    return Section(circ_ref, xs, Xs, mirrored)


def _lagrange(degree: int, t: float) -> np.ndarray:
    """Values at t of the 1D Lagrange basis on degree + 1 equally spaced nodes of [0, 1]."""
    nodes = np.linspace(0.0, 1.0, degree + 1)
    out = np.ones(degree + 1)
    for i in range(degree + 1):
        for j in range(degree + 1):
            if i != j:
                out[i] *= (t - nodes[j]) / (nodes[i] - nodes[j])
    return out


def _parent_coordinate(s_nodes: np.ndarray, s: float) -> float:
    """t in [0, 1] with sum_k s_k l_k(t) = s (Newton from the linear guess; s is monotone in t)."""
    degree = len(s_nodes) - 1
    t = float(np.clip((s - s_nodes[0]) / (s_nodes[-1] - s_nodes[0]), 0.0, 1.0))
    if degree == 1:
        return t
    h = 1e-7
    for _ in range(50):
        f = float(_lagrange(degree, t) @ s_nodes) - s
        df = float((_lagrange(degree, t + h) - _lagrange(degree, t - h)) @ s_nodes) / (2 * h)
        step = f / df
        t = float(np.clip(t - step, 0.0, 1.0))
        if abs(step) < 1e-14:
            break
    return t


def closed_order(section: Section, mirror: bool) -> Section:
    """The section ordered by angle all the way round: with ``mirror`` (a half body) its
    image x -> -x is added, the points on the mirror plane (ventral and dorsal midline) once."""
    x, X, circ = section.x, section.X, section.circ
    if mirror:
        flip = np.array([-1.0, 1.0, 1.0])
        m = (circ != 0) & (circ != circ.max())
        x, X, circ = np.vstack([x, x[m] * flip]), np.vstack([X, X[m] * flip]), np.concatenate([circ, -circ[m]])
    k = np.argsort(circ, kind="stable")
    return Section(circ[k], x[k], X[k], section.mirrored)


def enclosed_area(section: Section, half: bool) -> float:
    """Area enclosed by a section curve (a half curve is closed along the mirror plane)."""
    px, py = section.x[:, 0], section.x[:, 1]
    area = 0.5 * abs(np.dot(px, np.roll(py, -1)) - np.dot(py, np.roll(px, -1)))
    return 2 * area if half else area


FOLD_ARC = 2.0
"""um of reference arc over which a section's turning is summed for its sharpest fold: a crease
that fine elements resolve over several short segments turns as much as one coarse corner does.
Where the segments are longer than this (one layer, size 2 or more) it is the turn at one vertex."""


@dataclass(frozen=True)
class Folds:
    """How much a closed section curve folds (:func:`folds`)."""

    kink: float       # deg: the largest turn within FOLD_ARC of reference arc (180: the curve doubles back)
    theta: float      # deg: where, as the reference angle from the ventral midline (NaN for no curve; a
                      # half body's on its own side, though its mirror image folds alike)
    crossings: int    # pairs of segments that cross: the curve passes through itself


def folds(section: Section, mirror: bool) -> Folds:
    """How much a closed section curve folds: its largest turn over any stretch of at most
    :data:`FOLD_ARC` of reference arc (the net signed turning of the segments there; 0 for a
    straight line, 180 where the curve doubles back on itself), where that is, and the number
    of pairs of its segments that cross (the curve passes through itself).

    Measured in the section's plane (x, y), on the closed curve of :func:`closed_order` (a half
    body's mirror image included, so a fold through the mirror plane counts too)."""
    c = closed_order(section, mirror)
    p, P = np.vstack([c.x[:, :2], c.x[:1, :2]]), np.vstack([c.X[:, :2], c.X[:1, :2]])
    d, D = np.diff(p, axis=0), np.diff(P, axis=0)
    keep = np.linalg.norm(d, axis=1) > 1e-12 * max(1.0, float(np.abs(p).max()))
    d, D, ends = d[keep], D[keep], P[1:][keep]
    n = len(d)
    if n < 3:
        return Folds(0.0, float("nan"), 0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.angle(np.exp(1j * (np.roll(heading, -1) - heading)))  # at vertex k, between segments k and k + 1
    # vertex k ends segment k; stretches of vertices i..j whose reference arc s_j - s_i <= FOLD_ARC
    s = np.cumsum(np.linalg.norm(D, axis=1))
    s2 = np.concatenate([s, s + s[-1]])
    C = np.concatenate([[0.0], np.cumsum(np.concatenate([turn, turn]))])
    i = np.arange(n)
    last = np.minimum(np.searchsorted(s2, s2[i] + FOLD_ARC * (1 + 1e-12), side="right") - 1, i + n - 1)
    best, at = np.abs(turn).copy(), i.copy()
    for m in range(1, int((last - i).max()) + 1):
        ok = i + m <= last
        net = np.where(ok, np.abs(C[i + m + 1] - C[i]), 0.0)
        better = net > best
        best[better], at[better] = net[better], ((i + (i + m)) // 2)[better] % n
    k = int(np.argmax(best))
    X = ends[at[k]]
    starts = np.cumsum(np.vstack([p[:1], d]), axis=0)[:-1]  # the segments' start points, after dropping repeats
    theta = float(np.degrees(np.arctan2(X[0], -X[1])))
    return Folds(float(np.degrees(best[k])), abs(theta) if mirror else theta, segment_crossings(starts, starts + d))


def segment_crossings(a: np.ndarray, b: np.ndarray) -> int:
    """Pairs of segments a_i b_i, a_j b_j (not neighbours on the closed curve) that properly cross."""
    n, count = len(a), 0
    for start in range(0, n, 256):  # blocks of rows: n^2 pairs without n^2 memory
        i = np.arange(start, min(n, start + 256))[:, None]
        j = np.arange(n)[None, :]
        pairs = (j > i + 1) & ~((i == 0) & (j == n - 1))
        p, r = a[i[:, 0]][:, None, :], (b - a)[i[:, 0]][:, None, :]
        q, s = a[None, :, :], (b - a)[None, :, :]
        denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
        qp = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / denom
            u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / denom
        hit = pairs & (np.abs(denom) > 1e-14) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        count += int(hit.sum())
    return count


def segment_closest(p1: np.ndarray, p2: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The parameters s, t in [0, 1] of the closest points p1 + s (p2 - p1), q1 + t (q2 - q1) of
    segments p1 p2 and q1 q2 (rows; a segment of no length is its point)."""
    d1, d2, r = p2 - p1, q2 - q1, p1 - q1
    a, e = np.einsum("ij,ij->i", d1, d1), np.einsum("ij,ij->i", d2, d2)
    b, c, f = np.einsum("ij,ij->i", d1, d2), np.einsum("ij,ij->i", d1, r), np.einsum("ij,ij->i", d2, r)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 1e-12 * a * e, np.clip((b * f - c * e) / den, 0.0, 1.0), 0.0)
        t = np.where(e > 0, (b * s + f) / e, 0.0)
        t_clipped = np.clip(t, 0.0, 1.0)
        s = np.where((t == t_clipped) | (a <= 0), s, np.clip((b * t_clipped - c) / a, 0.0, 1.0))
    return s, t_clipped


def segment_distances(p1: np.ndarray, p2: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """The distances between segments p1 p2 and q1 q2 (rows)."""
    s, t = segment_closest(p1, p2, q1, q2)
    return np.linalg.norm(p1 + s[:, None] * (p2 - p1) - (q1 + t[:, None] * (q2 - q1)), axis=1)


def point_triangle_distances(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The distances of points p from triangles a b c (rows, 3D): to the plane where the point's
    foot is inside the triangle, else to the nearest of its three edges (a triangle of no area
    is its edges)."""
    n = np.cross(b - a, c - a)
    nn = np.einsum("ij,ij->i", n, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        inside = np.ones(len(p), bool)
        for q, r in ((a, b), (b, c), (c, a)):  # the foot on the inner side of every edge
            inside &= np.einsum("ij,ij->i", np.cross(r - q, p - q), n) >= 0
        plane = np.abs(np.einsum("ij,ij->i", p - a, n)) / np.sqrt(nn)
    edges = np.min([segment_distances(p, p, q, r) for q, r in ((a, b), (b, c), (c, a))], axis=0)
    return np.where(inside & (nn > 0), plane, edges)
