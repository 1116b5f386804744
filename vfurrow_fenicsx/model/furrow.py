"""Furrow shape: h, g, h/g, closure and the cavity area of an apical section (numpy only).

Owns the definitions (docs/model.md, section 10): the section curve is the deformed apical
material line at the observed cross-section (``sections.material_section``); h, g and the
lips come from the continuous section, not from its nodes.

- With the membrane: h = -gap(midline); the lips are where the gap along the section
  crosses the detachment threshold (a parabola through three section points' gaps).
- Without it: the lips are the lowest points of the curve either side of the midline (the
  vertex of a parabola through the lowest point and its neighbours), h = y(midline) -
  y(lips). g is the distance between the two lips.
- furrow_closed: the two apical flanks of the section meet: in a half body a flank point
  reaches the mirror plane; in a full body the two flanks' curves come within ``reach`` of each
  other (a full body's apical self-contact keeps them its clearance apart, and presses within
  its reach; without it they meet where they cross), or, in 3D, a flank point comes that near
  the other flank's surface (:class:`FlankSurface`: a tilted furrow). One test of the section
  itself, whatever the body: a full 3D body's contact pairs elsewhere along the body do not
  close this section.
- cavity_area: the area the closed flanks enclose: a half body's with the mirror plane, a
  full body's between its two flanks, up to their outermost meeting.
- closure_gap: the flanks' least distance from the plane midway between them (a half body's
  mirror plane; half a full body's flanks' distance), whose zero furrow_closed tests (less half
  the reach): the function a closure sensitivity differentiates.

The membrane is any :class:`~.vitelline.Obstacle` (its ``project`` gives the gaps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .sections import NOT_TRUNK, Section, point_triangle_distances, segment_closest, segment_distances


@dataclass(frozen=True)
class FlankSurface:
    """A 3D full body's apical surface in the section's frame: its nodes' current positions
    (N, 3), its triangles (F, 3) and each node's structured (circumferential, axial) indices
    (N, 2), the section's own."""

    x: np.ndarray
    triangles: np.ndarray
    structure: np.ndarray


def furrow_shape(section: Section, membrane=None, tolerance: float = 0.0, reach: float = 0.0,
                 surface: FlankSurface | None = None) -> dict[str, float]:
    """h, g, h/g, closure and the cavity area of an apical section (docs/model.md, section 10);
    ``reach``: um, the distance at which a full body's flanks count as closed (its apical
    self-contact's reach, ``SelfContact.reach``; 0: where they meet); ``surface``: a 3D full
    body's apical surface, whose other flank a section point may meet off the section's curve (a
    tilted furrow). A half body's closure is its flank on the mirror plane.

    Without a membrane h is measured from the lips, the lowest points of the continuous
    curve either side of the midline; with one, h is the midline's distance below the
    membrane and g spans the two points where the continuous section leaves it.
    """
    sides = _sides(section)
    if membrane is not None:
        return _furrow_on_membrane(section, sides, membrane, tolerance, reach, surface)
    x = section.x
    y_mid = x[sides[0][0], 1]
    nodes = [_lowest_node(x, side) for side in sides]
    flanks = _Flanks(section, sides, [n + 1 for n in nodes], surface)
    closed = flanks.gap()[0] <= closed_below(reach)
    cavity = flanks.cavity(reach)
    if y_mid - min(x[side[n], 1] for side, n in zip(sides, nodes)) <= 0:  # no furrow: the midline is lowest
        return _shape(0.0, 0.0, closed, cavity)
    lips = [_lowest_point(section, side, n) for side, n in zip(sides, nodes)]
    return _shape(max(0.0, y_mid - min(p[1] for p in lips)), _span(lips), closed, cavity)


def _shape(h: float, g: float, closed: bool, cavity: float) -> dict[str, float]:
    return {"h": h, "g": g, "h_over_g": h / g if g > 0 else 0.0, "furrow_closed": float(closed),
            "cavity_area": cavity}


