"""The membrane's geometry: B-spline fit, derivatives, closest-point projection, the chart."""

import numpy as np
import pytest

from vfurrow_fenicsx.model.geometry import Outline, SampledCurve
from vfurrow_fenicsx.model.vitelline import (
    Circle,
    ClampedCubic,
    FacetedRevolution,
    MeridianCurve,
    MirrorPlane,
    SurfaceOfRevolution,
    apical_profile_points,
)


@pytest.fixture(scope="module")
def outline():
    return Outline(90.0, 250.0, 4.0)


@pytest.fixture(scope="module")
def surface(outline):
    return SurfaceOfRevolution(MeridianCurve(apical_profile_points(outline)))


def test_fit_matches_the_analytic_profile(outline, surface):
    t = np.linspace(0.0, 1.0, 20001)
    pts = surface.curve.spline(t)
    _, depth, _ = outline.project(pts[:, 0], pts[:, 1])
    assert np.max(np.abs(depth)) < 1e-5  # um, against a 90 um radius
    assert np.all(pts[:, 0] >= -1e-9)


def test_the_spline_is_the_complete_cubic_interpolant(surface):
    """Through every point, with the end slopes asked for, C2 at the nodes, and the same curve as
    scipy's interpolating B-spline of degree 3 with those end conditions (which it replaced)."""
    interpolate = pytest.importorskip("scipy.interpolate")
    curve = surface.curve
    pts, L = curve.spline(curve.t_nodes), curve.length
    assert np.allclose(pts, apical_profile_points(Outline(90.0, 250.0, 4.0)), rtol=0, atol=1e-12)
    assert np.allclose(curve.d1(np.array([0.0, 1.0])), [[L, 0.0], [-L, 0.0]], rtol=1e-12, atol=1e-9)
    inner = curve.t_nodes[1:-1]
    for nu in (0, 1, 2):
        left, right = curve.spline(inner - 1e-13, nu), curve.spline(inner + 1e-13, nu)
        assert np.max(np.abs(left - right)) < 1e-6 * np.max(np.abs(curve.spline(inner, nu)))
    reference = interpolate.make_interp_spline(curve.t_nodes, pts, k=3, bc_type=([(1, np.array([L, 0.0]))],
                                                                                  [(1, np.array([-L, 0.0]))]))
    t = np.linspace(0.0, 1.0, 5001)
    for nu in (0, 1, 2):
        scale = np.max(np.abs(reference(t, nu)))
        assert np.max(np.abs(curve.spline(t, nu) - reference(t, nu))) < 1e-10 * scale
    # a cubic is reproduced exactly, whatever the nodes
    nodes = np.sort(np.concatenate([[0.0, 1.0], np.random.default_rng(2).uniform(0, 1, 9)]))
    cubic = ClampedCubic(nodes, np.stack([nodes**3 - nodes, 2 * nodes**2], axis=1), np.array([-1.0, 0.0]), np.array([2.0, 4.0]))
    t = np.linspace(-0.1, 1.1, 101)
    assert np.allclose(cubic(t), np.stack([t**3 - t, 2 * t**2], axis=1), atol=1e-12)
    assert np.allclose(cubic(t, 2), np.stack([6 * t, 4 + 0 * t], axis=1), atol=1e-10)


@pytest.mark.parametrize("exponent, depth", [(4.0, 40.0), (2.0, 40.0), (8.0, 25.0), (4.0, 120.0)])
def test_the_nearest_sample_is_the_nearest(exponent, depth):
    """SampledCurve.nearest against every sample (the outline's 20001 and the membrane's 4001) for
    points on, inside and outside the curve, as deep as a thick shell's basal nodes and beyond."""
    outline = Outline(90.0, 250.0, exponent)
    membrane = MeridianCurve(apical_profile_points(outline))
    rng = np.random.default_rng(7)
    phi = rng.uniform(0.0, np.pi, 600)
    base = outline.point(phi)
    p = base - outline.normal(base) * rng.uniform(-depth / 4, depth, (len(phi), 1))
    p = np.vstack([p, base, [[0.0, -250.0], [0.0, 0.0], [1.0, 3.0]]])
    p[:, 0] = np.abs(p[:, 0])
    for samples in (outline.point(np.linspace(0.0, np.pi, 20001)), membrane.spline(np.linspace(0.0, 1.0, 4001))):
        found = SampledCurve(samples).nearest(p)
        dist = np.linalg.norm(samples[found] - p, axis=1)
        best = np.array([np.min(np.linalg.norm(samples - q, axis=1)) for q in p])
        assert np.array_equal(dist, best)
    with pytest.raises(ValueError, match="one way about the origin"):
        SampledCurve(samples[::-1])


def test_the_nearest_sample_of_a_point_with_two_near_feet():
    """A point near the centre of curvature of a squarish outline's shoulder has two local nearest
    points on it; the nearest end of a run is near the farther one (found by a review): the nearest
    sample is still the nearest. A point and its mirror image in the axis share it."""
    samples = Outline(90.0, 250.0, 12.0).point(np.linspace(0.0, np.pi, 20001))
    p = np.array([[38.96, 195.19], [-38.96, 195.19], [0.0, 0.0], [0.0, 240.0]])
    found = SampledCurve(samples).nearest(p)
    best = [int(np.argmin(np.linalg.norm(samples - np.abs(q), axis=1))) for q in p]
    assert list(found) == best


