"""Self-contact (model/self_contact.py): the node-to-segment terms are the exact derivatives of
their energy, a full ring closes by the contact of its flanks at the half ring's closure tau
and never passes through itself (checked from the written fields), on 1 and 2 ranks."""

import numpy as np
import pytest
from mpi4py import MPI

from conftest import jacobian_mismatch, written_crossings
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model import self_contact
from vfurrow_fenicsx.model.sections import segment_crossings
from vfurrow_fenicsx.model.self_contact import (
    ONSET,
    SHARE_KEPT,
    XI_MARGIN,
    closest_features,
    find_pairs,
    pair_terms,
    penalty_law,
    step_fraction,
)
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.model.smooth_surface import patch_terms
from vfurrow_fenicsx.runs.runner import run

# the paper's ring at size 6, alpha 2: its flanks meet at tau 1.668, before its located fold at 1.72
CLOSING = ["preset=paper", "mesh.size=6", "active.alpha=2", "load.tau_end=1.71", "load.steps=9"]


def _scene(*extra):
    return load_scene("configs/cross_section_2d.yaml", [*CLOSING, *extra])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_pair_terms_are_the_derivatives_of_the_gap(sign):
    rng = np.random.default_rng(3)
    z = np.array([0.3, -0.1, 0.0, 0.0, 1.0, 0.2]) + 0.02 * rng.standard_normal(6)
    f = lambda z: pair_terms(z[:2], z[2:].reshape(2, 2), sign)  # noqa: E731
    g, w, G, H = f(z)
    # below the segment: outside for the right-hand normal (sign 1)
    assert 0 < w[1] < 1 and w.sum() == pytest.approx(1) and np.sign(g) == sign
    h = 1e-6
    dG = np.array([(f(z + h * e)[0] - f(z - h * e)[0]) / (2 * h) for e in np.eye(6)])
    dH = np.array([(f(z + h * e)[2] - f(z - h * e)[2]) / (2 * h) for e in np.eye(6)])
    assert np.abs(G - dG).max() < 1e-9 and np.abs(H - dH).max() < 1e-8
    assert np.array_equal(H, H.T)
    # a rigid motion moves no gap: the gradient sums to zero over the three nodes
    assert np.abs(G.reshape(3, 2).sum(axis=0)).max() < 1e-14


def _contact_terms(x, k, sign, depth, clearance):
    """The self-contact energy's gradient and Hessian of the polyline x (open), from its pairs
    within the penalty's reach and the model's law (``penalty_law``)."""
    n = len(x)
    seg = np.arange(n - 1)
    found = find_pairs(x, np.stack([seg, seg + 1], axis=1), sign, depth, (1 + ONSET) * clearance)
    grad, hess = np.zeros(2 * n), np.zeros((2 * n, 2 * n))
    if len(found.slave):
        g, _, G, H = pair_terms(x[found.slave], x[found.facet], sign, found.feature)
        _, slope, stiffness = penalty_law(g, clearance)
        for p, nodes in enumerate(np.concatenate([found.slave[:, None], found.facet], axis=1)):
            dofs = np.concatenate([[2 * i, 2 * i + 1] for i in nodes])
            kw = k * found.coefficient[p]
            grad[dofs] += kw * slope[p] * G[p]
            hess[np.ix_(dofs, dofs)] += kw * (stiffness[p] * np.outer(G[p], G[p]) + slope[p] * H[p])
    return found, grad, hess


def _contact_energy(x, k, clearance):
    n = len(x)
    seg = np.arange(n - 1)
    found = find_pairs(x, np.stack([seg, seg + 1], axis=1), -1.0, 2.0, (1 + ONSET) * clearance)
    return float(np.sum(k * found.coefficient * penalty_law(found.gap, clearance)[0]))


def _node_energy(x, facets, node, clearance, depth=0.5, model_law=False):
    """One node's self-contact energy over k_s, sum_c w_c e(g_c), its gradient in the node's
    position (the pairs' terms) and its pairs: e the plain quadratic (g - c)^2 / 2 within c (the
    tests of the pairs' geometry: their weights count the surface once whatever e is), or with
    ``model_law`` the model's ``penalty_law`` within its reach, (1 + ONSET) c."""
    found = find_pairs(x, facets, 1.0, depth, (1 + ONSET) * clearance if model_law else clearance)
    p = np.flatnonzero(found.slave == node)
    d = x.shape[1]
    energy, grad = 0.0, np.zeros(d)
    if len(p):
        g, _, G, _ = pair_terms(x[found.slave[p]], x[found.facet[p]], 1.0, found.feature[p])
        e, slope, _ = penalty_law(g, clearance) if model_law else ((g - clearance) ** 2 / 2, g - clearance, None)
        energy = float(np.sum(found.coefficient[p] * e))
        grad = np.einsum("p,p,pi->i", found.coefficient[p], slope, G[:, :d])
    return energy, grad, found.take(p)


def _plane(nx=4, tilt=0.0):
    """A triangulated square of nx x nx nodes, 1 um apart, its squares split along alternating
    diagonals, at z = tilt |y - 1.5| (a valley along y = 1.5 for tilt > 0), outward normals up;
    and a node above it whose own triangle faces down at it: the nodes, the facets, the node."""
    X = [[i, 0.5 * j, tilt * abs(0.5 * j - 1.5)] for j in range(2 * nx - 1) for i in range(nx)]
    rows = 2 * nx - 1
    facets = []
    for j in range(rows - 1):
        for i in range(nx - 1):
            a, b, c, e = j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i
            facets += [[a, b, c], [a, c, e]] if (i + j) % 2 else [[a, b, e], [b, c, e]]
    node = len(X)
    X += [[1.5, 1.5, 0.5], [2.5, 3.5, 1.5], [3.5, 2.5, 1.5]]
    facets.append([node, node + 1, node + 2])
    return np.array(X, dtype=float), np.array(facets), node


def test_the_penalty_law_is_the_quadratic_inside_its_onset_zero_beyond_it_and_c2_between():
    """penalty_law: e = (c - g)^2 / 2 + const below (1 - ONSET) c, 0 above (1 + ONSET) c; its
    slope and stiffness are e's derivatives (central differences), continuous at both ends of the
    onset, where the plain quadratic's stiffness jumps from 0 to 1 at g = c."""
    c = 0.01
    eps = ONSET * c
    g = np.linspace(-0.5 * c, 2 * c, 2001)
    e, slope, stiffness = penalty_law(g, c)
    deep, far = g <= c - eps, g > c + eps + 1e-12
    assert np.allclose(e[deep] - (c - g[deep]) ** 2 / 2, eps ** 2 / 6, rtol=0, atol=1e-16)
    assert np.allclose(slope[deep], g[deep] - c, rtol=0, atol=1e-15) and np.all(stiffness[deep] == 1.0)
    assert np.all(e[far] == 0) and np.all(slope[far] == 0) and np.all(stiffness[far] == 0)
    h = 1e-7
    fd_slope = (penalty_law(g + h, c)[0] - penalty_law(g - h, c)[0]) / (2 * h)
    fd_stiffness = (penalty_law(g + h, c)[1] - penalty_law(g - h, c)[1]) / (2 * h)
    assert np.abs(fd_slope - slope).max() < 1e-9
    assert np.abs(fd_stiffness - stiffness).max() < 1e-5
    for edge in (c - eps, c + eps):  # C2: the stiffness meets its neighbours' at the onset's ends
        below, above = penalty_law(np.array([edge - 1e-9, edge + 1e-9]), c)[2]
        assert abs(below - above) < 1e-6
    # within the onset the force is the plain law's smoothed: at least it, and at most eps / 4 above
    excess = -slope - np.clip(c - g, 0, None)
    assert excess.min() > -1e-15 and excess.max() == pytest.approx(eps / 4, rel=1e-3)


