"""h, g, the cavity and the closure tau from the continuous section (docs/model.md, section 10), on
synthetic sections with known answers, and closure_tau on a run that closes."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.model.furrow import TOUCH, FlankSurface, closure_gap, furrow_shape
from vfurrow_fenicsx.model.sections import Section
from vfurrow_fenicsx.model.vitelline import Circle
from vfurrow_fenicsx.runs.observables import OBSERVABLES, ObservedStep
from vfurrow_fenicsx.runs.runner import run

# The two-circle furrow: the membrane is the circle of radius R; the section lies on it beyond
# the angle THETA0 from the ventral midline, and within it follows the circle of radius RHO that
# touches the membrane from inside at THETA0, down to the midline point M on x = 0.
R, RHO, THETA0, TOL = 100.0, 60.0, math.radians(37.3), 0.01
CENTRE = (R - RHO) * np.array([math.sin(THETA0), -math.cos(THETA0)])
ALPHA_M = math.asin(-CENTRE[0] / RHO)  # the inner circle's angle at M


def _e(angle):
    return np.stack([np.sin(angle), -np.cos(angle)], axis=-1)


def _pad(p):
    return np.hstack([p, np.zeros((len(p), 1))])


def two_circle_section(n: int, full: bool = False) -> Section:
    """Reference points every 90/n deg on the circle R (circumferential index k); current points
    on the inner circle (its angle linear in the reference angle) within THETA0, on R beyond."""
    k = np.arange(-n if full else 0, n + 1)
    phi = np.abs(k) * math.radians(90.0) / n
    alpha = ALPHA_M + (THETA0 - ALPHA_M) * phi / THETA0
    x = np.where((phi <= THETA0)[:, None], CENTRE + RHO * _e(alpha), R * _e(phi))
    X = R * _e(phi)
    x[k < 0, 0] *= -1.0  # the left side (a full body) is the mirror image
    X[k < 0, 0] *= -1.0
    return Section(k, _pad(x), _pad(X))


M = CENTRE + RHO * _e(ALPHA_M)
H_MEMBRANE = R - float(np.linalg.norm(M))
# where |x| = R - 10 tolerance on the inner circle: the detachment threshold's crossing
_cos = ((R - 10 * TOL) ** 2 - (R - RHO) ** 2 - RHO**2) / (2 * (R - RHO) * RHO)
G_MEMBRANE = 2 * (CENTRE[0] + RHO * math.sin(THETA0 - math.acos(_cos)))
# without the membrane the lips are the inner circle's lowest points
LIP = CENTRE + np.array([0.0, -RHO])
G_FREE, H_FREE = 2 * LIP[0], M[1] - LIP[1]
REFINEMENTS = (10, 20, 40, 80, 160)


def _first_on_node_g(sec: Section) -> float:
    """The nodal g of before: twice the x of the first section node on the membrane."""
    gap = Circle(R).project(sec.x[:, :2]).gap
    return 2 * sec.x[np.flatnonzero(gap > -10 * TOL)[0], 0]


def test_g_on_the_membrane_converges_where_the_nodal_g_steps():
    errors, nodal = [], []
    for n in REFINEMENTS:
        sec = two_circle_section(n)
        shape = furrow_shape(sec, Circle(R), TOL)
        assert shape["h"] == pytest.approx(H_MEMBRANE, rel=1e-12)  # M is a section point
        errors.append(abs(shape["g"] - G_MEMBRANE))
        nodal.append(abs(_first_on_node_g(sec) - G_MEMBRANE))
        full = furrow_shape(two_circle_section(n, full=True), Circle(R), TOL)
        for key in ("h", "g", "h_over_g", "furrow_closed", "cavity_area"):
            assert full[key] == pytest.approx(shape[key], rel=1e-12, abs=1e-12), key
    # measured: 0.26, 0.12, 0.018, 0.0072, 0.0019 um (about second order); the nodal g
    # stays 5.41 um off from n = 10 to 40 (the same node is the first one on), then 2.2, 0.59
    assert all(a > b for a, b in zip(errors, errors[1:])), errors
    assert errors[0] < 0.3 and errors[-1] < 3e-3, errors
    assert nodal[0] == pytest.approx(nodal[2], rel=1e-9) and nodal[0] > 5.0, nodal
    assert all(e < v / 20 for e, v in zip(errors[1:], nodal[1:])), (errors, nodal)


def test_lips_without_the_membrane_converge_where_the_nodal_lips_step():
    g_err, h_err, nodal = [], [], []
    for n in REFINEMENTS:
        sec = two_circle_section(n)
        shape = furrow_shape(sec)
        g_err.append(abs(shape["g"] - G_FREE))
        h_err.append(abs(shape["h"] - H_FREE))
        lowest = 1 + np.argmin(sec.x[1:, 1])
        nodal.append(abs(2 * sec.x[lowest, 0] - G_FREE))
        full = furrow_shape(two_circle_section(n, full=True))
        for key in ("h", "g", "h_over_g", "furrow_closed", "cavity_area"):
            assert full[key] == pytest.approx(shape[key], rel=1e-12, abs=1e-12), key
    # measured: g 0.14, 0.013, 0.0021, 7.5e-5, 1.8e-5 um; h 4e-3 .. 1e-8 um; nodal g 11.9, 3.57,
    # 3.57, 0.29, 0.29 um
    assert g_err[-1] < 1e-4 and h_err[-1] < 1e-6, (g_err, h_err)
    assert all(a > b for a, b in zip(g_err, g_err[1:])), g_err
    assert nodal[1] == pytest.approx(nodal[2]) and nodal[3] == pytest.approx(nodal[4])
    assert all(e < v / 20 for e, v in zip(g_err, nodal)), (g_err, nodal)


def test_a_round_section_has_no_furrow():
    k = np.arange(0, 41)
    X = _pad(R * _e(k * math.pi / 40))
    shape = furrow_shape(Section(k, X.copy(), X))
    assert shape == {"h": 0.0, "g": 0.0, "h_over_g": 0.0, "furrow_closed": 0.0, "cavity_area": 0.0}


# ------------------------------------------------------------------------- the cavity
A, Y_C = 10.0, -50.0  # the cavity: a half disc of radius A about (0, Y_C), M at its top


def closed_flank(n: int, zipped_first: bool = False, cross: bool = False) -> np.ndarray:
    """A right flank from M: (optionally 3 points held on x = 0 first), the half circle of radius A
    back to x = 0 in n chords (with ``cross``: its last chord crosses x = 0 half-way along the
    arc's last step), a zipped stretch on x = 0, then out to the lowest point (the lip) and up."""
    top = Y_C + A
    pts = [np.array([0.0, top + d]) for d in (6.0, 4.0, 2.0)] if zipped_first else []
    t = np.arange(n + 1) * math.pi / (n - 0.5 if cross else n)
    pts += list(np.stack([A * np.sin(t), Y_C + A * np.cos(t)], axis=-1))
    if not cross:
        pts += [np.array([0.0, Y_C - A - d]) for d in (2.0, 4.0)]
    pts += [np.array(p) for p in ((5.0, -80.0), (20.0, -95.0), (40.0, -100.0), (60.0, -98.0), (80.0, -90.0))]
    return np.array(pts)


def _flank_section(flank: np.ndarray, full: bool) -> Section:
    if full:
        pts = np.vstack([flank[:0:-1] * np.array([-1.0, 1.0]), flank])
        k = np.arange(len(pts)) - (len(flank) - 1)
    else:
        pts, k = flank, np.arange(len(flank))
    x = _pad(pts)
    return Section(k, x, x.copy())


@pytest.mark.parametrize("zipped_first", [False, True])
@pytest.mark.parametrize("full", [False, True])
def test_cavity_area_of_a_half_disc(zipped_first, full):
    for n in (4, 16, 64):
        shape = furrow_shape(_flank_section(closed_flank(n, zipped_first), full))
        # the inscribed polygon of the disc (both halves), exactly
        assert shape["cavity_area"] == pytest.approx(A**2 * n * math.sin(math.pi / n), rel=1e-12)
        assert shape["furrow_closed"] == 1.0 and shape["h"] > 0
    assert shape["cavity_area"] == pytest.approx(math.pi * A**2, rel=2e-3)


def test_cavity_of_flanks_that_pass_through_each_other():
    """A full body has no closure contact: the flanks cross; the cavity ends where they meet."""
    areas = []
    for n in (8, 32, 128):
        half = furrow_shape(_flank_section(closed_flank(n, cross=True), full=False))
        full = furrow_shape(_flank_section(closed_flank(n, cross=True), full=True))
        assert full["cavity_area"] == pytest.approx(half["cavity_area"], rel=1e-12)
        assert full["furrow_closed"] == 1.0
        areas.append(full["cavity_area"])
    errors = [abs(a - math.pi * A**2) for a in areas]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3 * math.pi * A**2, errors


def test_an_open_furrow_has_no_cavity():
    flank = closed_flank(16)
    flank[:, 0] += np.where(flank[:, 0] < 30, 1.0, 0.0) * (np.arange(len(flank)) > 0)  # 1 um off the plane
    shape = furrow_shape(_flank_section(flank, full=False))
    assert shape["furrow_closed"] == 0.0 and shape["cavity_area"] == 0.0 and shape["h"] > 0


@pytest.mark.parametrize("full", [False, True])
def test_the_closure_gap_is_the_flanks_least_distance_from_the_plane(full):
    """furrow_closed is closure_gap <= TOUCH: the function a closure sensitivity differentiates."""
    flank = closed_flank(16)
    for offset in (1.0, 1e-3, 2 * TOUCH, 0.0):
        moved = flank.copy()
        moved[1:, 0] += offset
        section = _flank_section(moved, full)
        gap, where = closure_gap(section)
        assert gap == pytest.approx(offset, abs=1e-12)  # the points on the plane, moved off it
        assert section.x[where, 0] * (1 if section.circ[where] >= 0 else -1) == gap
        assert furrow_shape(section)["furrow_closed"] == float(gap <= TOUCH)


def test_a_full_bodys_flanks_close_by_their_own_distance_within_the_reach():
    """A full body's closure is its two flanks' meeting, not the mirror plane's: a furrow shifted
    0.3 um off x = 0 (its flanks meeting at x = 0.3, not 0) is closed; flanks 0.012 um apart close
    within a reach of 0.015 um (the apical self-contact's 1.5 c) and not within 0.01; closure_gap
    is half their distance, and its point is a flank point where they are closest."""
    flank = closed_flank(16)
    section = _flank_section(flank, True)
    for shift in (0.3, -0.3):
        moved = Section(section.circ, section.x + [shift, 0.0, 0.0], section.X)
        assert closure_gap(moved)[0] == pytest.approx(0.0, abs=1e-12)
        assert furrow_shape(moved)["furrow_closed"] == 1.0
    apart = section.x.copy()
    apart[section.circ > 0, 0] += 0.012  # the right flank 0.012 um off the left one
    apart = Section(section.circ, apart, section.X)
    gap, where = closure_gap(apart)
    assert gap == pytest.approx(0.006, abs=1e-12) and section.circ[where] != 0
    assert abs(apart.x[where, 0]) == pytest.approx(0.012 if section.circ[where] > 0 else 0.0, abs=1e-12)
    assert furrow_shape(apart, reach=0.015)["furrow_closed"] == 1.0
    assert furrow_shape(apart, reach=0.01)["furrow_closed"] == 0.0
    assert furrow_shape(apart)["furrow_closed"] == 0.0
    # the cavity between the flanks held apart: the half disc's and the 0.012 um strip beside it
    # down to the zipped stretch's end (the cavity of a full body with self-contact was 0: no
    # flank point is on x = 0)
    disc = A**2 * 16 * math.sin(math.pi / 16)
    assert furrow_shape(apart, reach=0.015)["cavity_area"] == pytest.approx(disc + 0.012 * (2 * A + 4), rel=1e-3)
    assert furrow_shape(apart, reach=0.01)["cavity_area"] == 0.0


def test_an_apical_surface_squeezed_along_itself_at_the_midline_is_not_closed():
    """At M the apical surface of a strongly constricted furrow is squeezed along itself (section
    points 0.006 um apart on the default 2D ring at alpha 2, tau 1.64): its first points either
    side are within the contact's reach of each other, but the flanks run apart there (walked out
    from M, one goes +x, the other -x), so they do not face each other and the furrow is open,
    as the contact, which pairs only facing facets, has no pair there either."""
    right = np.array([[0.0, 0.0], [0.006, -1e-4], [0.012, -2e-4], [0.018, -3e-4], [3.0, -5.0], [6.0, -20.0],
                      [20.0, -15.0]])
    left = right[:0:-1] * [-1.0, 1.0]
    pts = np.vstack([left, right])
    k = np.arange(len(pts)) - (len(right) - 1)
    section = Section(k, _pad(pts), _pad(pts))
    gap, _ = closure_gap(section)
    assert gap == pytest.approx(0.018, rel=1e-2)  # the first facing segments, from r3 and l3
    assert furrow_shape(section, reach=0.015)["furrow_closed"] == 0.0


def test_a_3d_full_bodys_flanks_meet_in_space_not_in_their_plane():
    """The flanks of a 3D section whose points at one reference z lie at different deformed z (a
    tilted furrow, model.crossings) meet only where they do in space: 1 um apart in z, touching in
    x-y, they are open; the same flanks at one z are closed."""
    section = _flank_section(closed_flank(16), True)
    tilted = section.x.copy()
    tilted[section.circ > 0, 2] += 1.0
    assert closure_gap(Section(section.circ, tilted, section.X))[0] == pytest.approx(0.5, abs=1e-12)
    assert furrow_shape(Section(section.circ, tilted, section.X), reach=0.015)["furrow_closed"] == 0.0
    assert furrow_shape(section, reach=0.015)["furrow_closed"] == 1.0


def _swept_surface(section: Section, x: np.ndarray, levels: np.ndarray) -> FlankSurface:
    """The section's curve swept along z by ``levels`` about each point's own z: the apical surface
    of both flanks (circumferential lines the section's, axial lines the levels), triangulated."""
    order = np.argsort(section.circ)
    n, rows = len(order), []
    nodes = np.vstack([x[order] + [0.0, 0.0, dz] for dz in levels])
    structure = np.vstack([np.c_[section.circ[order], np.full(n, k)] for k in range(len(levels))])
    for k in range(len(levels) - 1):
        for i in range(n - 1):
            a, b, c, d = k * n + i, k * n + i + 1, (k + 1) * n + i + 1, (k + 1) * n + i
            rows += [(a, b, c), (a, c, d)]
    return FlankSurface(nodes, np.array(rows), structure)


def test_a_tilted_3d_furrows_flank_meets_the_other_flanks_surface():
    """A tilted furrow's section points at one reference z touch the other flank at another material
    z (model.crossings): the right flank 1 um up in z from the left one is open by the two curves,
    and closed where the left flank's surface (both flanks' curves swept from -2 to 2 um about their
    own z) holds the right flank's points (their zipped stretch on x = 0): the gap is theirs to it, 0,
    a point's own flank's triangles left out. The same flanks 1 um apart in x too are open with the
    surface: the gap is half of that 1 um."""
    section = _flank_section(closed_flank(16), True)
    tilted = section.x.copy()
    tilted[section.circ > 0, 2] += 1.0
    tilted = Section(section.circ, tilted, section.X)
    surface = _swept_surface(tilted, tilted.x, np.array([-2.0, 0.0, 2.0]))
    assert furrow_shape(tilted, reach=0.015)["furrow_closed"] == 0.0
    gap, where = closure_gap(tilted, surface=surface)
    assert gap == pytest.approx(0.0, abs=1e-12) and section.circ[where] != 0
    shape = furrow_shape(tilted, reach=0.015, surface=surface)
    assert shape["furrow_closed"] == 1.0
    # the cavity up to the outermost meeting: the half disc's
    assert shape["cavity_area"] == pytest.approx(A**2 * 16 * math.sin(math.pi / 16), rel=1e-12)
    apart = tilted.x.copy()
    apart[section.circ > 0, 0] += 1.0
    apart = Section(section.circ, apart, section.X)
    surface = _swept_surface(apart, apart.x, np.array([-2.0, 0.0, 2.0]))
    gap, _ = closure_gap(apart, surface=surface)
    assert gap == pytest.approx(0.5, abs=1e-9)
    assert furrow_shape(apart, reach=0.015, surface=surface)["furrow_closed"] == 0.0


def test_cavity_with_the_membrane():
    """The flanks are the section before the first point on the membrane (the circle R here)."""
    n = 16
    t = np.arange(n + 1) * math.pi / n
    lobe = np.stack([A * np.sin(t), Y_C + A * np.cos(t)], axis=-1)
    edge = R * _e(math.radians(30.0))
    down = np.array([0.0, Y_C - A - 5.0]) + np.linspace(0.0, 1.0, 6)[:, None] * (edge - [0.0, Y_C - A - 5.0])
    on = R * _e(np.radians(np.arange(35.0, 95.0, 5.0)))
    pts = np.vstack([lobe, down, on])
    x = _pad(pts)
    shape = furrow_shape(Section(np.arange(len(pts)), x, x.copy()), Circle(R), TOL)
    assert shape["h"] == pytest.approx(R + Y_C + A)  # M = (0, Y_C + A)
    assert shape["cavity_area"] == pytest.approx(A**2 * n * math.sin(math.pi / n), rel=1e-12)
    assert shape["furrow_closed"] == 1.0


# ------------------------------------------------------------------------- closure tau
def test_closure_tau_is_kept_when_the_furrow_opens_again():
    closure_tau, state, seen = OBSERVABLES["closure_tau"], {}, []
    for tau, closed in ((0.5, 0.0), (1.0, 1.0), (1.5, 0.0), (2.0, 1.0)):
        step = ObservedStep(None, tau, None, state)
        step.cached("section", lambda sim, closed=closed: {"furrow_closed": closed})  # the section's answer at this step
        seen.append(closure_tau(step))
    assert math.isnan(seen[0]) and seen[1:] == [1.0, 1.0, 1.0]


@pytest.mark.slow
def test_closure_tau_of_a_run_that_closes(tmp_path):
    # the scene of test_contact.py's test_furrow_closes_on_the_mirror_plane: its flanks first meet
    # in the step to tau 1.4; closure_tau is located inside that step (runs.closure)
    res = run(scene(COARSE_2D, "active.rate_ac=1.0", "load.tau_end=1.6", "load.steps=8", "load.check_node_det_F=false"),
              tmp_path, MPI.COMM_WORLD)
    assert res.ok
    first = next(r["tau"] for r in res.rows if r["furrow_closed"] == 1.0)
    assert first == pytest.approx(1.4)
    located = res.record["closure_bisection"]["closure_tau"]
    assert first - 0.2 < located < first
    for r in res.rows:
        if r["tau"] < first - 1e-12:
            assert math.isnan(r["closure_tau"])
        else:
            assert r["closure_tau"] == located
        assert r["cavity_area"] >= 0.0
    header = (tmp_path / "observables.csv").read_text().splitlines()[0].split(",")
    assert header.index("closure_tau") == header.index("furrow_closed") + 1
    assert header.index("cavity_area") == header.index("closure_tau") + 1