def _sides(section: Section) -> list[np.ndarray]:
    """The section's point indices from the midline point M outwards, one array per side.

    The right side (circumferential index > 0) first, then, in a full body, the left one
    (index < 0); both start at M. A half body has the right side only (the left is its mirror).
    """
    circ = section.circ
    mid = np.flatnonzero(circ == 0)[:1]
    right = np.flatnonzero(circ > 0)
    left = np.flatnonzero(circ < 0)
    sides = [np.r_[mid, right[np.argsort(circ[right], kind="stable")]]]
    if len(left):
        sides.append(np.r_[mid, left[np.argsort(-circ[left], kind="stable")]])
    return sides


def _arclength(points: np.ndarray) -> np.ndarray:
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]


def _span(points: list[np.ndarray]) -> float:
    """|p_r - p_l| in the x-y plane; with one side only, the left point is the right one's mirror."""
    p_r = points[0][:2]
    p_l = points[1][:2] if len(points) > 1 else p_r * np.array([-1.0, 1.0])
    return float(np.linalg.norm(p_r - p_l))


# ----------------------------------------------------------------- without the membrane
def _lowest_node(x: np.ndarray, side: np.ndarray) -> int:
    """Position in ``side`` (>= 1) of the side's lowest point; ties go to the one nearest M.

    y is rounded so that a flat bottom picks the same node on any number of ranks.
    """
    return 1 + int(np.argmin(np.round(x[side[1:], 1], 8)))


def _lowest_point(section: Section, side: np.ndarray, n: int) -> np.ndarray:
    """The lowest point of the continuous curve near the lowest node ``side[n]``.

    The parabola through the node and its two neighbours, in the reference arclength s of
    the section, gives y(s); its vertex (kept between the neighbours) is the lip, placed on
    the same parabola in x too. At the end of a side the node itself is the lip.
    """
    if n + 1 >= len(side):
        return section.x[side[n], :2]
    idx = side[n - 1:n + 2]
    s = _arclength(section.X[idx])
    y = section.x[idx, 1]
    d01 = (y[1] - y[0]) / (s[1] - s[0])
    d012 = ((y[2] - y[1]) / (s[2] - s[1]) - d01) / (s[2] - s[0])
    t = s[1] if d012 <= 0 else float(np.clip(0.5 * (s[0] + s[1]) - d01 / (2 * d012), s[0], s[2]))
    return _lagrange3(s, t) @ section.x[idx, :2]


def _lagrange3(s: np.ndarray, t: float) -> np.ndarray:
    """The quadratic Lagrange basis on the three nodes s, at t."""
    return np.array([(t - s[1]) * (t - s[2]) / ((s[0] - s[1]) * (s[0] - s[2])),
                     (t - s[0]) * (t - s[2]) / ((s[1] - s[0]) * (s[1] - s[2])),
                     (t - s[0]) * (t - s[1]) / ((s[2] - s[0]) * (s[2] - s[1]))])


# ----------------------------------------------------------------- with the membrane
DETACHED = 10.0
"""A section point is on the membrane while its gap > -DETACHED * ``vitelline.tolerance``."""


def _furrow_on_membrane(section: Section, sides, membrane, tolerance, reach: float, surface) -> dict[str, float]:
    x = section.x
    gap = membrane.project(x[:, :membrane.dim]).gap
    threshold = -DETACHED * max(tolerance, 1e-9)
    h = max(0.0, -gap[sides[0][0]])
    firsts = [_first_on(gap[side], threshold) for side in sides]
    if h <= DETACHED * tolerance or firsts[0] is None:
        return _shape(h, 0.0, False, 0.0)
    sides = [side for side, j in zip(sides, firsts) if j is not None]  # a left side never on: mirror the right
    firsts = [j for j in firsts if j is not None]
    lips = [_detachment(section, side, gap[side], j, threshold) for side, j in zip(sides, firsts)]
    flanks = _Flanks(section, sides, firsts, surface)
    return _shape(h, _span(lips), flanks.gap()[0] <= closed_below(reach), flanks.cavity(reach))


def _first_on(gap: np.ndarray, threshold: float) -> int | None:
    """Position (>= 1) of the first point of a side on the membrane, None if there is none."""
    on = np.flatnonzero(gap[1:] > threshold)
    return int(on[0]) + 1 if len(on) else None