def test_a_node_resting_just_outside_the_clearance_is_held_by_newtons_first_step():
    """A node 1.05 clearances above a triangulated plane, tethered there and pushed down by a load
    that would move it 2 um unresisted: at 1.05 c it has a pair (the onset begins at (1 + ONSET) c)
    and Newton's matrix its stiffness, so Newton stops it in front of the plane in a few
    iterations; with the plain quadratic (no stiffness until g < c) the first step takes the node
    2 um through the plane (the default mesh's full 3D body's stall, docs/model.md section 9)."""
    X, facets, node = _plane()
    c, k, tether, load = 0.01, 1e4, 1.0, 2.0
    start = np.array([1.7, 1.3, 1.05 * c])
    x = X.copy()
    x[node] = start

    def terms(x):
        found = find_pairs(x, facets, 1.0, 0.5, (1 + ONSET) * c)
        on = found.slave == node
        grad = tether * (x[node] - start) + np.array([0.0, 0.0, load])
        hess = tether * np.eye(3)
        if on.any():
            g, _, G, H = pair_terms(x[node][None].repeat(on.sum(), 0), x[found.facet[on]], 1.0, found.feature[on])
            _, slope, stiffness = penalty_law(g, c)
            w = found.coefficient[on]
            grad = grad + np.einsum("p,p,pi->i", k * w, slope, G[:, :3])
            hess = hess + np.einsum("p,pij->ij", k * w, stiffness[:, None, None] * G[:, :3, None] * G[:, None, :3]
                                    + slope[:, None, None] * H[:, :3, :3])
        return on.any(), grad, hess

    pressed, grad, hess = terms(x)
    assert pressed and hess[2, 2] > 0.4 * k  # the onset's stiffness at 1.05 c: (0.5 - 0.05) / (2 * 0.5) k
    iterations = 0
    while np.linalg.norm(grad) >= 1e-10 * load and iterations < 20:
        x[node] -= np.linalg.solve(hess, grad)
        iterations += 1
        assert x[node, 2] > 0  # never through the plane
        pressed, grad, hess = terms(x)
    assert iterations <= 6 and pressed
    assert c < x[node, 2] < (1 + ONSET) * c  # held by the onset's weak part: the load is light
    assert x[node, :2] == pytest.approx(start[:2])  # over a facet's inside the plane pushes straight up


def test_a_v_pressed_shut_never_crosses_and_its_contact_balances_the_load():
    """A V of two flanks 1 um apart at the top, its left flank pressed onto the right one by a
    load on each node against a tether, in 20 load steps solved by Newton with the contact's own
    gradient and Hessian: no converged step crosses, each pair's forces sum to zero, the contact
    carries the load less the tethers' share, the pressed nodes stop in front of the other flank
    within the penalty's reach (the model's law, ``penalty_law``)."""
    depth_y = np.linspace(10.0, 0.0, 11)
    # down the left flank, its nodes between the right flank's (a vertex pressed on a vertex
    # has two segments of equal gap, where the energy has a kink)
    left = np.stack([-0.5 * (depth_y - 0.3) / 10 - 1e-3, depth_y - 0.3], axis=1)[:-1]
    right = np.stack([0.5 * depth_y[::-1] / 10 + 1e-3, depth_y[::-1]], axis=1)  # up the right one
    X = np.vstack([left, [[0.0, -0.3]], right])  # the tip below both
    n, free = len(X), np.arange(1, 10)  # the left flank's nodes but its top
    k, tether, clearance, load = 1e3, 1.0, 0.01, 2.0  # unresisted, the load would move a node 2 um
    fixed = np.concatenate([[2 * i, 2 * i + 1] for i in np.setdiff1d(np.arange(n), free)])
    dofs = np.concatenate([[2 * i, 2 * i + 1] for i in free])
    x = X.copy()
    for step in range(1, 21):  # load steps, as the model's: each converged state is checked
        f = np.zeros(2 * n)
        f[2 * free] = load * step / 20  # towards the right flank
        for _ in range(30):
            found, grad, hess = _contact_terms(x, k, -1.0, 2.0, clearance)  # the tissue outside the V
            r = grad + tether * (x - X).ravel() - f
            r[fixed] = 0.0
            if np.abs(r).max() < 1e-9:  # of loads of 0.1 to 2
                break
            move = np.zeros(2 * n)
            move[dofs] = -np.linalg.solve(hess[np.ix_(dofs, dofs)] + tether * np.eye(len(dofs)), r[dofs])
            # backtracking on the energy, as the model's SNES line search: a full step into a
            # stiff penalty overshoots, and the active set then cycles
            def energy(y, f=f):
                return _contact_energy(y, k, clearance) + tether / 2 * np.sum((y - X) ** 2) - f @ y.ravel()

            scale = 1.0
            while energy(x + scale * move.reshape(-1, 2)) > energy(x) + 1e-4 * scale * (r @ move) and scale > 1e-6:
                scale /= 2
            x = x + scale * move.reshape(-1, 2)
        assert np.abs(r).max() < 1e-9
        assert segment_crossings(x[:-1], x[1:]) == 0, step  # no converged step passes through
    assert len(found.slave) >= len(free)
    # each pair's three forces sum to zero, so the whole contact does too
    g, _, G, _ = pair_terms(x[found.slave], x[found.facet], -1.0)
    assert np.abs(G.reshape(-1, 3, 2).sum(axis=1)).max() < 1e-12
    assert np.abs(grad.reshape(-1, 2).sum(axis=0)).max() < 1e-9
    # the contact carries the load less the tethers' share
    carried = -grad.reshape(-1, 2)[free].sum(axis=0)
    assert carried[0] == pytest.approx(-(load * len(free) - tether * (x - X)[free, 0].sum()), rel=1e-8)
    assert -carried[0] > 0.5 * load * len(free)  # most of it
    gaps = g[np.isin(found.slave, free)]
    # under these loads the nodes rest in the onset (c to 1.5 c), where the plain spring pressed them inside c
    assert np.all(gaps > 0) and np.all(gaps < (1 + ONSET) * clearance) and np.any(gaps > clearance)
    # the Hessian is the gradient's derivative (the pairs fixed by a small move)
    rng = np.random.default_rng(1)
    d = rng.normal(size=2 * n)
    h = 1e-7
    fd = (_contact_terms(x + h * d.reshape(-1, 2), k, -1.0, 2.0, clearance)[1]
          - _contact_terms(x - h * d.reshape(-1, 2), k, -1.0, 2.0, clearance)[1]) / (2 * h)
    assert np.abs(fd - hess @ d).max() < 1e-5 * np.abs(hess @ d).max()
    assert np.array_equal(hess, hess.T)


def test_the_auto_surfaces_follow_the_body():
    assert _scene("geometry.symmetry=full").self_contact_surfaces == ["apical"]
    assert _scene("geometry.symmetry=half").self_contact_surfaces == []  # the mirror plane closes it
    layered = ["mesh.layers=2", "geometry.border_width=8"]
    assert _scene("geometry.symmetry=half", *layered).self_contact_surfaces == ["basal"]
    assert _scene("geometry.symmetry=full", *layered).self_contact_surfaces == ["apical", "basal"]
    assert _scene("geometry.symmetry=full", "self_contact.surfaces=none").self_contact_surfaces == []
    # 3D: the full body's flanks as in 2D, on the full body's own mesh of the preset (3 um lips: the
    # default's 2.25 um ones stop at tau 1.46, docs/model.md section 9); the basal surface by name only
    full = load_scene("configs/alpha4.yaml", ["geometry.symmetry=full"])
    assert full.self_contact_surfaces == ["apical"]
    assert (full.mesh.circumferential, full.mesh.size_dorsal, full.mesh.axial) == (3.0, 8.0, 16.0)
    assert "on the default preset's mesh for a full 3D body (mesh.size_circumferential=3" in full.body_reason
    # resolved as the body is, so that run.json says what ran and a folder resumes with it
    assert full.self_contact.surfaces == "apical" and full.to_dict()["self_contact"]["surfaces"] == "apical"
    assert load_scene("configs/alpha4.yaml").self_contact.surfaces == "none"
    turned = load_scene("configs/alpha4.yaml", ["geometry.mesoderm_center=20"])  # auto: the full body
    assert turned.geometry.symmetry == "full" and turned.self_contact_surfaces == ["apical"]
    assert turned.mesh.circumferential == 3.0
    assert load_scene("configs/alpha4.yaml").mesh.circumferential == 2.25  # the quarter body keeps the default's
    fast = load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "preset=fast"])  # 16 um facets, not 24
    assert (fast.mesh.circumferential, fast.mesh.size_dorsal, fast.mesh.axial) == (4.0, 12.0, 16.0)
    assert load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "preset=accurate"]).mesh.circumferential == 2.25
    # a size the scene sets itself wins, and so does its own uniform mesh
    own = load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size_circumferential=2.25"])
    assert own.mesh.circumferential == 2.25 and "preset's mesh" not in own.body_reason
    assert load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=10"]).mesh.circumferential == 10
    assert load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "vitelline.closure=false"]
                      ).self_contact_surfaces == []
    assert load_scene("configs/alpha4.yaml", ["geometry.symmetry=half", "mesh.layers=2", "geometry.border_width=8"]
                      ).self_contact_surfaces == []
    assert load_scene("configs/alpha4.yaml", ["self_contact.surfaces=apical"]).self_contact_surfaces == ["apical"]


