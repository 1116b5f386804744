"""Rigid obstacles: the vitelline membrane (B-spline or faceted) and the mirror planes.

Owns the geometry of every rigid surface the apical side may touch, behind one
vectorised interface, ``project(x)``, which returns for each point

- ``foot``: the closest point y on the surface,
- ``normal``: the unit normal n at y pointing to the forbidden side (out of the membrane,
  through a mirror plane),
- ``gap``: (x - y) . n, positive when the point has crossed the surface,
- ``frame``: an orthonormal tangent basis (t_1, t_2) at y (one vector in 2D),
- ``curvature``: h_ij = n . d2S/dq_i dq_j of the projection chart S(q) = P(y + q_i t_i);
  at q = 0 the chart's second derivative is h_ij n, the term that keeps Newton quadratic.

The membrane is a surface of revolution about z whose meridian is the cubic spline (a B-spline)
through the initial apical profile, exact in the angle. ``FacetedMembrane`` is the
surface of revolution of the polyline through the mesh's apical profile nodes (zero
curvature, normals that jump at the kinks): the paper's cause of chatter. In 2D the
membrane is the circle of the apical radius (or the polygon through the apical nodes).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Protocol

import numpy as np

from .geometry import SampledCurve, furrow_angle, outline_for, ventral_angle


@dataclass
class Projection:
    foot: np.ndarray       # (N, d)
    normal: np.ndarray     # (N, d)
    gap: np.ndarray        # (N,)
    frame: np.ndarray      # (N, d - 1, d)
    curvature: np.ndarray  # (N, d - 1, d - 1)


class Obstacle(Protocol):
    """A rigid surface the apical side may touch: the contact (``contact``) and the furrow
    shape (``furrow``) ask only this of it."""

    dim: int  # the space dimension of the points it projects

    def project(self, x: np.ndarray) -> Projection:
        """The closest-point projection of the points x (N, dim) onto the surface."""


def _revolve(x: np.ndarray, foot_rz: np.ndarray, tangent_rz: np.ndarray, curvature: np.ndarray) -> Projection:
    """A meridian-plane projection (foot, unit tangent running posterior -> anterior) of the
    points x, turned into the 3D projection onto the surface of revolution (exact in theta)."""
    rho = np.hypot(x[:, 0], x[:, 1])
    theta = ventral_angle(x[:, 0], x[:, 1])
    m = tangent_rz
    n_rz = np.stack([m[:, 1], -m[:, 0]], axis=-1)  # outward for a curve running posterior -> anterior
    gap = np.einsum("ij,ij->i", np.stack([rho, x[:, 2]], axis=-1) - foot_rz, n_rz)
    s, co = np.sin(theta), np.cos(theta)

    def revolved(v_rz):
        return np.stack([v_rz[:, 0] * s, -v_rz[:, 0] * co, v_rz[:, 1]], axis=-1)

    e_theta = np.stack([co, s, 0 * s], axis=-1)
    return Projection(revolved(foot_rz), revolved(n_rz), gap, np.stack([e_theta, revolved(m)], axis=1), curvature)


def _closest_on_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Closest points of p on the segments a[k]-b[k], and the unit tangents there
    (a loop over the few hundred segments, vectorised over the points)."""
    best_d, foot, tangent = np.full(len(p), np.inf), np.zeros_like(p), np.zeros_like(p)
    for k in range(len(a)):
        ab = b[k] - a[k]
        w = np.clip(((p - a[k]) @ ab) / (ab @ ab), 0.0, 1.0)
        c = a[k] + w[:, None] * ab
        d = np.linalg.norm(p - c, axis=1)
        better = d < best_d
        best_d[better], foot[better], tangent[better] = d[better], c[better], ab / np.linalg.norm(ab)
    return foot, tangent