def _detachment(section: Section, side: np.ndarray, gap: np.ndarray, j: int, threshold: float) -> np.ndarray:
    """Where the continuous section leaves the membrane: the gap crosses ``threshold``.

    Between the last off-membrane point i = j - 1 and the first on-membrane point j, on the
    straight segment between them, at the crossing of the parabola through the gaps of
    points i - 1, i and j, in the reference arclength of the section (linear in the gaps of
    i and j when i is the midline point). Near the contact edge the gap grows like a power
    of the distance (about 1.5 to 2) while j, held on the membrane, has gap 0: a straight
    line through i and j puts the lip next to j and keeps the nodes' steps (docs/model.md,
    section 10, has the numbers).
    """
    i = j - 1
    f_i, f_j = gap[i] - threshold, gap[j] - threshold  # f_i <= 0 < f_j
    if i == 0:
        u = -f_i / (f_j - f_i)
    else:
        s = _arclength(section.X[side[i - 1:j + 1]])
        u = _root_in_unit_interval((s[0] - s[1]) / (s[2] - s[1]), gap[i - 1] - threshold, f_i, f_j)
    p_i, p_j = section.x[side[i], :2], section.x[side[j], :2]
    return p_i + u * (p_j - p_i)


def _root_in_unit_interval(u_k: float, f_k: float, f_0: float, f_1: float) -> float:
    """The zero in [0, 1] of the parabola through (u_k, f_k), (0, f_0), (1, f_1), f_0 <= 0 < f_1, u_k < 0."""
    a = (f_k - f_0 - (f_1 - f_0) * u_k) / (u_k * (u_k - 1.0))
    b, c = f_1 - f_0 - a, f_0
    if abs(a) <= 1e-12 * (abs(b) + abs(c)):
        return -c / b
    q = -0.5 * (b + math.copysign(math.sqrt(max(b * b - 4.0 * a * c, 0.0)), b))
    roots = [r for r in ((q / a, c / q) if q != 0.0 else (q / a,)) if -1e-12 <= r <= 1.0 + 1e-12]
    # p(0) <= 0 < p(1): one zero in [0, 1] (roots is never empty but for round-off)
    return float(np.clip(min(roots), 0.0, 1.0)) if roots else -c / (f_1 - f_0)


# ----------------------------------------------------------------- closure and the cavity
TOUCH = 1e-9
"""um: a flank point at x <= TOUCH has reached the mirror plane; a full body's flanks without
self-contact have met within 2 TOUCH of each other (:func:`closed_below`)."""


def closed_below(reach: float) -> float:
    """um: the closure_gap at or below which the flanks have closed, for flanks that count as
    closed within ``reach`` of each other (0: where they meet)."""
    return max(TOUCH, 0.5 * reach)