def _tent():
    """A flat surface of two triangles in the plane z = 0 (normal +z) and a node above it, 1 um
    up, whose own two-triangle patch faces down at it (normal -z): the nodes and the facets."""
    x = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0],  # the lower surface
                  [1, 1, 1], [3, 1, 1.5], [1, 3, 1.5]], dtype=float)  # the node and its patch above
    facets = np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5]])
    return x, facets


def test_a_step_through_a_facet_is_cut_where_the_node_keeps_its_share_of_the_gap():
    """A Newton step that would take a node from 1 um in front of a facet to 1 um behind it is cut
    where the node keeps SHARE_KEPT of its gap; a node already in contact may go half its way to
    the contact's depth; a step beside the facet, or away from it, is whole."""
    x0, facets = _tent()
    depth, clearance = 1.0, 0.01
    through = x0.copy()
    through[4, 2] = -1.0  # the node straight down through the lower surface
    assert step_fraction(x0, through, facets, 1.0, depth, clearance) == pytest.approx(
        (1 - SHARE_KEPT) / 2, abs=1e-4)
    # the same move of the lower surface up through the node: the same fraction (the gap is relative)
    up = x0.copy()
    up[:4, 2] = 2.0
    assert step_fraction(x0, up, facets, 1.0, depth, clearance) == pytest.approx((1 - SHARE_KEPT) / 2, abs=1e-4)
    beside = x0.copy()
    beside[4] = [6.0, 1.0, -1.0]  # down past the surface's edge, 3 um to the side of it
    assert step_fraction(x0, beside, facets, 1.0, depth, clearance) == 1.0
    away = x0.copy()
    away[4, 2] = 3.0
    assert step_fraction(x0, away, facets, 1.0, depth, clearance) == 1.0
    pressed = x0.copy()
    pressed[4, 2] = 0.005  # inside the clearance: in contact
    deeper = pressed.copy()
    deeper[4, 2] = -0.995
    t = step_fraction(pressed, deeper, facets, 1.0, depth, clearance)
    assert pressed[4, 2] - t * 1.0 == pytest.approx(0.5 * (0.005 - depth), abs=1e-4)


def _two_sheets(nx: int, ny: int, wave: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Two wavy sheets of nx x ny nodes (spacing 1 um) 2 um apart, triangulated, the lower one
    facing up and the upper one down: nodes (2 nx ny, 3) and facets."""
    X, Y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    sheet = np.stack([X.ravel(), Y.ravel(), wave * np.sin(X.ravel()) * np.cos(Y.ravel())], axis=-1)
    ids = np.arange(nx * ny).reshape(nx, ny)
    quads = np.stack([ids[:-1, :-1].ravel(), ids[1:, :-1].ravel(), ids[1:, 1:].ravel(), ids[:-1, 1:].ravel()], axis=1)
    tri = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return np.vstack([sheet, sheet + [0.0, 0.0, 2.0]]), np.vstack([tri, tri[:, ::-1] + nx * ny])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_far_step_is_searched_in_sub_moves_and_cut_as_by_one_search(monkeypatch, seed):
    """The upper of two sheets moved far down through the lower one (and a random turn on every
    node): the step limit searched in sub-moves (a node moving 40 times the facets' size) finds
    the fraction the single search finds, and stops searching at the sub-move where the sheets
    meet (the later ones' searches, each of the whole surface, are not made: a far Newton
    iterate's step limit took about 100 s an iteration with all 64)."""
    rng = np.random.default_rng(seed)
    n = 12
    x0, facets = _two_sheets(n, n)
    dx = np.zeros_like(x0)
    dx[n * n:, 2] = -40.0 + rng.normal(0.0, 1.0, n * n)  # the upper sheet far through the lower one
    dx[n * n:, :2] = rng.normal(0.0, 0.3, (n * n, 2))
    x1 = x0 + dx
    calls = []
    search = self_contact.candidate_pairs
    monkeypatch.setattr(self_contact, "candidate_pairs", lambda *a, **k: calls.append(1) or search(*a, **k))
    t_sub = step_fraction(x0, x1, facets, 1.0, 1.0, 0.01)
    base = self_contact._radii(x0, facets).max() + 1.0
    sub_moves = int(np.ceil(2 * np.linalg.norm(dx, axis=1).max() / base))
    assert sub_moves > self_contact.SUB_MOVES_FROM and len(calls) <= np.ceil(t_sub * sub_moves) + 1
    monkeypatch.setattr(self_contact, "SUB_MOVES_FROM", 10 ** 9)  # one search of the whole move's reach
    t_one = step_fraction(x0, x1, facets, 1.0, 1.0, 0.01)
    assert 0.0 < t_sub < 0.06 and t_sub == t_one


def test_a_far_step_of_a_body_moving_as_one_has_few_crossing_candidates(monkeypatch):
    """Two long strips carried 12 um along together: nothing crosses (the step is whole), and the
    sub-moves' candidates are the facing pairs near each other all along the move, 0.17 of the
    single search's (``crossing_candidates`` without sub-moves), which takes every facing pair
    within the whole move's reach."""
    x0, facets = _two_sheets(100, 3)
    together = np.zeros_like(x0)
    together[:, 0] = 12.0
    facing = self_contact.unit_normals(x0, facets, 1.0)
    assert step_fraction(x0, x0 + together, facets, 1.0, 1.0, 0.01) == 1.0
    sub = self_contact.crossing_candidates(x0, together, facets, 1.0, facing)
    monkeypatch.setattr(self_contact, "SUB_MOVES_FROM", 10 ** 9)  # the single search of the whole move
    one = self_contact.crossing_candidates(x0, together, facets, 1.0, facing)
    # the sub-moves' candidates are among the single search's, and far fewer
    assert set(zip(*map(np.ndarray.tolist, sub))) <= set(zip(*map(np.ndarray.tolist, one)))
    assert sub[0].size < 0.25 * one[0].size


def test_a_step_far_beyond_the_sub_moves_is_shortened_to_them_first(monkeypatch):
    """Two strips carried 1e5 um along together (a far iterate's Newton step): the step is first
    shortened to SUB_MOVES_AT_MOST sub-moves' reach, searched in that many, and nothing crosses
    within it, so the step limit returns that share."""
    x0, facets = _two_sheets(100, 3)
    far = np.zeros_like(x0)
    far[:, 0] = 1e5
    calls = []
    search = self_contact.candidate_pairs
    monkeypatch.setattr(self_contact, "candidate_pairs", lambda *a, **k: calls.append(1) or search(*a, **k))
    share = step_fraction(x0, x0 + far, facets, 1.0, 1.0, 0.01)
    base = self_contact._radii(x0, facets).max() + 1.0
    assert share == pytest.approx(self_contact.SUB_MOVES_AT_MOST * base / 2 / 1e5, rel=1e-12)
    assert len(calls) == self_contact.SUB_MOVES_AT_MOST


@pytest.mark.parametrize("seed", [0, 1])
def test_the_search_for_facing_pairs_finds_every_one_the_plain_search_does(seed):
    """Within the reach, every pair whose normals are further apart than 90 deg (the facing test)
    is among the candidates of the search in positions and normals, and a smooth sheet's own
    neighbours are not: two wavy sheets facing each other, their nodes jittered."""
    rng = np.random.default_rng(seed)
    x, facets = _two_sheets(14, 14, wave=0.4)
    x += rng.normal(0.0, 0.05, x.shape)
    n_node, n_facet = self_contact.unit_normals(x, facets, 1.0)
    reach = 3.0
    j, s = self_contact.candidate_pairs(x, facets, reach)
    wanted = np.einsum("ij,ij->i", n_node[s], n_facet[j]) < self_contact.FACING
    jf, sf = self_contact.candidate_pairs(x, facets, reach, (n_node, n_facet))
    found = set(zip(jf.tolist(), sf.tolist()))
    assert wanted.sum() > 100 and set(zip(j[wanted].tolist(), s[wanted].tolist())) <= found
    # the sheets' own neighbours (normals alike) are left out: the most of the plain search's
    alike = np.einsum("ij,ij->i", n_node[sf], n_facet[jf]) >= self_contact.FACING
    assert alike.sum() < 0.2 * (~wanted).sum()


def test_a_step_through_a_segment_is_cut_in_2d_as_in_3d():
    x0 = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [3.0, 1.5]])
    facets = np.array([[0, 1], [3, 2]])  # normal of (0, 1): -y for sign 1, turned: +y with sign -1
    x1 = x0.copy()
    x1[2, 1] = -1.0
    assert step_fraction(x0, x1, facets, -1.0, 1.0, 0.01) == pytest.approx((1 - SHARE_KEPT) / 2, abs=1e-4)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_triangle_pair_terms_are_the_derivatives_of_the_gap(sign):
    rng = np.random.default_rng(5)
    z = rng.standard_normal(12)
    corners = z[3:].reshape(3, 3)
    # the node over the triangle's inside, on either side: there the gap is the plane's
    z[:3] = corners.mean(axis=0) + 0.7 * np.cross(corners[1] - corners[0], corners[2] - corners[0])
    f = lambda z: pair_terms(z[:3], z[3:].reshape(3, 3), sign)  # noqa: E731
    g, w, G, H = f(z)
    h = 1e-6
    dG = np.array([(f(z + h * e)[0] - f(z - h * e)[0]) / (2 * h) for e in np.eye(12)])
    dH = np.array([(f(z + h * e)[2] - f(z - h * e)[2]) / (2 * h) for e in np.eye(12)])
    assert np.abs(G - dG).max() < 1e-8 and np.abs(H - dH).max() < 1e-7
    assert np.array_equal(H, H.T)
    n = sign * np.cross(corners[1] - corners[0], corners[2] - corners[0])
    n /= np.linalg.norm(n)
    assert w @ corners == pytest.approx(z[:3] - g * n)  # w: the foot point's barycentric coordinates
    assert G == pytest.approx(np.concatenate([n, -w[0] * n, -w[1] * n, -w[2] * n]))


def _pyramid():
    """A low pyramid of four triangles round an apex 0.3 um above a 2 um square (their normals
    up), and a node above it whose own triangle faces down at it: the nodes and the facets."""
    x = np.array([[1, 1, 0.3], [0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0],  # the apex, the square
                  [1, 1, 1.0], [3, 1, 1.5], [1, 3, 1.5]], dtype=float)  # the node and its triangle
    facets = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 7, 6]])
    return x, facets