class ClampedCubic:
    """The interpolating cubic spline of points (n, d) at increasing nodes t (n,), with given first
    derivatives at both ends (the complete spline: unique, a B-spline of degree 3 with knots at
    the nodes), and its derivatives; extrapolated by the end pieces. numpy only: scipy.interpolate
    takes about 0.4 s to import, for a curve built once a run (bench/README.md section 15d)."""

    def __init__(self, t: np.ndarray, points: np.ndarray, start_slope: np.ndarray, end_slope: np.ndarray):
        self.t, self.y = np.asarray(t, dtype=float), np.asarray(points, dtype=float)
        h, dy = np.diff(self.t), np.diff(self.y, axis=0)
        slope = dy / h[:, None]
        n = len(self.t)
        # the second derivatives M at the nodes: the tridiagonal system of C2 continuity and the end slopes
        A, rhs = np.zeros((n, n)), np.zeros((n, self.y.shape[1]))
        i = np.arange(1, n - 1)
        A[i, i - 1], A[i, i], A[i, i + 1] = h[:-1], 2 * (h[:-1] + h[1:]), h[1:]
        rhs[1:-1] = 6 * (slope[1:] - slope[:-1])
        A[0, 0], A[0, 1], rhs[0] = 2 * h[0], h[0], 6 * (slope[0] - start_slope)
        A[-1, -2], A[-1, -1], rhs[-1] = h[-1], 2 * h[-1], 6 * (end_slope - slope[-1])
        self.M = np.linalg.solve(A, rhs)
        self.h, self.slope = h, slope

    def _piece(self, t: np.ndarray):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.h) - 1)
        h = self.h[k][:, None]
        a, b = (self.t[k + 1] - t)[:, None], (t - self.t[k])[:, None]
        return k, h, a, b, self.M[k], self.M[k + 1]

    def __call__(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """The spline (nu = 0) or its nu-th derivative (1, 2) at t (N,): (N, d) (a number t: (1, d))."""
        return self.values(t)[nu]

    def values(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The spline and its first two derivatives at t (N,), each (N, d)."""
        k, h, a, b, m0, m1 = self._piece(t)
        c = (m0 * a**3 + m1 * b**3) / (6 * h) + (self.y[k] / h - m0 * h / 6) * a + (self.y[k + 1] / h - m1 * h / 6) * b
        c1 = (m1 * b**2 - m0 * a**2) / (2 * h) + self.slope[k] - (m1 - m0) * h / 6
        return c, c1, (m0 * a + m1 * b) / h


class MeridianCurve:
    """A curve C(t) = (r(t), z(t)), t in [0, 1], from the posterior (r = 0) to the anterior pole."""

    def __init__(self, points: np.ndarray):
        seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
        t = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = t[-1]
        self.t_nodes = t / t[-1]
        # tangents at the poles point along +r / -r: the surface closes smoothly there
        L = self.length
        cubic = ClampedCubic(self.t_nodes, points, np.array([L, 0.0]), np.array([-L, 0.0]))
        self.spline, self.d1, self.d2 = cubic, partial(cubic, nu=1), partial(cubic, nu=2)
        self._samples = np.linspace(0.0, 1.0, 4001)
        self._nearest = SampledCurve(self.spline(self._samples))

    def closest(self, p: np.ndarray) -> np.ndarray:
        """Parameter t of the closest curve point: dense start, safeguarded Newton."""
        t = self._samples[self._nearest.nearest(p)]
        h = self._samples[1] - self._samples[0]
        lo, hi = np.clip(t - h, 0.0, 1.0), np.clip(t + h, 0.0, 1.0)
        for _ in range(30):
            c, c1, c2 = self.spline.values(t)
            d = c - p
            g = np.einsum("ij,ij->i", d, c1)
            dg = np.einsum("ij,ij->i", c1, c1) + np.einsum("ij,ij->i", d, c2)
            step = np.where(dg > 0, g / np.where(dg > 0, dg, 1.0), 0.0)
            t_new = t - step
            # safe fallback: stay inside the bracket found by the dense search
            t_new = np.where((t_new < lo) | (t_new > hi), 0.5 * (np.clip(t_new, lo, hi) + t), t_new)
            done = np.max(np.abs(t_new - t)) < 1e-14
            t = t_new
            if done:
                break
        return t


class SurfaceOfRevolution:
    """The membrane in 3D: a meridian curve revolved about z (theta from the ventral -y)."""

    dim = 3

    def __init__(self, curve: MeridianCurve):
        self.curve = curve

    def evaluate(self, t: np.ndarray, theta: np.ndarray):
        """S(t, theta) and its first derivatives (for tests and plots)."""
        c, c1 = self.curve.spline(t), self.curve.d1(t)
        s, co = np.sin(theta), np.cos(theta)
        S = np.stack([c[:, 0] * s, -c[:, 0] * co, c[:, 1]], axis=-1)
        S_t = np.stack([c1[:, 0] * s, -c1[:, 0] * co, c1[:, 1]], axis=-1)
        S_th = np.stack([c[:, 0] * co, c[:, 0] * s, 0 * c[:, 0]], axis=-1)
        return S, S_t, S_th

    def project(self, x: np.ndarray) -> Projection:
        p = np.stack([np.hypot(x[:, 0], x[:, 1]), x[:, 2]], axis=-1)
        t = self.curve.closest(p)
        c, c1, c2 = self.curve.spline.values(t)
        speed = np.linalg.norm(c1, axis=1)
        m = c1 / speed[:, None]
        n_rz = np.stack([m[:, 1], -m[:, 0]], axis=-1)
        # principal curvatures: meridional, and circumferential (-n_r / r; umbilic at a pole)
        h_mm = np.einsum("ij,ij->i", n_rz, c2) / speed**2
        r = c[:, 0]
        small = r < 1e-6 * self.curve.length
        h_tt = np.where(small, h_mm, -n_rz[:, 0] / np.where(small, 1.0, r))
        curv = np.zeros((len(x), 2, 2))
        curv[:, 0, 0], curv[:, 1, 1] = h_tt, h_mm
        return _revolve(x, c, m, curv)


class FacetedRevolution:
    """The surface of revolution of a polyline meridian: cones, no curvature, kinked normals."""

    dim = 3

    def __init__(self, points: np.ndarray):
        self.points = points

    def project(self, x: np.ndarray) -> Projection:
        p = np.stack([np.hypot(x[:, 0], x[:, 1]), x[:, 2]], axis=-1)
        foot, tangent = _closest_on_segments(p, self.points[:-1], self.points[1:])
        return _revolve(x, foot, tangent, np.zeros((len(x), 2, 2)))


class Circle:
    """The membrane in 2D: the circle of the apical radius (exact)."""

    dim = 2

    def __init__(self, radius: float):
        self.R = radius

    def project(self, x: np.ndarray) -> Projection:
        r = np.linalg.norm(x, axis=1)
        n = x / np.maximum(r, 1e-300)[:, None]
        t = np.stack([-n[:, 1], n[:, 0]], axis=-1)
        return Projection(self.R * n, n, r - self.R, t[:, None, :], np.full((len(x), 1, 1), -1.0 / self.R))


class Polygon:
    """The faceted membrane in 2D: the closed polygon through the apical nodes."""

    dim = 2

    def __init__(self, points: np.ndarray):
        order = np.argsort(ventral_angle(points[:, 0], points[:, 1]))
        self.points = np.vstack([points[order], points[order][:1]])

    def project(self, x: np.ndarray) -> Projection:
        foot, m = _closest_on_segments(x, self.points[:-1], self.points[1:])
        n = np.stack([m[:, 1], -m[:, 0]], axis=-1)  # outward for a counter-clockwise polygon
        gap = np.einsum("ij,ij->i", x - foot, n)
        return Projection(foot, n, gap, m[:, None, :], np.zeros((len(x), 1, 1)))


class MirrorPlane:
    """A mirror plane x_axis = 0 that the apical surface may touch but not cross (furrow closure)."""

    def __init__(self, axis: int, dim: int):
        self.axis, self.dim = axis, dim

    def project(self, x: np.ndarray) -> Projection:
        foot = x.copy()
        foot[:, self.axis] = 0.0
        n = np.zeros_like(x)
        n[:, self.axis] = -1.0  # the forbidden side is x_axis < 0
        others = [e for e in range(self.dim) if e != self.axis]
        frame = np.zeros((len(x), self.dim - 1, self.dim))
        for i, e in enumerate(others):
            frame[:, i, e] = 1.0
        return Projection(foot, n, -x[:, self.axis], frame, np.zeros((len(x), self.dim - 1, self.dim - 1)))


def apical_profile_points(outline, samples: int = 401) -> np.ndarray:
    """Points (r, z) of the initial apical profile from pole to pole, for the B-spline fit."""
    phi = np.linspace(0.0, np.pi, samples)
    return outline.point(phi)


def membrane_for(scene, apical_nodes: np.ndarray):
    """The scene's membrane: B-spline (default) or faceted, 3D or 2D."""
    geo, kind = scene.geometry, scene.vitelline.surface
    if geo.dimension == 2:
        if kind == "bspline":
            return Circle(geo.diameter / 2)
        # a half ring's nodes are mirrored, so that the polygon does not close along x = 0
        pts = np.vstack([apical_nodes[:, :2], apical_nodes[:, :2] * np.array([-1.0, 1.0])])
        return Polygon(np.unique(np.round(pts, 9), axis=0))
    outline = outline_for(geo)
    if kind == "bspline":
        return SurfaceOfRevolution(MeridianCurve(apical_profile_points(outline)))
    # the profile nodes: apical nodes on one meridian, both mirror halves folded onto r >= 0
    rz = np.stack([np.hypot(apical_nodes[:, 0], apical_nodes[:, 1]), apical_nodes[:, 2]], axis=-1)
    # the node line opposite the mesoderm's centre line (the dorsal one when it is centred): in
    # every body, on one meridian
    theta = furrow_angle(geo, apical_nodes[:, 0], apical_nodes[:, 1])
    meridian = rz[np.abs(np.abs(theta) - np.pi) < 1e-6]
    meridian = np.vstack([meridian, meridian * np.array([1.0, -1.0])])  # a quarter body holds z >= 0 only
    meridian = np.unique(np.round(meridian, 9), axis=0)
    meridian = meridian[np.argsort(meridian[:, 1])]
    ends = np.array([[0.0, -geo.length / 2], [0.0, geo.length / 2]])
    pts = np.vstack([ends[:1], meridian[(meridian[:, 0] > 1e-9)], ends[1:]])
    return FacetedRevolution(pts)