class _Flanks:
    """The flanks of a section: each side's points from M (position 0) to the point before
    ``end`` (the lip's, or the first on the membrane), and their meeting.

    Half body: a flank point's least x is its distance from the mirror plane (its mirror image is
    twice that away). Full body: the two flanks' least distance, halved, so that it is the
    distance from the plane midway between them: between the two flank curves' segments that face
    each other (:meth:`_segment_pairs`), and with ``surface`` (3D) also from each flank's points
    to the other flank's triangles that face them. A full body's flanks need not be mirror images (a mesoderm off
    the midline, a body turned by its pin), nor keep off x = 0: its closure is their own meeting.
    In 3D the distances are in space, not projected on the section's plane: a tilted furrow's
    material section has its two flanks' points at one reference z at different deformed z
    (``model.crossings``), where the projection would meet and the flanks need not; its flanks
    touch where a point of one is on the other's surface, at another material z."""

    def __init__(self, section: Section, sides, ends, surface: FlankSurface | None = None):
        # the pairs and the surface's distances are computed once for the gap and the cavity
        self.section, self.x, self.sides, self.ends = section, section.x, sides, list(ends)
        self.surface = surface if len(sides) == 2 else None

    def gap(self) -> tuple[float, int]:
        """um: the flanks' least distance from the plane midway between them, and the section
        point nearest where they have it (inf, -1 where a flank has no point)."""
        x = self.x
        if len(self.sides) == 1:
            flank = self.sides[0][1:self.ends[0]]
            if not len(flank):
                return math.inf, -1
            i = int(np.argmin(x[flank, 0]))
            return float(x[flank[i], 0]), int(flank[i])
        best = (math.inf, -1)
        pairs = self._segment_pairs
        if pairs is not None:
            right, left, i, j, d = pairs
            k = int(np.argmin(d))
            # where: of the closest segments' end points (not M), the one nearest the other segment
            mine, theirs = (x[right[i[k]]], x[right[i[k] + 1]]), (x[left[j[k]]], x[left[j[k] + 1]])
            near = [(_point_to_segment(x[n], *other), int(n))
                    for n, other in ((right[i[k]], theirs), (right[i[k] + 1], theirs), (left[j[k]], mine),
                                     (left[j[k] + 1], mine)) if n != self.sides[0][0]]
            best = (0.5 * float(d[k]), min(near)[1])
        for points, d in self._surface_distances:
            if len(d) and 0.5 * float(d.min()) < best[0]:
                best = (0.5 * float(d.min()), int(points[int(np.argmin(d))]))
        return best

    def cavity(self, reach: float) -> float:
        """um^2: the area the closed flanks enclose (0 while open): a half body's with its mirror
        plane, doubled; a full body's between its two flanks (:meth:`_between`).

        A half body's flank (from M) is clipped to x >= 0: where a segment crosses the plane the
        crossing point is inserted, and points beyond it are put on it (a penalty's flank a little
        past the plane). The clipped flank's points on the plane (x <= TOUCH; M is one) cut it
        into lobes; the lobes up to the outermost point on the plane are closed off from the
        outside, each is closed along x = 0 and measured by the shoelace formula. A zipped
        stretch (points held on the plane) adds nothing.
        """
        if len(self.sides) == 2:
            return self._between(reach)
        p = self.x[self.sides[0][:self.ends[0]], :2]
        clipped = [np.array([0.0, p[0, 1]])]
        for a, b in zip(p[:-1], p[1:]):
            if (a[0] > TOUCH and b[0] < -TOUCH) or (a[0] < -TOUCH and b[0] > TOUCH):
                clipped.append(a + a[0] / (a[0] - b[0]) * (b - a))
            clipped.append(np.array([max(b[0], 0.0), b[1]]))
        c = np.array(clipped)
        on = np.flatnonzero(c[:, 0] <= TOUCH)
        area = 0.0
        for i0, i1 in zip(on[:-1], on[1:]):
            if i1 > i0 + 1:
                area += _shoelace(c[i0:i1 + 1])
        return 2 * area

    def _between(self, reach: float) -> float:
        """um^2: the area a full body's two flanks enclose between M and their outermost meeting:
        the meetings are the right curve's points within the closure distance (``reach``, or
        touching) of the left flank (a segment's closest point to a facing left segment, a right
        point near the left flank's surface, a left point near the right's, each put on the right
        curve), each joined across to the nearest x-y point of the left curve; the area is the sum
        of the lobes between consecutive meetings, from M, each counted where it runs clockwise
        from M's right (the flanks' own walls round the cavity) and not where the flanks passed
        through each other. Flanks held the
        contact's clearance apart (its reach is 1.5 c) along a zipped stretch add that strip, about
        c times its length; flanks that pass through each other (no self-contact) meet where they
        cross. For a mirror-symmetric furrow it is the half body's area, whose flanks meet on the
        plane."""
        x, within = self.x, 2 * closed_below(reach)
        right, left = (side[:end] for side, end in zip(self.sides, self.ends))
        meetings = []  # (the right curve's segment, the share along it) of each meeting
        pairs = self._segment_pairs
        if pairs is not None:
            _, _, i, j, d = pairs
            for k in np.flatnonzero(d <= within):
                s, _ = segment_closest(*(np.atleast_2d(x[n]) for n in (right[i[k]], right[i[k] + 1],
                                                                      left[j[k]], left[j[k] + 1])))
                meetings.append((int(i[k]), float(s[0])))
        near = self._surface_distances  # each flank's points near the other's surface
        if near:
            for p in near[0][0][near[0][1] <= within]:
                meetings.append((int(np.flatnonzero(right == p)[0]) - 1, 1.0))
            for p in near[1][0][near[1][1] <= within]:  # a left point: the right curve's nearest
                b = int(np.flatnonzero(left == p)[0])
                meetings.append(self._joined(left, right, b - 1, 1.0))
        if not meetings or len(left) < 2:
            return 0.0
        area, last = 0.0, (0, 0.0, 0, 0.0)  # the lobes from M, each between two meetings
        for a, s in sorted(set(meetings)):
            b, t = self._joined(right, left, a, s)
            lobe = np.vstack([self._along(right, *last[:2], a, s), self._along(left, *last[2:], b, t)[::-1]])
            # a lobe of the flanks' own side (their wall round the cavity, clockwise from M's right:
            # negative by the shoelace) encloses; one where they passed through each other, none
            area += max(0.0, -_signed_area(lobe))
            last = (a, s, b, t)
        return area

    def _joined(self, mine, other, a: int, s: float) -> tuple[int, float]:
        """The other flank curve's segment and share nearest (x-y) to this one's point at (a, s)."""
        x = self.x
        p = x[mine[a], :2] + s * (x[mine[a + 1], :2] - x[mine[a], :2])
        js = np.arange(1 if a == 0 else 0, len(other) - 1)  # the two first segments meet at M
        if not len(js):
            return 0, 0.0
        P = np.repeat(np.r_[p, 0.0][None], len(js), axis=0)
        q1, q2 = np.c_[x[other[js], :2], np.zeros(len(js))], np.c_[x[other[js + 1], :2], np.zeros(len(js))]
        _, t = segment_closest(P, P, q1, q2)
        k = int(np.argmin(np.linalg.norm(P - (q1 + t[:, None] * (q2 - q1)), axis=1)))
        return int(js[k]), float(t[k])

    def _along(self, curve, a0: int, s0: float, a1: int, s1: float) -> np.ndarray:
        """The x-y points of a flank curve from (segment a0, share s0) to (a1, s1), both ends on it."""
        x = self.x[curve, :2]
        start, end = x[a0] + s0 * (x[a0 + 1] - x[a0]), x[a1] + s1 * (x[a1 + 1] - x[a1])
        return np.vstack([start, x[a0 + 1:a1 + 1], end])

    @cached_property
    def _segment_pairs(self):
        """A full body's two flanks (point indices from M, right then left), and every pair of
        their segments (i, j) that face each other, with their distances; None where there is
        none. Two segments face each other where the flanks, each walked out from M, run the same
        way there (a closing furrow's walls both rise to their lips), or where they cross; the
        contact's own candidates face each other too (``model.self_contact``). Without this the
        apical surface at M, squeezed along itself to near nothing (its section's points 0.006 um
        apart on the default 2D ring at alpha 2, tau 1.64), had its two first points within the
        reach of each other with the flanks open, and the full ring closed 0.025 before its half
        ring. The two first segments, which meet at M, are left out."""
        x = self.x
        right, left = (side[:end] for side, end in zip(self.sides, self.ends))
        if len(right) < 2 or len(left) < 2:
            return None
        i, j = (a.ravel() for a in np.meshgrid(np.arange(len(right) - 1), np.arange(len(left) - 1), indexing="ij"))
        keep = (i > 0) | (j > 0)
        i, j = i[keep], j[keep]
        d = segment_distances(x[right[i]], x[right[i + 1]], x[left[j]], x[left[j + 1]])
        ahead = np.einsum("ij,ij->i", x[right[i + 1]] - x[right[i]], x[left[j + 1]] - x[left[j]])
        keep = (ahead > 0) | (d <= TOUCH)
        if not keep.any():
            return None
        return right, left, i[keep], j[keep], d[keep]

    @cached_property
    def _surface_distances(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """With ``surface``: for each flank (right, then left) its points (but M) and their
        distances from the other flank's triangles that face them (its nodes' circumferential
        indices between M's and its lip's, on the trunk; facing as :meth:`_segment_pairs`: the
        point's way out along its flank and the triangle's, from its line nearer M to the other,
        agree); [] without it."""
        surface = self.surface
        if surface is None:
            return []
        circ = self.section.circ
        sides = [side[:end] for side, end in zip(self.sides, self.ends)]
        tri_circ = surface.structure[surface.triangles, 0]
        trunk = (surface.structure[surface.triangles, 1] != NOT_TRUNK).all(axis=1)
        out = []
        for mine, other in ((sides[0], sides[1]), (sides[1], sides[0])):
            points = mine[1:]
            lo, hi = sorted((0, int(circ[other[-1]])))
            facets = surface.triangles[trunk & (tri_circ >= lo).all(axis=1) & (tri_circ <= hi).all(axis=1)]
            if not len(points) or not len(facets) or len(other) < 2:
                out.append((points[:0], np.zeros(0)))
                continue
            ahead = self.x[mine[np.minimum(np.arange(2, len(mine) + 1), len(mine) - 1)]] - self.x[mine[:-1]]
            c = np.abs(surface.structure[facets, 0])
            outer = (c == c.max(axis=1, keepdims=True)).astype(float)[..., None]
            corners = surface.x[facets]
            with np.errstate(invalid="ignore"):
                away = ((corners * outer).sum(axis=1) / outer.sum(axis=1)
                        - (corners * (1 - outer)).sum(axis=1) / (1 - outer).sum(axis=1))
            away = np.nan_to_num(away)
            P = np.repeat(self.x[points], len(facets), axis=0)
            T = np.tile(facets, (len(points), 1))
            d = point_triangle_distances(P, *(surface.x[T[:, k]] for k in range(3))).reshape(len(points), -1)
            d[ahead @ away.T <= 0] = np.inf
            out.append((points, d.min(axis=1)))
        return out


def _point_to_segment(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    t = float(np.clip(np.dot(point - a, b - a) / max(float(np.dot(b - a, b - a)), 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(point - a - t * (b - a)))


def closure_gap(section: Section, membrane=None, tolerance: float = 0.0,
                surface: FlankSurface | None = None) -> tuple[float, int]:
    """um: the flanks' least distance from the plane midway between them (a half body's mirror
    plane; half a full body's flanks' distance: :class:`_Flanks`), the function whose zero is the
    closure (``furrow_closed`` is closure_gap <= ``closed_below(reach)``, :func:`furrow_shape`),
    and the section point nearest where it is; (inf, -1) where the furrow has no flanks (on the
    membrane: no furrow). A closure sensitivity differentiates it (``runs.sensitivity``)."""
    sides = _sides(section)
    x = section.x
    if membrane is None:
        return _Flanks(section, sides, [_lowest_node(x, side) + 1 for side in sides], surface).gap()
    gap = membrane.project(x[:, :membrane.dim]).gap
    threshold = -DETACHED * max(tolerance, 1e-9)
    firsts = [_first_on(gap[side], threshold) for side in sides]
    if max(0.0, -gap[sides[0][0]]) <= DETACHED * tolerance or firsts[0] is None:
        return math.inf, -1
    kept = [(side, j) for side, j in zip(sides, firsts) if j is not None]
    return _Flanks(section, [s for s, _ in kept], [j for _, j in kept], surface).gap()


def _signed_area(polygon: np.ndarray) -> float:
    """The signed area of a closed polygon (its points in order, the last joined to the first;
    positive counterclockwise)."""
    return 0.5 * float(np.dot(polygon[:, 0], np.roll(polygon[:, 1], -1))
                       - np.dot(polygon[:, 1], np.roll(polygon[:, 0], -1)))


def _shoelace(polygon: np.ndarray) -> float:
    """The area of a closed polygon (its points in order, the last joined to the first)."""
    return abs(_signed_area(polygon))