def test_a_node_over_edges_and_a_vertex_has_the_distance_to_the_closest_point_and_exact_terms():
    """A node pressing near the apex of a pyramid, where its foot leaves each facet (the full 3D
    body's lip nodes switched facets there, so Newton cycled): its energy is that of its distance
    to the surface, (d - c)^2 / 2 (a convex surface counted once), so that distance moves no more
    than the node (1-Lipschitz: no jump between facets), whether its closest point is on a facet's
    inside, an edge or the apex; the terms of each kind are the derivatives of the gap (finite
    differences)."""
    x, facets = _pyramid()
    # the surface near the apex, sampled 1.5 nm apart: the nearest sample is the distance to it
    u = np.stack(np.meshgrid(*[np.linspace(0, 0.2, 141)] * 2), axis=-1).reshape(-1, 2)
    surface = np.concatenate([x[a] + u[:, :1] * (x[b] - x[a]) + u[:, 1:] * (x[c] - x[a]) for a, b, c in facets[:4]])
    grid = np.linspace(0.9, 1.1, 11)
    gaps, kinds = np.full((11, 11), np.nan), set()
    for i, px in enumerate(grid):
        for j, py in enumerate(grid):
            x[5] = [px, py, 0.33]
            energy, _, pairs = _node_energy(x, facets, 5, 0.1)  # (the apex may press on the node's triangle too)
            gaps[i, j] = g = 0.1 - np.sqrt(2 * energy)
            assert 0 <= np.linalg.norm(surface - x[5], axis=1).min() - g < 2e-3
            closest = np.argmin(pairs.gap)
            assert pairs.gap[closest] == pytest.approx(g, abs=1e-12)
            kinds.add(int((pairs.w[closest] > 0).sum()))
            if (i % 3, j % 3) == (1, 1):  # the terms of the closest pair, against finite differences
                z = np.concatenate([x[5], x[pairs.facet[closest]].ravel()])
                f = lambda z: pair_terms(z[:3], z[3:].reshape(3, 3), 1.0)  # noqa: E731
                h = 1e-6
                dG = np.array([(f(z + h * e)[0] - f(z - h * e)[0]) / (2 * h) for e in np.eye(12)])
                dH = np.array([(f(z + h * e)[2] - f(z - h * e)[2]) / (2 * h) for e in np.eye(12)])
                _, _, G, H = f(z)
                assert np.abs(G - dG).max() < 1e-8 and np.abs(H - dH).max() < 1e-6 * max(1.0, np.abs(H).max())
                assert np.array_equal(H, H.T)
                assert np.abs(G.reshape(4, 3).sum(axis=0)).max() < 1e-14  # a rigid move moves no gap
    assert kinds == {1, 2, 3}  # the apex, an edge and a facet's inside, all met
    step = grid[1] - grid[0]
    assert np.abs(np.diff(gaps, axis=0)).max() <= step and np.abs(np.diff(gaps, axis=1)).max() <= step
    assert gaps.min() == pytest.approx(0.03, abs=1e-12)  # over the apex: 0.03 um above it


def test_a_node_sliding_over_a_flat_surface_counts_it_once_over_facets_edges_and_vertices():
    """A node 5 nm over a flat triangulated surface, moved over a grid that passes through its
    vertices (valence 4 and 8) and along its edges: wherever its foot is, its energy is that of
    one plane, (g - c)^2 / 2, and its force the plane's normal, to round-off: the facets' closest
    points near an edge or a vertex are counted once, not once per facet (the weights)."""
    x, facets, node = _plane()
    c, g = 0.01, 0.005
    most = 0
    for px in np.linspace(1, 2, 11):
        for py in np.linspace(1, 2, 11):
            x[node] = [px, py, g]
            energy, grad, pairs = _node_energy(x, facets, node, c)
            assert energy == pytest.approx((g - c) ** 2 / 2, rel=1e-12)
            assert grad == pytest.approx([0, 0, g - c], abs=1e-14)
            most = max(most, len(pairs.slave))
    assert most >= 15  # over a valence-8 vertex: 8 facets, 8 edges and the vertex


