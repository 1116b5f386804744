"""Geometry: the reference body and the fields the model reads from it.

This module owns the meridian outline of the body of revolution (and its closest-point
projection), the region and surface tags (mesoderm, ectoderm, anterior, posterior; apical,
basal, symmetry planes), the foot points that give the through-thickness coordinate xi
(-1 apical, +1 basal) and the outward shell normal, the smooth region border, and the
minimal pin against rigid-body modes, and the nearest sample of a sampled curve (the start of
a closest-point search). numpy only, so that the figures (``post``) take the angles and tags
from here; the dolfinx body built on it is ``body``'s.

Coordinates (um): z is the anterior-posterior axis (posterior pole at z = -length/2),
the ventral midline is the direction -y, and theta is the angle about z measured from the
ventral midline (x = r sin theta, y = -r cos theta). Mirror planes: x = 0 (left-right)
and z = 0 (mid-transverse).
"""

from __future__ import annotations

import numpy as np

from ..config import Geometry as GeometryConfig

MESODERM, ECTODERM, ANTERIOR, POSTERIOR = 1, 2, 3, 4
APICAL, BASAL, SYMMETRY_X, SYMMETRY_Z = 1, 2, 3, 4
CELL_REGIONS = {"mesoderm": MESODERM, "ectoderm": ECTODERM, "anterior": ANTERIOR, "posterior": POSTERIOR}
FACET_REGIONS = {"apical": APICAL, "basal": BASAL, "symmetry_x": SYMMETRY_X, "symmetry_z": SYMMETRY_Z}


def ventral_angle(x, y):
    """theta, the angle about z from the ventral midline (-y) towards +x, in (-pi, pi]."""
    return np.arctan2(x, -y)


def wrapped(angle):
    """An angle (rad) brought into (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle)))


def furrow_angle(geo: GeometryConfig, x, y):
    """The angle about z from the mesoderm's centre line (``geometry.mesoderm_center`` from the
    ventral midline) towards +x, in (-pi, pi]: what the regions, the activation profiles and the
    membrane's unilateral zone are functions of (the ventral angle when the mesoderm is centred)."""
    c = np.radians(geo.mesoderm_center)
    theta = ventral_angle(x, y)
    return theta if c == 0 else wrapped(theta - c)


def turned(points: np.ndarray, angle: float) -> np.ndarray:
    """Points (N, 3) turned about z by -``angle`` (rad, in the sense of ``ventral_angle``): a point
    at that angle onto the ventral midline (a copy)."""
    out = points.copy()
    out[:, 0] = np.cos(angle) * points[:, 0] + np.sin(angle) * points[:, 1]
    out[:, 1] = -np.sin(angle) * points[:, 0] + np.cos(angle) * points[:, 1]
    return out


class MeshGenerationError(RuntimeError):
    """The requested mesh cannot be built (for example an inverted element)."""


