"""Edges pressing on edges (``self_contact.edges``, model.self_contact.edge_energy): two convex lips
meeting ridge across ridge, every node outside the other, which node-to-facet pairs do not hold."""

import numpy as np
import pytest
from mpi4py import MPI

from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model.crossings import SurfaceCrossings
from vfurrow_fenicsx.model.self_contact import EDGE_END, edge_energy, penalty_law

C = 0.01  # the clearance, um
UP = np.array([[0.0, 0.0, 1.0]])


def _crossing(gap: float, s: float = 0.45, t: float = 0.55):
    """Edge ab along x at height ``gap`` over edge cd along y (a little skewed), their closest points
    at s along ab and t along cd."""
    a = np.array([[-s * 2.0, 0.02, gap]])
    b = a + [[2.0, -0.04, 0.001]]
    c = np.array([[0.01, -t * 1.6, 0.0]])
    d = c + [[-0.02, 1.6, 0.0005]]
    return a, b, c, d


def _energy(z):
    return edge_energy(z[None, 0:3], z[None, 3:6], z[None, 6:9], z[None, 9:12], UP, C)[1]


@pytest.mark.parametrize("gap", [0.013, 0.009, 0.004, -0.003])
def test_the_edge_term_is_the_exact_derivative_of_its_energy(gap):
    z = np.concatenate(_crossing(gap), axis=1)[0]
    jet = _energy(z)
    assert jet.v[0, 0] > 0
    h = 1e-6
    grad = np.array([(_energy(z + h * e).v[0, 0] - _energy(z - h * e).v[0, 0]) / (2 * h) for e in np.eye(12)])
    hess = np.array([(_energy(z + h * e).d[0, 0] - _energy(z - h * e).d[0, 0]) / (2 * h) for e in np.eye(12)])
    np.testing.assert_allclose(jet.d[0, 0], grad, rtol=0, atol=1e-7 * np.abs(grad).max())
    np.testing.assert_allclose(jet.h[0, 0], hess, rtol=0, atol=1e-6 * np.abs(hess).max())
    # the distance is the lines' (both closest points inside): the other edge's height
    g, _ = edge_energy(*_crossing(gap), UP, C)
    assert g[0] == pytest.approx(gap, abs=6e-4)  # the edges rise by 1 and 0.5 nm along them


def test_the_edge_term_fades_out_towards_an_edge_end_and_for_parallel_edges():
    """As the crossing slides to ab's end (the gap kept) the term goes smoothly to nothing (the end
    node's own pairs hold there); parallel edges have none; beyond the penalty's reach none."""

    def flat(s, gap=0.005):
        a = np.array([[-2.0 * s, 0.0, gap]])
        return np.concatenate([a, a + [[2.0, 0.0, 0.0]], [[0.0, -0.8, 0.0]], [[0.0, 0.8, 0.0]]], axis=1)[0]

    values = [_energy(flat(s)).v[0, 0] for s in np.linspace(0.5, 0.0, 26)]
    assert values[0] == pytest.approx(penalty_law(np.array(0.005), C)[0]) and values[-1] == 0.0
    assert all(b <= a for a, b in zip(values, values[1:]))  # falls monotonically
    assert _energy(flat(EDGE_END)).v[0, 0] == pytest.approx(values[0])  # whole up to EDGE_END from the end
    assert _energy(flat(0.5 * EDGE_END)).v[0, 0] == pytest.approx(0.5 * values[0])  # the step's middle
    a, b, c, d = _crossing(0.005)
    parallel = edge_energy(a, b, a + [[0.3, 0.0, -0.005]], b + [[0.3, 0.0, -0.005]], UP, C)[1]
    assert parallel.v[0, 0] == 0.0 and not parallel.d.any()
    assert _energy(flat(0.5, 1.6 * C)).v[0, 0] == 0.0


def test_two_ridges_pushed_through_each_other_are_held_at_the_clearance():
    """The upper roof's ridge pushed down through the lower roof's by a spring: with the edge term
    Newton converges with the ridges the clearance less the penalty's give apart, where the nodes,
    all outside the other roof, would let them through."""
    k_spring, k_contact = 1.0, 1e4
    lower = np.array([[-1, 0, 0.0], [1, 0, 0.0]])  # the lower ridge along x at z = 0
    upper0 = np.array([[0, -1, 0.0], [0, 1, 0.0]])  # the upper ridge along y, to be moved in z
    target = -0.05  # where the spring pulls the upper ridge: 0.05 um through the lower one

    def terms(z):
        a, b = upper0 + [0, 0, z]
        jet = edge_energy(a[None], b[None], lower[:1], lower[1:], UP, C)[1]
        return jet.v[0, 0], jet.d[0, 0], jet.h[0, 0]

    z = 0.1
    for _ in range(50):
        _, d, h = terms(z)
        dz = np.array([0, 0, 1, 0, 0, 1] + [0] * 6, float)  # both upper ends move with z
        grad = k_spring * (z - target) + k_contact * d @ dz
        hess = k_spring + k_contact * dz @ h @ dz
        step = -grad / hess
        z += step
        if abs(step) < 1e-14:
            break
    assert abs(step) < 1e-12
    g = z  # the upper ridge's height over the lower: in front, within the penalty's reach
    assert 0 < g < 1.5 * C
    _, d, _ = terms(z)
    assert k_spring * (target - z) == pytest.approx(k_contact * d @ dz)  # the contact carries the pull