def test_a_node_in_a_valley_presses_on_both_walls_and_its_force_is_continuous():
    """A node 8 nm over the crease of a valley (two walls 11.3 deg up from it) moved across the
    valley's bisector: where its feet are on both walls it presses on both, its energy e(d_1) +
    e(d_2) - e(d_crease) (the part of the surface within r of it is two pieces until r reaches
    the crease), and its force is continuous across the bisector, where the single closest
    wall's force turns from one wall's normal to the other's (the size-10 full 3D body's lip
    nodes sat there, and the afresh residual never settled); the force is the energy's
    derivative (finite differences)."""
    a, h, c = 0.2, 0.008, 0.01
    x, facets, node = _plane(tilt=a)
    e = lambda d: (d - c) ** 2 / 2 if d < c else 0.0  # noqa: E731
    normals = np.array([[0, a, 1], [0, -a, 1]]) / np.hypot(1, a)  # the walls y < 1.5 and y > 1.5
    grads, singles = [], []
    for delta in (-0.003, -1e-6, 1e-6, 0.003):
        x[node] = [1.25, 1.5 + delta, h]
        energy, grad, pairs = _node_energy(x, facets, node, c)
        walls = [float((x[node] - [1.25, 1.5, 0]) @ n) for n in normals]
        feet = [1.5 + delta - walls[k] * normals[k, 1] for k in range(2)]
        inside = [feet[0] <= 1.5, feet[1] >= 1.5]
        crease = np.hypot(delta, h)
        closed = [walls[k] if inside[k] else crease for k in range(2)]
        assert energy == pytest.approx(e(closed[0]) + e(closed[1]) - e(crease), rel=1e-10)
        # on both walls by their planes (feet inside their facets) near the bisector, by one further off
        walls_pressed = int(np.sum((pairs.coefficient == 1) & (pairs.feature[:, 0] == -1)))
        assert walls_pressed == sum(inside) == (2 if abs(delta) < 1e-3 else 1)
        grads.append(grad)
        k = int(np.argmin(walls))
        singles.append((walls[k] - c) * normals[k])
        z, step = x.copy(), 1e-7
        fd = []
        for i in range(3):
            z[node] = x[node] + step * np.eye(3)[i]
            up = _node_energy(z, facets, node, c)[0]
            z[node] = x[node] - step * np.eye(3)[i]
            fd.append((up - _node_energy(z, facets, node, c)[0]) / (2 * step))
        assert np.abs(grad - fd).max() < 1e-7 * np.abs(grad).max()
    jump, single_jump = np.abs(grads[2] - grads[1]).max(), np.abs(singles[2] - singles[1]).max()
    assert single_jump > 5e-4 and jump < 1e-2 * single_jump


def test_a_node_pushed_into_a_valley_converges_where_the_closest_wall_alone_stalls():
    """The valley's node, tethered, pushed down onto its crease by a load that leans 2 % along
    y, solved by Newton with a backtracking line search on the energy and the pairs picked afresh
    at every iterate (no holding): pressing on every wall it converges in a few iterations, resting
    on both walls; pressing on the closest wall alone, each step jumps the bisector and turns the
    force, and the line search stalls with the residual at a fifth of its start."""
    x0, facets, node = _plane(tilt=0.2)
    c, k, tether = 0.01, 1e4, 100.0
    x0[node] = [1.25, 1.5, 0.009]
    f = np.array([0.0, 0.01, -0.5])

    def terms(x, single):
        found = find_pairs(x, facets, 1.0, 0.5, c)
        p = np.flatnonzero(found.slave == node)
        if single and len(p):
            p = p[[np.argmin(found.gap[p])]]
            found.coefficient[p] = 1.0
        energy = tether / 2 * np.sum((x[node] - x0[node]) ** 2) - f @ x[node]
        grad, hess = tether * (x[node] - x0[node]) - f, tether * np.eye(3)
        if len(p):
            g, _, G, H = pair_terms(x[found.slave[p]], x[found.facet[p]], 1.0, found.feature[p])
            for q in range(len(p)):
                kw = k * found.coefficient[p[q]]
                energy += kw * (g[q] - c) ** 2 / 2
                grad = grad + kw * (g[q] - c) * G[q, :3]
                hess = hess + kw * (np.outer(G[q, :3], G[q, :3]) + (g[q] - c) * H[q, :3, :3])
        return energy, grad, hess, found.take(p)

    def solve(single):
        x = x0.copy()
        first = None
        for iteration in range(40):
            energy, grad, hess, pairs = terms(x, single)
            first = np.abs(grad).max() if first is None else first
            if np.abs(grad).max() < 1e-10:
                return iteration, x[node], pairs, 0.0
            move = -np.linalg.solve(hess, grad)
            t, y = 1.0, x.copy()
            while True:
                y[node] = x[node] + t * move
                if terms(y, single)[0] <= energy + 1e-4 * t * (grad @ move) or t < 1e-10:
                    break
                t /= 2
            x = y.copy()
        return None, x[node], pairs, np.abs(grad).max() / first

    iterations, rest, pairs, _ = solve(single=False)
    assert iterations is not None and iterations <= 8
    assert rest[1] > 1.5 and sorted(pairs.coefficient.tolist()) == [1.0, 1.0]  # leaning to +y, on both walls
    assert (pairs.w > 0).all() and (pairs.gap > 0).all() and (pairs.gap < c).all()
    iterations, _, _, left = solve(single=True)
    assert iterations is None and left > 0.1


def test_a_node_sliding_along_a_flat_polyline_counts_it_once():
    """2D: a node 5 nm over a straight polyline, moved across its vertices: the energy of one
    line and its normal, to round-off (the vertex two segments share, weight -1)."""
    x = np.array([[i, 0.0] for i in range(5)] + [[1.5, 0.005], [3.0, 1.0]])
    facets = np.array([[i + 1, i] for i in range(4)] + [[5, 6]])  # outward normals up; the node's down
    c, g = 0.01, 0.005
    for px in np.linspace(1, 2, 21):
        x[5] = [px, g]
        energy, grad, pairs = _node_energy(x, facets, 5, c)
        assert energy == pytest.approx((g - c) ** 2 / 2, rel=1e-12)
        assert grad == pytest.approx([0, g - c], abs=1e-14)
        if px in (1.0, 2.0):
            assert sorted(pairs.coefficient.tolist()) == [-1.0, 1.0, 1.0]


def test_a_node_pressed_onto_the_apex_converges_without_crossing():
    """The pyramid's node, tethered, started just off the apex's axis and pushed down onto it by
    growing loads, solved by Newton with the contact's own gradient and Hessian (as the V
    above): its closest point passes from the apex to a facet (the apex is a ball of radius g
    under it, which it rolls off), each load converges, the node stays in front of the surface
    (its gap inside the clearance and positive) and the contact carries the load less the
    tether's share. (The tether is stiff: round a convex vertex or edge the distance's Hessian
    is -(c - g) / g across it, and a soft tether leaves the matrix indefinite there.)"""
    x0, facets = _pyramid()
    x0[5] = [1.001, 1.0005, 0.31]  # 6 deg off the apex's axis: closest to the apex
    k, tether, clearance = 1e3, 100.0, 0.01
    spring = np.full(len(x0), k)
    xs = x0[5].copy()
    kinds = set()
    for step in range(1, 11):
        f = np.array([0.002, 0.001, -0.2]) * step  # unresisted, 2 nm down a step
        for _ in range(30):
            x = x0.copy()
            x[5] = xs
            found = find_pairs(x, facets, 1.0, 0.5, (1 + ONSET) * clearance)
            p = np.flatnonzero(found.slave == 5)
            grad, hess = tether * (xs - x0[5]) - f, tether * np.eye(3)
            if len(p):
                kinds.add(int((found.w[p[np.argmin(found.gap[p])]] > 0).sum()))
                for q in p:  # the convex apex's facets, edges and vertex, each with its weight
                    g, _, G, H = pair_terms(xs, x[found.facet[q]], 1.0, found.feature[q])
                    _, slope, stiffness = penalty_law(g, clearance)  # the model's law
                    kw = spring[5] * found.coefficient[q]
                    grad = grad + kw * slope * G[:3]
                    hess = hess + kw * (stiffness * np.outer(G[:3], G[:3]) + slope * H[:3, :3])
            if np.abs(grad).max() < 1e-10:
                break
            move = -np.linalg.solve(hess, grad)

            def energy(y, f=f, x=x):
                z = x.copy()
                z[5] = y
                e = spring[5] * _node_energy(z, facets, 5, clearance, model_law=True)[0]
                return e + tether / 2 * np.sum((y - x0[5]) ** 2) - f @ y

            scale = 1.0
            while energy(xs + scale * move) > energy(xs) + 1e-4 * scale * (grad @ move) and scale > 1e-8:
                scale /= 2
            xs = xs + scale * move
        assert np.abs(grad).max() < 1e-10, step
    closest = p[np.argmin(found.gap[p])]
    assert 0 < found.gap[closest] < clearance  # pressed, in front of the surface
    contact = -spring[5] * _node_energy(x, facets, 5, clearance, model_law=True)[1]
    assert contact[2] > 1.0  # the surface carries most of the load (2 down)
    assert 1 in kinds and 3 in kinds  # its closest point on the apex, then inside a facet
    # resting inside a facet, 8 nm from the apex (whose facets, edges and apex are within the
    # clearance too, their weights summing to none), the node is pushed along that facet's
    # outward normal alone, from its corners
    c = x[found.facet[closest]]
    normal = np.cross(c[1] - c[0], c[2] - c[0])
    assert (found.w[closest] > 0).sum() == 3 and len(p) > 1
    assert contact / np.linalg.norm(contact) == pytest.approx(normal / np.linalg.norm(normal), abs=1e-9)