# --------------------------------------------------------------------------- sampled curve
class SampledCurve:
    """Dense samples of a meridian curve (r, z) that every ray from the origin crosses once (the
    outline, the membrane's meridian), in order from the posterior to the anterior pole, and the
    nearest sample of each query point: the start of a closest-point Newton iteration. numpy
    only: scipy.spatial's k-d tree takes about 0.8 s to import, more than all of a run's queries
    (bench/README.md section 15d). Points are taken with r >= 0 (a point and its mirror image in
    the axis have the same nearest sample).

    Exact (tested against every sample), by two bounds. The sample on a point's own ray is at some
    distance D from it, so the nearest sample is within D too, and within asin(D / |p|) of the
    point's polar angle: where that range holds few samples (a point near the curve: the apical
    nodes and the membrane) they are compared one by one. Elsewhere (a point deep in a thick shell,
    where its ray meets the curve far from its foot, or near the origin) every ``stride``-th sample
    (a run's end) is compared first: each sample is within half the longest run's path length of
    an end, so the nearest sample lies in a run next to an end at most that much farther than the
    nearest end, and the samples of those runs are compared one by one.
    """

    CHUNK = 1024  # points a pass: the padded comparisons of a deep point hold about 10 kB each
    NARROW = 128  # samples in a range of polar angles compared one by one; wider: by the runs

    def __init__(self, points: np.ndarray, stride: int = 32):
        self.points = np.asarray(points, dtype=float)
        self._x, self._y = np.abs(self.points[:, 0]), self.points[:, 1].copy()
        self.angle = np.arctan2(self._x, -self._y)  # from the posterior pole, 0 .. pi
        if np.any(np.diff(self.angle) < 0):
            raise ValueError("a sampled meridian must turn one way about the origin")
        n = len(self.points)
        self.stride = stride
        self.ends = np.unique(np.append(np.arange(0, n, stride), n - 1))
        path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(self._x), np.diff(self._y)))])
        self._half_run = 0.5 * float(np.max(np.diff(path[self.ends]), initial=0.0))
        self._margin = 1e-9 * (1.0 + float(np.max(np.abs(self.points), initial=0.0)))

    def nearest(self, p: np.ndarray) -> np.ndarray:
        """Index of the nearest sample of each point p (N, 2) (the first of equally near ones)."""
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        out = np.empty(len(p), dtype=np.int64)
        for start in range(0, len(p), self.CHUNK):
            out[start:start + self.CHUNK] = self._nearest(p[start:start + self.CHUNK])
        return out

    def _nearest(self, p: np.ndarray) -> np.ndarray:
        n = len(self.points)
        x, y = np.abs(p[:, 0]), p[:, 1]
        radius, angle = np.hypot(x, y), np.arctan2(x, -y)
        on_ray = np.clip(np.searchsorted(self.angle, angle), 0, n - 1)
        reach = np.hypot(self._x[on_ray] - x, self._y[on_ray] - y) * (1 + 1e-12) + 1e-12
        spread = np.arcsin(np.minimum(reach / np.maximum(radius, 1e-300), 1.0))
        lo = np.clip(np.searchsorted(self.angle, angle - spread, side="left") - 1, 0, n - 1)
        hi = np.clip(np.searchsorted(self.angle, angle + spread, side="right"), 0, n - 1)
        wide = (reach >= radius) | (hi - lo >= self.NARROW)
        if np.any(wide):
            d = np.hypot(self._x[self.ends][None, :] - x[wide, None], self._y[self.ends][None, :] - y[wide, None])
            near = d <= d.min(axis=1, keepdims=True) + self._half_run + self._margin
            first = np.argmax(near, axis=1)
            last = near.shape[1] - 1 - np.argmax(near[:, ::-1], axis=1)
            lo[wide] = self.ends[np.maximum(first - 1, 0)]
            hi[wide] = self.ends[np.minimum(last + 1, len(self.ends) - 1)]
        out = np.empty(len(p), dtype=np.int64)
        # points grouped by the power of two above their range's width: one padded array a group
        group = np.ceil(np.log2(hi - lo + 1)).astype(int)
        for b in np.unique(group):
            i = np.flatnonzero(group == b)
            idx = np.minimum(lo[i, None] + np.arange(2**b)[None, :], hi[i, None])
            dist = (self._x[idx] - x[i, None]) ** 2 + (self._y[idx] - y[i, None]) ** 2
            out[i] = idx[np.arange(len(i)), np.argmin(dist, axis=1)]  # ascending: the first of equals
        return out