def test_derivatives_against_finite_differences(surface):
    rng = np.random.default_rng(3)
    t, th = rng.uniform(0.01, 0.99, 200), rng.uniform(-np.pi, np.pi, 200)
    S, S_t, S_th = surface.evaluate(t, th)
    h = 1e-6
    assert np.allclose((surface.evaluate(t + h, th)[0] - surface.evaluate(t - h, th)[0]) / (2 * h), S_t, atol=1e-5)
    assert np.allclose((surface.evaluate(t, th + h)[0] - surface.evaluate(t, th - h)[0]) / (2 * h), S_th, atol=1e-5)
    c2 = surface.curve.d2(t)
    fd2 = (surface.curve.spline(t + 1e-4) - 2 * surface.curve.spline(t) + surface.curve.spline(t - 1e-4)) / 1e-8
    assert np.allclose(fd2, c2, rtol=1e-4, atol=1e-2)


@pytest.mark.parametrize("offset", [0.0, 7.0, -12.0, 1e-6])
def test_projection_inside_outside_and_on(surface, offset):
    rng = np.random.default_rng(5)
    t, th = rng.uniform(0.005, 0.995, 300), rng.uniform(-np.pi, np.pi, 300)
    S = surface.evaluate(t, th)[0]
    n = surface.project(S).normal
    p = surface.project(S + offset * n)
    assert np.allclose(p.gap, offset, atol=1e-9) and np.allclose(p.foot, S, atol=1e-8)
    assert np.allclose(np.linalg.norm(p.normal, axis=1), 1.0)
    assert np.allclose(np.einsum("nai,ni->na", p.frame, p.normal), 0.0, atol=1e-12)


def test_projection_near_the_poles(surface):
    pts = np.array([[0.0, 0.0, -260.0], [0.0, 0.0, 240.0], [1e-4, 0.0, -249.0], [0.3, -0.2, 251.0]])
    p = surface.project(pts)
    assert np.allclose(p.gap, [10.0, -10.0, -1.0, 1.0], atol=2e-3)
    assert np.allclose(np.abs(p.foot[:, 2]), 250.0, atol=1e-2)
    # the pole is umbilic: both curvatures are -1 / (polar radius of curvature, 64.8 um)
    assert np.allclose(p.curvature[:2, 0, 0], p.curvature[:2, 1, 1]) and np.allclose(p.curvature[:2, 0, 0], -1 / 64.8, rtol=1e-3)


@pytest.mark.parametrize("make", ["bspline", "circle"])
def test_chart_second_derivative_is_the_curvature(surface, make):
    """S(q) = P(y + q_i t_i) has d2S/dq_i dq_j = h_ij n at q = 0 (the contact's curvature term)."""
    obstacle = surface if make == "bspline" else Circle(90.0)
    rng = np.random.default_rng(7)
    if make == "bspline":
        base = surface.evaluate(rng.uniform(0.05, 0.95, 5), rng.uniform(-np.pi, np.pi, 5))[0]
    else:
        a = rng.uniform(0, 2 * np.pi, 5)
        base = 90.0 * np.stack([np.cos(a), np.sin(a)], axis=1)
    p = obstacle.project(base)
    m, eps = p.frame.shape[1], 1e-3
    for i in range(m):
        for j in range(m):
            def S(a, b, i=i, j=j):
                return obstacle.project(base + a * p.frame[:, i] + b * p.frame[:, j]).foot
            d2 = (S(eps, eps) - S(eps, -eps) - S(-eps, eps) + S(-eps, -eps)) / (4 * eps**2) if i != j else \
                (S(eps, 0) - 2 * S(0, 0) + S(-eps, 0)) / eps**2
            assert np.allclose(np.einsum("ni,ni->n", d2, p.normal), p.curvature[:, i, j], rtol=1e-4, atol=1e-7)


def test_faceted_surface_has_kinks_and_no_curvature(outline):
    phi = np.linspace(0, np.pi, 41)
    faceted = FacetedRevolution(outline.point(phi))
    t = np.linspace(0.1, np.pi - 0.1, 400)
    x = np.concatenate([outline.point(t), np.zeros((400, 1))], axis=1)[:, [0, 2, 1]]
    p = faceted.project(x)
    assert np.all(p.curvature == 0) and np.all(p.gap >= -1e-9)  # the chords lie inside the convex outline
    assert len(np.unique(np.round(p.normal, 6), axis=0)) <= 41  # piecewise-constant normals


def test_mirror_plane():
    plane = MirrorPlane(0, 3)
    p = plane.project(np.array([[-1.0, 2.0, 3.0], [2.0, 0.0, 0.0]]))
    assert np.allclose(p.gap, [1.0, -2.0]) and np.allclose(p.foot[:, 0], 0) and np.allclose(p.normal, [[-1, 0, 0]] * 2)