def test_a_held_feature_is_smooth_where_the_closest_one_changes_and_its_hessian_jumps():
    """A node 0.01 um over a pyramid's facet moved across the line where its foot leaves the facet
    for the facet's edge (the size-10 full body's lip nodes sat there, and Newton cycled): the
    closest feature's gap is continuous with its gradient, but its Hessian jumps by 1 / g across
    the edge's normal (the cylinder round the edge), so a penalty's k (c - g) / g; held on the
    feature picked at the start (the plane, or the edge), the gap is the distance to that one
    feature on both sides, with exact derivatives (finite differences)."""
    x, facets = _pyramid()
    C = x[facets[0]]  # the apex, (0, 0, 0) and (2, 0, 0)
    n = np.cross(C[1] - C[0], C[2] - C[0])
    n /= np.linalg.norm(n)
    edge = C[2] - C[0]
    across = np.cross(n, edge / np.linalg.norm(edge))  # in the plane, across the edge apex-(2, 0, 0)
    if across @ (C[1] - C[0]) > 0:
        across = -across  # out of the facet
    foot = C[0] + 0.5 * edge
    points = [foot + 0.01 * n + s * across for s in (-1e-3, 1e-3)]  # inside, then beyond the edge
    picked = [closest_features(p[None], C[None], 1.0)[0] for p in points]
    assert picked[0].tolist() == [-1, -1] and sorted(picked[1].tolist()) == [0, 2]  # the plane, then the edge
    h_closest = [pair_terms(p, C, 1.0)[3][:3, :3] for p in points]
    jump = across @ (h_closest[1] - h_closest[0]) @ across
    g = pair_terms(points[1], C, 1.0)[0]
    assert jump == pytest.approx(1 / g, rel=2e-2)  # 100 per um over 0.01 um (e leans 0.1 rad off n)
    for held in picked:
        terms = [pair_terms(p, C, 1.0, held[None]) for p in points]
        assert across @ (terms[1][3][:3, :3] - terms[0][3][:3, :3]) @ across == pytest.approx(0, abs=1e-2)
        for p in points:
            z = np.concatenate([p, C.ravel()])
            f = lambda z, held=held: pair_terms(z[:3], z[3:].reshape(3, 3), 1.0, held[None])  # noqa: E731
            h = 1e-7
            dG = np.array([(f(z + h * e)[0] - f(z - h * e)[0]) / (2 * h) for e in np.eye(12)])
            dH = np.array([(f(z + h * e)[2] - f(z - h * e)[2]) / (2 * h) for e in np.eye(12)])
            _, _, G, H = f(z)
            assert np.abs(G - dG).max() < 1e-7 and np.abs(H - dH).max() < 1e-5 * max(1.0, np.abs(H).max())
    # on the line where the closest feature changes, the plane and the edge give the same gap and
    # gradient (the choice is C1) and Hessians 1 / g apart across the edge
    on_line = foot + 0.01 * n
    plane, edge_held = (pair_terms(on_line, C, 1.0, held[None]) for held in picked)
    assert plane[0] == pytest.approx(0.01, abs=1e-12) and edge_held[0] == pytest.approx(plane[0], abs=1e-12)
    assert np.abs(edge_held[2] - plane[2]).max() < 1e-9
    assert across @ (edge_held[3][:3, :3] - plane[3][:3, :3]) @ across == pytest.approx(1 / plane[0], rel=1e-6)


@pytest.mark.parametrize("d", [2, 3])
def test_the_searchs_gaps_are_the_pair_terms_gaps(d):
    """``gaps`` (the search's g and w, without the derivatives) equals ``pair_terms``' on every kind
    of feature: the closest one, the plane, each edge and each vertex, in front and behind."""
    rng = np.random.default_rng(11)
    P = 200
    xs, C = rng.standard_normal((P, d)) * 2, rng.standard_normal((P, d, d))
    kinds = [closest_features(xs, C, 1.0), np.full((P, 2), -1)]
    kinds += [np.tile([a, b], (P, 1)) for a in range(d) for b in range(a, d)]
    for feature in kinds:
        g, w = self_contact.gaps(xs, C, 1.0, feature)
        g_terms, w_terms = pair_terms(xs, C, 1.0, feature)[:2]
        assert np.abs(g - g_terms).max() < 1e-12 and np.abs(w - w_terms).max() < 1e-12


@pytest.mark.parametrize("d", [2, 3])
def test_beyond_a_facets_edges_the_terms_are_those_of_the_distance_to_its_edge_or_vertex(d):
    """Nodes in front of a segment's or triangle's plane, their foot off it: g is the distance to
    the facet's closest point (no less than to any point of it) and its gradient and Hessian are
    exact; behind the plane the gap stays the plane's."""
    rng = np.random.default_rng(7)
    t = np.linspace(0, 1, 2001)
    for _ in range(40):
        C = rng.standard_normal((d, d))
        xs = rng.standard_normal(d) * 2
        z = np.concatenate([xs, C.ravel()])
        f = lambda z: pair_terms(z[:d], z[d:].reshape(d, d), 1.0)  # noqa: E731
        g, w, G, H = f(z)
        n = np.cross(C[1] - C[0], C[2] - C[0]) if d == 3 else np.array([C[1, 1] - C[0, 1], C[0, 0] - C[1, 0]])
        plane = (xs - C[0]) @ n / np.linalg.norm(n)
        if plane <= 0:
            assert g == pytest.approx(plane)
            continue
        pts = (C[0] + t[:, None] * (C[1] - C[0]) if d == 2 else
               np.concatenate([C[0] + a * (C[1] - C[0]) + b * (C[2] - C[0])
                               for a in t[::40] for b in t[::40] if a + b <= 1]).reshape(-1, 3))
        assert g <= np.linalg.norm(pts - xs, axis=1).min() + 1e-12
        assert np.linalg.norm(xs - w @ C) == pytest.approx(g) and np.all(w >= 0)
        h = 1e-6
        dG = np.array([(f(z + h * e)[0] - f(z - h * e)[0]) / (2 * h) for e in np.eye(len(z))])
        dH = np.array([(f(z + h * e)[2] - f(z - h * e)[2]) / (2 * h) for e in np.eye(len(z))])
        assert np.abs(G - dG).max() < 1e-7 and np.abs(H - dH).max() < 1e-6 * max(1.0, np.abs(H).max())