# --------------------------------------------------------------------------- outline
class Outline:
    """Meridian outline (r, z) of the apical surface: (r/R)^2 + |z/a|^n = 1.

    Parametrised by the polar angle ``phi`` about the body centre, measured from the
    posterior pole (phi = 0) to the anterior pole (phi = pi): (r, z) = rho(phi) (sin phi,
    -cos phi). The outline is star-shaped and smooth, so rho(phi) is smooth.
    """

    def __init__(self, radius: float, half_length: float, exponent: float):
        self.R, self.a, self.n = float(radius), float(half_length), float(exponent)
        phi = np.linspace(0.0, np.pi, 20001)
        pts = self.point(phi)
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        self._phi_table, self._s_table = phi, np.concatenate([[0.0], np.cumsum(seg)])
        self._samples = SampledCurve(pts)

    def rho(self, phi: np.ndarray) -> np.ndarray:
        s, c = np.abs(np.sin(phi)), np.abs(np.cos(phi))
        with np.errstate(divide="ignore"):
            rho = np.minimum(np.where(s > 0, self.R / np.maximum(s, 1e-300), np.inf),
                             np.where(c > 0, self.a / np.maximum(c, 1e-300), np.inf))
        for _ in range(60):  # Newton from above on a convex increasing function
            f = (rho * s / self.R) ** 2 + (rho * c / self.a) ** self.n - 1.0
            df = 2 * rho * (s / self.R) ** 2 + self.n * rho ** (self.n - 1) * (c / self.a) ** self.n
            step = f / df
            rho = rho - step
            if np.max(np.abs(step)) < 1e-14 * self.a:
                break
        return rho

    def point(self, phi: np.ndarray) -> np.ndarray:
        phi = np.asarray(phi, dtype=float)
        rho = self.rho(phi)
        return np.stack([rho * np.sin(phi), -rho * np.cos(phi)], axis=-1)

    def normal(self, rz: np.ndarray) -> np.ndarray:
        """Outward unit normal (n_r, n_z) at outline points."""
        r, z = rz[..., 0], rz[..., 1]
        g = np.stack([2 * r / self.R**2, self.n * np.abs(z) ** (self.n - 1) * np.sign(z) / self.a**self.n], axis=-1)
        return g / np.linalg.norm(g, axis=-1, keepdims=True)

    def arclength(self, phi: np.ndarray) -> np.ndarray:
        return np.interp(phi, self._phi_table, self._s_table)

    def phi_at_arclength(self, s: np.ndarray) -> np.ndarray:
        return np.interp(s, self._s_table, self._phi_table)

    def phi_at_z(self, z: float) -> float:
        """Polar angle of the outline point at axial position z."""
        zs = self.point(self._phi_table)[:, 1]
        i = int(np.searchsorted(zs, z))
        lo, hi = self._phi_table[max(i - 1, 0)], self._phi_table[min(i, len(zs) - 1)]
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if self.point(mid)[1] < z:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def project(self, r: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closest outline point of meridian points: returns (phi, depth, foot (r, z)).

        depth is the distance below the outline along its normal (positive inside).
        """
        p = np.stack([r, z], axis=-1)
        idx = self._samples.nearest(p)
        phi = self._phi_table[idx].copy()
        h = 1e-6
        for _ in range(30):
            c = self.point(phi)
            dc = (self.point(phi + h) - self.point(phi - h)) / (2 * h)
            ddc = (self.point(phi + h) - 2 * c + self.point(phi - h)) / h**2
            d = p - c
            g = np.einsum("...i,...i", d, dc)
            dg = np.einsum("...i,...i", d, ddc) - np.einsum("...i,...i", dc, dc)
            step = g / dg
            phi = np.clip(phi - step, 0.0, np.pi)
            # the steps stall at ~2e-11 rad, the round-off of rho's own Newton seen through the
            # difference quotients: a stricter test only iterates on noise (3 steps get here)
            if np.max(np.abs(step)) < 1e-10:
                break
        foot = self.point(phi)
        depth = np.einsum("...i,...i", foot - p, self.normal(foot))
        return phi, depth, foot


def outline_for(geo: GeometryConfig) -> Outline:
    n = 2.0 if geo.profile == "ellipsoid" else geo.profile_exponent
    return Outline(geo.diameter / 2, geo.length / 2, n)


def foot_points(geo: GeometryConfig, x: np.ndarray):
    """(xi, normal, theta, foot r, foot z) of reference points x (shape (3, N)); theta from the
    mesoderm's centre line (``furrow_angle``)."""
    r = np.hypot(x[0], x[1])
    theta = furrow_angle(geo, x[0], x[1])
    e_r = np.stack([x[0], x[1]]) / np.maximum(r, 1e-300)
    if geo.dimension == 2:
        R = geo.diameter / 2
        depth, n_r, n_z, r_foot, z_foot = R - r, np.ones_like(r), np.zeros_like(r), np.full_like(r, R), np.zeros_like(r)
    else:
        outline = outline_for(geo)
        _, depth, foot = outline.project(r, x[2])
        n_rz = outline.normal(foot)
        n_r, n_z, r_foot, z_foot = n_rz[:, 0], n_rz[:, 1], foot[:, 0], foot[:, 1]
    xi = -1 + 2 * depth / geo.thickness
    normal = np.stack([n_r * e_r[0], n_r * e_r[1], n_z])
    return xi, normal, theta, r_foot, z_foot


def rigid_pins(geo: GeometryConfig, membrane: str | None = None) -> list[tuple[tuple[float, float, float], tuple[int, ...]]]:
    """The documented minimal pin: apical points and the displacement components held.

    With self-equilibrated loads (active strain, yolk pressure) its reactions vanish up to
    round-off. 3D full: posterior pole (all), anterior pole (x, y), dorsal midline at z = 0
    (x). Half: the plane x = 0 holds x; posterior pole (y, z), anterior pole (y). Quarter:
    the planes hold x and z; anterior pole (y). 2D full: dorsal point (x, y), ventral point
    (x); 2D half: the line x = 0 holds x; dorsal point (y). With the membrane only the
    rotation about z is left: the dorsal point's x in a full body, nothing otherwise; the 2D
    faceted membrane (a polygon, not a circle) leaves no mode at all. A mesoderm off the
    midline (the full ring or body) is held by ``_turned_pins`` and ``rotation_hold_point``.
    ``membrane`` is the membrane's ``vitelline.surface`` (None without one).
    """
    R, a = geo.diameter / 2, geo.length / 2
    if geo.mesoderm_center != 0:  # the full ring or body of a mesoderm off the midline
        return _turned_pins(geo, membrane)
    if membrane:
        # a surface of revolution (or the 2D circle) leaves only the rotation about z; a
        # mirror plane removes it, a full body holds the dorsal midline point in x
        revolution = not (geo.dimension == 2 and membrane == "faceted")
        return [((0.0, R, 0.0), (0,))] if geo.symmetry == "full" and revolution else []
    if geo.dimension == 2:
        if geo.symmetry == "full":
            return [((0.0, R, 0.0), (0, 1)), ((0.0, -R, 0.0), (0,))]
        return [((0.0, R, 0.0), (1,))]
    post, ant = (0.0, 0.0, -a), (0.0, 0.0, a)
    if geo.symmetry == "full":
        return [(post, (0, 1, 2)), (ant, (0, 1)), ((0.0, R, 0.0), (0,))]
    if geo.symmetry == "half":
        return [(post, (1, 2)), (ant, (1,))]
    return [(ant, (1,))]


def rotation_hold_point(geo: GeometryConfig, membrane: str | None = None
                        ) -> tuple[tuple[float, float, float], tuple[float, float, float]] | None:
    """The apical point whose displacement along its tangent round the axis holds the full ring
    or body of a mesoderm off the midline from turning (``model.rotation_hold``), and that
    tangent; None for every other body (and for the 2D faceted membrane, a polygon that holds
    the rotation itself). The point is on the widest section (z = 0) and on a line where the
    centred body's tissue does not slide (a node line of every mesh): opposite the mesoderm's
    centre line, or, in a ring without the membrane (held in x and y there, ``rigid_pins``), on
    that centre line. A hold there holds the rotation alone, and the body's state is the centred
    one's turned by the centre angle. Its tangent is a coordinate direction only at centres that
    are multiples of 90 deg, so no rigid pin (a held component) can take its place."""
    if geo.mesoderm_center == 0 or (geo.dimension == 2 and membrane == "faceted"):
        return None
    c = np.radians(geo.mesoderm_center)
    at = c if geo.dimension == 2 and not membrane else c + np.pi
    R = geo.diameter / 2
    return ((R * float(np.sin(at)), -R * float(np.cos(at)), 0.0), (float(np.cos(at)), float(np.sin(at)), 0.0))


def _turned_pins(geo: GeometryConfig, membrane: str | None):
    """The rigid pins (see ``rigid_pins``) of the full ring or body of a mesoderm off the midline:
    the centred body's but for the rotation about the axis (``rotation_hold_point``'s). With the
    membrane none; without it a 3D body's poles as in the centred body, a ring's point opposite
    the furrow in x and y (the centred ring's dorsal point)."""
    if membrane:
        return []
    if geo.dimension == 3:
        a = geo.length / 2
        return [((0.0, 0.0, -a), (0, 1, 2)), ((0.0, 0.0, a), (0, 1))]
    opposite, R = np.radians(geo.mesoderm_center) + np.pi, geo.diameter / 2
    return [((R * float(np.sin(opposite)), -R * float(np.cos(opposite)), 0.0), (0, 1))]


def smoothstep(s: np.ndarray, width: float) -> np.ndarray:
    """C1 cubic step from 0 (s <= -width/2) to 1 (s >= width/2): the smooth region border."""
    t = np.clip(s / width + 0.5, 0.0, 1.0)
    return t * t * (3 - 2 * t)