def test_the_candidates_are_the_ridges_that_may_meet():
    """On two roofs their ridges crossing: the ridge pair is among the candidates, each once, and no
    pair shares a node."""
    lower = np.array([[-1, 0, 0.0], [1, 0, 0.0], [0, -1, -0.5], [0, 1, -0.5]])
    upper = np.array([[0, -1, 0.005], [0, 1, 0.005], [-1, 0, 0.505], [1, 0, 0.505]])
    x = np.vstack([lower, upper])
    crossings = SurfaceCrossings(np.array([[0, 1, 2], [1, 0, 3], [4, 5, 6], [5, 4, 7]]), len(x))
    e, f = crossings.near_edges(x, 1.5 * C)
    pairs = {tuple(sorted((tuple(crossings.edges[i]), tuple(crossings.edges[j])))) for i, j in zip(e, f)}
    assert ((0, 1), (4, 5)) in pairs and len(pairs) == len(e)
    assert all(not set(crossings.edges[i]) & set(crossings.edges[j]) for i, j in zip(e, f))


def test_edges_are_a_3d_faceted_key():
    with pytest.raises(ConfigError, match="self_contact.edges"):
        load_scene(None, ["geometry.dimension=2", "self_contact.edges=true"])
    with pytest.raises(ConfigError, match="self_contact.edges"):
        load_scene("configs/alpha4.yaml", ["self_contact.shape=smooth", "self_contact.edges=true"])


def test_a_folded_3d_surface_with_edge_pairs_has_exact_terms():
    """The full 3D body's -x half folded onto its +x half a little inside it and slid 2 um along the
    axis, so that its edges cross the other half's: with ``self_contact.edges`` its residual and
    matrix are the derivatives of the energy of the node pairs and the edge pairs (finite
    differences: the matrix of the whole residual, and the residual's edge part of the edge pairs'
    energy)."""
    from petsc4py import PETSc

    from vfurrow_fenicsx.model.simulation import Simulation

    sim = Simulation(load_scene("configs/alpha4.yaml", ["geometry.symmetry=full", "mesh.size=20",
                                                         "self_contact.surfaces=apical", "self_contact.edges=true"]),
                     MPI.COMM_SELF)
    surf = sim.self_contact.surfaces[0]
    assert surf.edge_pairs
    X = surf.X
    x = X.copy()
    left = X[:, 0] < 0
    x[left] = X[left] * [-1, 1, 1] * (1 - 1e-4)
    x[left, 2] += 2.0
    x += 1e-4 * np.random.default_rng(0).standard_normal(x.shape)
    n = sim.V.dofmap.index_map.size_local * 3
    assert len(surf.edge_terms(x)[0]) > 100

    def residual(y):
        b = np.zeros(n)
        surf.add_residual(y, b)
        return b

    def edge_residual(y):  # the residual's edge pairs' part
        surf.edge_pairs = False
        without = residual(y)
        surf.edge_pairs = True
        return residual(y) - without

    K = PETSc.Mat().createAIJ([n, n], bsize=3, comm=MPI.COMM_SELF)
    K.setUp()
    K.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
    surf.add_jacobian(x, K)
    K.assemble()
    d = np.random.default_rng(1).standard_normal(x.shape) * surf.free  # a Dirichlet component does not move
    dv = np.zeros(n)
    dv.reshape(-1, 3)[surf.local_node] = d * surf.free
    h = 1e-8  # (1e-7 crosses a node pair's change of feature here)
    fd = (residual(x + h * d) - residual(x - h * d)) / (2 * h)
    Kd = K.createVecLeft()
    K.mult(PETSc.Vec().createWithArray(dv), Kd)
    try:
        assert np.abs(fd - Kd.getArray()).max() < 1e-4 * np.abs(Kd.getArray()).max()
        h = 1e-6
        energy = [surf.edge_terms(x + t * d)[2].sum() for t in (h, -h)]
        assert (energy[0] - energy[1]) / (2 * h) == pytest.approx(edge_residual(x) @ dv, rel=1e-6)
    finally:
        K.destroy()
        Kd.destroy()
        sim.destroy()