def test_a_3d_surface_folded_onto_itself_has_outward_triangles_and_exact_terms():
    """The full 3D body's apical triangles point out of the tissue; with its -x half folded onto
    its +x half a little inside it, every pair's residual and matrix are the derivatives of the
    energy sum k_s e(g) (``penalty_law``; finite differences)."""
    sim = Simulation(load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=20",
                                                         "self_contact.surfaces=apical"]), MPI.COMM_SELF)
    surf = sim.self_contact.surfaces[0]
    X, F = surf.X, surf.facets
    C = X[F]
    N = np.cross(C[:, 1] - C[:, 0], C[:, 2] - C[:, 0])
    assert np.all(np.einsum("ij,ij->i", N, C.mean(axis=1)) > 0)  # outward on a convex body
    assert np.isin(np.arange(len(X)), F).all()
    x = X.copy()
    left = X[:, 0] < 0
    x[left] = X[left] * [-1, 1, 1] * (1 - 1e-4)  # 0.009 um inside the other half
    x += 1e-4 * np.random.default_rng(0).standard_normal(x.shape)
    n = sim.V.dofmap.index_map.size_local * 3

    found = surf.pairs(x)
    assert len(found.slave) > len(X) / 2 and np.all(found.gap < 0)
    _assert_exact_terms(surf, x, n, jacobian_rel=1e-4, energy_rel=1e-6)
    sim.destroy()


def _assert_exact_terms(surf, x: np.ndarray, n: int, jacobian_rel: float, energy_rel: float) -> None:
    """The surface's Jacobian against central differences of its residual along a random direction,
    and its residual against the differences of its energy k w e(g) over the pairs (``penalty_law``)."""
    from petsc4py import PETSc

    def residual(y):
        b = np.zeros(n)
        surf.add_residual(y, b)
        return b

    def energy(y):
        p = surf.pairs(y)
        return np.sum(surf.spring[p.slave] * p.coefficient * penalty_law(p.gap, surf.clearance)[0])

    K = PETSc.Mat().createAIJ([n, n], bsize=3, comm=MPI.COMM_SELF)
    K.setUp()
    K.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
    surf.add_jacobian(x, K)
    K.assemble()
    d = np.random.default_rng(1).standard_normal(x.shape)
    dv = np.zeros(n)
    dv.reshape(-1, 3)[surf.local_node] = d * surf.free
    h = 1e-7
    fd = (residual(x + h * d) - residual(x - h * d)) / (2 * h)
    Kd = K.createVecLeft()
    K.mult(PETSc.Vec().createWithArray(dv), Kd)
    try:
        assert np.abs(fd - Kd.getArray()).max() < jacobian_rel * np.abs(Kd.getArray()).max()
        assert (energy(x + h * d) - energy(x - h * d)) / (2 * h) == pytest.approx(residual(x) @ dv, rel=energy_rel)
    finally:
        K.destroy()


@pytest.mark.slow
def test_the_jacobian_of_a_closed_full_ring_matches_finite_differences():
    sim = Simulation(_scene("geometry.symmetry=full"), MPI.COMM_SELF)
    assert sim.stepper().run() == pytest.approx(1.71)  # the model's own steps, the closure's included
    assert sim.self_contact.counts() > 0  # the flanks press on each other
    p = sim.problem
    x = p.x
    p.read_fields(x)
    p.snes_residual(None, x, p.F)
    p.snes_jacobian(None, x, p.J, p.J)
    # a move of the apical nodes that press or are pressed on (and of the rest, smaller)
    rng = np.random.default_rng(0)
    a = 1e-3 * rng.normal(size=x.getLocalSize())
    surf = sim.self_contact.surfaces[0]
    pairs = sim.self_contact.pairs["apical"]
    for i in np.concatenate([pairs.slave, pairs.facet.ravel()]):
        a[surf.local_node[i] * 2: surf.local_node[i] * 2 + 2] = rng.normal(size=2)
    a[p.n_owned:] = 0.0
    # the gaps are 1e-5 um inside the clearance: a step of 1e-7 changes no pair
    mismatch, scale = jacobian_mismatch(p, a, 1e-7)
    assert mismatch < 1e-5 * scale
    sim.destroy()


@pytest.mark.mpi
@pytest.mark.slow
def test_a_full_ring_closes_by_self_contact_at_the_half_rings_tau(shared_path):
    world = MPI.COMM_WORLD
    results = {}
    for sym in ("half", "full"):
        folder = shared_path / sym
        res = run(_scene(f"geometry.symmetry={sym}"), folder, world)
        assert res.ok, res.reason
        results[sym] = (res, folder)
    half, full = results["half"][0].rows[-1], results["full"][0].rows[-1]
    tolerance = _scene().load.closure_tolerance
    assert np.isfinite(half["closure_tau"]) and full["furrow_closed"] == 1.0
    assert abs(full["closure_tau"] - half["closure_tau"]) <= 2 * tolerance
    assert full["self_contact_pairs"] > 0 and full["apical_crossings"] == 0
    for key in ("h", "g"):  # the mirror plane against the contact's 0.01 um clearance
        assert full[key] == pytest.approx(half[key], rel=1e-3)
    # from the written fields: no step's apical surface crosses itself
    if world.rank == 0:
        assert written_crossings(results["full"][1], "apical", False) == [0] * len(results["full"][0].rows)


@pytest.mark.mpi
@pytest.mark.slow
def test_a_full_3d_body_closes_by_self_contact_alike_on_one_rank_and_many(shared_path):
    """The coarse full body of docs/model.md section 9 (its apical self-contact from auto): the
    surface is gathered on every rank, each rank adds its owned nodes' pairs, and the step limit and
    the held pairs are chosen alike everywhere, so the run on all ranks is the run on one."""
    world = MPI.COMM_WORLD
    if world.size == 1:  # one rank closes it alone: tests/model/test_mesoderm_center.py
        pytest.skip("a comparison of ranks (make test runs it on 2)")
    scene = load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=20", "active.alpha=1",
                                               "active.wedge=exponential", "load.tau_end=1.3", "load.steps=4"])
    assert scene.self_contact_surfaces == ["apical"]
    alone = run(scene, shared_path / f"alone{world.rank}", MPI.COMM_SELF)
    together = run(scene, shared_path / "together", world)
    assert alone.ok and together.ok, (alone.reason, together.reason)
    one, many = alone.rows[-1], together.rows[-1]
    assert many["furrow_closed"] == 1.0 and many["self_contact_pairs"] > 0 and many["apical_crossings"] == 0
    assert many["closure_tau"] == pytest.approx(one["closure_tau"], abs=1e-9)
    assert many["self_contact_pairs"] == one["self_contact_pairs"]
    for key in ("h", "g", "cavity_area"):
        assert many[key] == pytest.approx(one[key], rel=1e-7), key


def test_no_pairs_give_empty_terms_in_2d_and_3d():
    """A rank whose owned nodes touch no pair asks for the terms of none (it must not raise while
    the other ranks assemble theirs: a rank-local error inside SNES stops the ranks apart): they
    are the terms of a real pair's kind with no rows, so that every rank's can be put together."""
    facets = {2: np.array([[[0.0, 0.0], [1.0, 0.0]]]), 3: np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])}
    for d, corners in facets.items():
        node = np.full((1, d), 0.25)
        node[0, -1] = 0.1  # 0.1 above the facet, its foot inside it
        one = pair_terms(node, corners, 1.0)
        none = pair_terms(node[:0], corners[:0], 1.0)
        assert abs(one[0][0]) == pytest.approx(0.1, abs=1e-14) and one[1][0] == pytest.approx(one[1][0].clip(0, 1))
        assert [t.shape for t in none] == [(0, *t.shape[1:]) for t in one]


class _Rows:
    """A stand-in for the Newton matrix that records the block rows a term adds."""

    def __init__(self):
        self.rows = []

    def setValuesBlocked(self, rows, cols, values, addv=None):  # noqa: N802 - PETSc's name
        self.rows += [int(r) for r in rows]


def test_a_held_solve_has_settled_when_it_moves_no_value_by_its_share_of_the_clearance():
    """``SelfContact.settled``: the move between two held solves' ends against SETTLED times the
    clearance (0.01 um: 3e-4 um), anywhere in u."""
    sim = Simulation(_scene("geometry.symmetry=full"), MPI.COMM_SELF)
    term = sim.self_contact
    limit = self_contact.SETTLED * sim.scene.self_contact.clearance
    before = sim.u.x.array.copy()
    after = before.copy()
    after[len(after) // 2] += 0.9 * limit
    after[7] -= 0.9 * limit
    assert term.settled(before, after)
    after[3] -= 1.1 * limit  # one value, either way
    assert not term.settled(before, after) and not term.settled(after, before)
    sim.destroy()


def test_a_rank_without_pairs_of_its_own_adds_nothing_and_does_not_raise():
    """The residual and matrix of pairs that touch no owned node: none, and no error (a rank-local
    error inside SNES leaves the other ranks waiting); the same pair on the rank that owns its
    nodes adds its force and its block rows."""
    sim = Simulation(_scene("geometry.symmetry=full"), MPI.COMM_SELF)
    surf = sim.self_contact.surfaces[0]
    x = surf.X.copy()
    found = surf.pairs(x)
    pair = type(found)(np.array([0]), np.array([[2, 3]]), np.array([-0.1]), np.array([[0.5, 0.5]]),
                       np.array([[-1, -1]]), np.array([1.0]), np.array([[-1, -1]]))
    added = []
    for owned in (True, False):  # False: as on a rank that owns none of the pair's nodes
        surf.owned[:] = owned
        surf._last = (x.copy(), pair)
        b = np.zeros(len(sim.u.x.array))
        surf.add_residual(x, b)
        K = _Rows()
        added.append((np.abs(b).max(), surf.add_jacobian(x, K), K.rows))
    (force, rows, recorded), (force_none, rows_none, recorded_none) = added
    assert force > 0 and rows == 3 and len(recorded) == 3  # the node and its segment's two ends
    assert force_none == 0.0 and rows_none == 0 and recorded_none == []
    sim.destroy()


def test_a_3d_surface_folded_onto_itself_has_exact_terms_on_the_smooth_surface():
    """``self_contact.shape: smooth``: with a band of the full 3D body's -x half folded onto its +x
    half a little inside it, the residual and the matrix (whose pairs now couple each node with
    its facet's corners' rings too, the nodal normals') are the derivatives of the energy sum
    k_s e(g) (``penalty_law``; finite differences)."""
    sim = Simulation(load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=20",
                                                         "self_contact.surfaces=apical", "self_contact.shape=smooth"]),
                     MPI.COMM_SELF)
    surf = sim.self_contact.surfaces[0]
    X = surf.X
    x = X.copy()
    band = (X[:, 0] < 0) & (X[:, 2] < np.quantile(X[:, 2], 0.15))
    x[band] = X[band] * [-1, 1, 1] * (1 - 1e-4)
    x += 1e-4 * np.random.default_rng(0).standard_normal(x.shape)
    n = sim.V.dofmap.index_map.size_local * 3

    found = surf.pairs(x)
    assert len(found.slave) > 100
    _assert_exact_terms(surf, x, n, jacobian_rel=1e-5, energy_rel=1e-5)
    # a node's stencil reaches past its facet's corners (the rings the nodal normals are made of)
    stencil = patch_terms(x, found.slave, found.facet, surf.facets, surf.around, surf.sign)[0]
    assert stencil.shape[1] > 4 and np.array_equal(stencil[:, 0], found.slave)
    sim.destroy()


def test_the_smooth_surface_is_3d_only():
    """A 2D ring refuses the smooth surface in one line that says why; a 3D body takes it, and a
    ring keeps its faceted polyline by default."""
    with pytest.raises(ValueError, match="smooth is 3D only") as refused:
        _scene("self_contact.shape=smooth")
    assert "\n" not in str(refused.value) and "polyline" in str(refused.value)
    assert _scene().self_contact.shape == "faceted"
    body = load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "self_contact.surfaces=apical",
                                               "self_contact.shape=smooth"])
    assert body.self_contact.shape == "smooth"


@pytest.mark.parametrize("seed", [0, 1])
def test_the_search_finds_every_pair_within_its_own_facets_and_nodes_reach(seed):
    """With a reach per facet and per node (spread over two decades, as a far Newton iterate's
    stretched facets and far-moved nodes make them), every centroid-node pair within reach_j +
    node_reach_s is a candidate, with the facing normals as without, and the classes' search
    finds far fewer than one search at the largest reach (its classes' reach is within a factor 2
    of each member's: a superset, not the pairs exactly)."""
    rng = np.random.default_rng(seed)
    x, facets = _two_sheets(16, 16, wave=0.4)
    x += rng.normal(0.0, 0.05, x.shape)
    reach = 1.5 * 10 ** rng.uniform(0.0, 1.0, len(facets)) ** 4  # most near 1.5, a few to 15 um
    node_reach = np.where(rng.random(len(x)) < 0.02, rng.uniform(0.0, 10.0, len(x)), 0.0)
    centroids = x[facets].mean(axis=1)
    distance = np.linalg.norm(centroids[:, None] - x[None], axis=2)
    within = distance <= reach[:, None] + node_reach[None]
    one = self_contact.candidate_pairs(x, facets, reach.max() + node_reach.max())[0].size
    for facing in (None, self_contact.unit_normals(x, facets, 1.0)):
        j, s = self_contact.candidate_pairs(x, facets, reach, facing, node_reach)
        found = np.zeros_like(within)
        found[j, s] = True
        wanted = within.copy()
        if facing is not None:
            n_node, n_facet = facing
            wanted &= (n_facet @ n_node.T) < self_contact.FACING
        assert wanted.sum() > 100 and not (wanted & ~found).any()
        assert len(j) < 0.5 * one


def test_a_node_round_a_convex_edge_is_not_behind_the_plane_it_passed():
    """A roof: facet A flat (z = 0, x from -1 to 0), facet B falling steeply from the ridge at x = 0.
    A node of another sheet facing them, 0.2 um below A's plane with its foot 4.5 % of A beyond the
    ridge (within XI_MARGIN), is in front of B by 0.025 um (beyond the reach) with its foot on B:
    outside the roof, round its edge, and no pair (the rule before gave it A's, 0.2 um deep). Moved
    0.015 um nearer B it presses on B; moved under A's inside it is behind the roof: its one pair,
    at A's plane's depth."""
    roof = np.array([[-1, -1, 0.0], [0, -1, 0], [0, 1, 0], [-1, 1, 0],  # A: two triangles
                     [0.1, -1, -1], [0.1, 1, -1]])                      # B: down from the ridge
    # the node and its own triangle, facing the roof (its normal (-1, 0, -1) / sqrt 2)
    sheet = np.array([[0.045, 0, -0.2], [0.045, 0.4, -0.2], [0.345, 0, -0.5]])
    facets = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2], [6, 7, 8]])
    b_normal = np.array([1.0, 0.0, 0.1]) / np.hypot(1.0, 0.1)

    def pairs_of_the_node(shift):
        found = find_pairs(np.vstack([roof, sheet + shift]), facets, 1.0, 0.5, 0.015)
        return found.take(np.flatnonzero(found.slave == 6))

    x = np.vstack([roof, sheet])
    g_a, w_a, _, _ = pair_terms(x[6:7], x[facets[0]][None], 1.0)
    g_b, w_b, _, _ = pair_terms(x[6:7], x[facets[3]][None], 1.0)
    assert g_a[0] == pytest.approx(-0.2) and -XI_MARGIN < w_a.min() < 0  # behind A's plane, just beyond its edge
    assert g_b[0] == pytest.approx(0.025, abs=1e-3) and w_b.min() > 0  # in front of B, its foot on B
    assert not len(pairs_of_the_node(0.0).slave)
    nearer = pairs_of_the_node(-0.015 * b_normal)
    assert len(nearer.slave) and (nearer.gap > 0).all() and (nearer.gap < 0.015).all()
    assert {tuple(f) for f in np.sort(nearer.facet, axis=1)} <= {(1, 4, 5), (1, 2, 5)}  # B's triangles only
    under = pairs_of_the_node(np.array([-0.345, 0.0, 0.0]))
    assert len(under.slave) == 1 and under.gap[0] == pytest.approx(-0.2)
