"""The paper's active forms as written: its linear ectodermal shortening J_el(-omega) and its
wedge J_ac applied in each element's parent coordinates (equation (2))."""

from __future__ import annotations

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from dolfinx.fem.petsc import NonlinearProblem
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.config import ConfigError
from vfurrow_fenicsx.model.active import ActiveStrain, ActiveStrainLimitError
from vfurrow_fenicsx.model.material import NeoHookean
from vfurrow_fenicsx.model.simulation import Simulation

W, H = 6.0, 30.0  # one cell of the epithelium: 6 um round the body, 30 um apical (top) to basal


def _one_cell(dim: int):
    """One Q1 cell, round the body along x, apical side on top (y = H), outward normal +y."""
    if dim == 2:
        msh = mesh.create_rectangle(MPI.COMM_SELF, [[0, 0], [W, H]], [1, 1], mesh.CellType.quadrilateral)
        e_t, e_n = ufl.as_vector([1.0, 0.0]), ufl.as_vector([0.0, 1.0])
    else:
        msh = mesh.create_box(MPI.COMM_SELF, [[0, 0, 0], [W, H, W]], [1, 1, 1], mesh.CellType.hexahedron)
        e_t, e_n = ufl.as_vector([1.0, 0.0, 0.0]), ufl.as_vector([0.0, 1.0, 0.0])
    xi = 1 - 2 * ufl.SpatialCoordinate(msh)[1] / H  # -1 apical, +1 basal
    return msh, xi, e_t, e_n


def _active(msh, xi, e_t, e_n, region: str, **kwargs) -> ActiveStrain:
    D0 = fem.functionspace(msh, ("DG", 0))
    chi = {name: fem.Function(D0) for name in ("mesoderm", "ectoderm")}
    chi[region].x.array[:] = 1.0
    return ActiveStrain(msh, xi, e_t, e_n, chi["mesoderm"], chi["ectoderm"], "paper", True, **kwargs)


def _at_points(msh, expr, points) -> np.ndarray:
    return fem.Expression(expr, points).eval(msh, np.arange(1, dtype=np.int32))[0]


@pytest.mark.parametrize("dim", [2, 3])
def test_a_free_parent_element_is_stress_free_in_its_trapezoid(dim):
    """The paper's element: J_a of equation (3) in the parent domain is compatible (the gradient of
    xi_1 -> xi_1 (1 + omega_ac xi_2)), so a free Q1 cell takes the trapezoid at zero energy."""
    msh, xi, e_t, e_n = _one_cell(dim)
    active = _active(msh, xi, e_t, e_n, "mesoderm", frame="parent")
    active.omega_ac.value, active.omega_el.value = 0.5, 0.2
    V = fem.functionspace(msh, ("Lagrange", 1, (dim,)))
    u = fem.Function(V)
    material = NeoHookean(1.0 / 2.6, 0.3 / (1.3 * 0.4))  # E = 1, nu = 0.3
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
    energy = active.det() * material.strain_energy((ufl.Identity(dim) + ufl.grad(u)) * active.tensor(inverse=True)) * dx
    before = fem.assemble_scalar(fem.form(energy))
    # the minimal pin: the basal centre line stays put (x there is the cell's centre)
    origin = mesh.locate_entities_boundary(msh, 0, lambda x: np.isclose(x[0], 0) & np.isclose(x[1], 0))
    corner = mesh.locate_entities_boundary(msh, 0, lambda x: np.isclose(x[0], W) & np.isclose(x[1], 0))
    bcs = [fem.dirichletbc(np.zeros(dim), fem.locate_dofs_topological(V, 0, origin), V)]
    bcs += [fem.dirichletbc(0.0, fem.locate_dofs_topological(V.sub(1), 0, corner), V.sub(1))]
    if dim == 3:
        bcs += [fem.dirichletbc(0.0, fem.locate_dofs_topological(V.sub(2), 0, corner), V.sub(2))]
        far = mesh.locate_entities_boundary(msh, 0, lambda x: np.isclose(x[0], 0) & np.isclose(x[1], 0) & np.isclose(x[2], W))
        bcs += [fem.dirichletbc(0.0, fem.locate_dofs_topological(V.sub(0), 0, far), V.sub(0))]
    residual = ufl.derivative(energy, u, ufl.TestFunction(V))
    problem = NonlinearProblem(residual, u, bcs=bcs, petsc_options_prefix="trapezoid_",
                               petsc_options={"snes_rtol": 1e-12, "snes_atol": 1e-14, "ksp_type": "preonly",
                                              "pc_type": "lu"})
    problem.solve()
    assert problem.solver.getConvergedReason() > 0
    after = fem.assemble_scalar(fem.form(energy))
    assert after <= 1e-20 * max(before, 1.0) + 1e-24, (before, after)
    # the trapezoid: the apical (top) side constricted by 1 - omega_ac, the basal by 1 + omega_ac,
    # both divided by the elongation 1 + omega_el, the height times 1 + omega_el
    x = V.tabulate_dof_coordinates()[:, :dim] + u.x.array.reshape(-1, dim)
    X = V.tabulate_dof_coordinates()[:, :dim]
    width = {side: np.ptp(x[np.isclose(X[:, 1], y), 0]) for side, y in (("apical", H), ("basal", 0.0))}
    assert width["apical"] == pytest.approx(W * (1 - 0.5) / 1.2, rel=1e-9)
    assert width["basal"] == pytest.approx(W * (1 + 0.5) / 1.2, rel=1e-9)
    assert np.ptp(x[:, 1]) == pytest.approx(H * 1.2, rel=1e-9)
    problem.solver.destroy()


def test_the_continuum_wedge_is_not_stress_free_in_one_element():
    """The same cell with the continuum (diagonal) Fa keeps energy: the shear the parent form has."""
    msh, xi, e_t, e_n = _one_cell(2)
    parent = _active(msh, xi, e_t, e_n, "mesoderm", frame="parent")
    continuum = _active(msh, xi, e_t, e_n, "mesoderm")
    for a in (parent, continuum):
        a.omega_ac.value = 0.5
    corner = np.array([[0.0, 0.0]])  # reference corner (0, 0): the basal left node
    shear = {name: _at_points(msh, a.tensor(), corner).reshape(2, 2)[0, 1] for name, a in
             (("parent", parent), ("continuum", continuum))}
    assert shear["continuum"] == 0.0 and shear["parent"] != pytest.approx(0.0)


def test_the_paper_shortening_is_its_formula():
    msh, xi, e_t, e_n = _one_cell(2)
    points = np.array([[0.2, 0.3], [0.8, 0.9]])
    for shortening, (a_t, a_n) in (("paper", (1 / (1 - 0.3), 1 - 0.3)), ("inverse", (1 + 0.3, 1 / (1 + 0.3)))):
        active = _active(msh, xi, e_t, e_n, "ectoderm", shortening=shortening)
        active.omega_el.value = 0.3
        Fa = _at_points(msh, active.tensor(), points).reshape(-1, 2, 2)
        assert np.allclose(Fa, np.diag([a_t, a_n])[None], rtol=1e-14)
        assert np.allclose(_at_points(msh, active.det(), points), 1.0)


@pytest.mark.parametrize("region, option", [("ectoderm", {"shortening": "paper"}), ("mesoderm", {"frame": "parent"}),
                                            ("ectoderm", {"frame": "parent"})])
def test_the_paper_forms_agree_with_the_continuum_ones_to_first_order(region, option):
    """Fa of the paper's forms minus the continuum's is O(omega^2), in the cell average (the parent
    wedge's shear term xi_1 omega_ac is first order pointwise but averages out over the cell)."""
    msh, xi, e_t, e_n = _one_cell(2)
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
    gaps = []
    for omega in (1e-2, 5e-3):
        paper, continuum = _active(msh, xi, e_t, e_n, region, **option), _active(msh, xi, e_t, e_n, region)
        for a in (paper, continuum):
            a.omega_ac.value, a.omega_el.value = omega, omega
        diff = paper.tensor() - continuum.tensor()
        gaps.append(max(abs(fem.assemble_scalar(fem.form(diff[i, j] * dx))) / (W * H) for i in range(2) for j in range(2)))
    assert gaps[0] < 10 * 1e-2 ** 2
    assert gaps[1] <= 0.3 * gaps[0] + 1e-14  # halving omega quarters the gap (second order), or it is round-off


def test_the_paper_shortening_stops_at_its_limit():
    """omega_el reaches 1 at tau = 1/rate_el: the step there is refused before it is tried, with a
    reason naming the form (its determinant is 1, so det Fa alone would not see it)."""
    sim = Simulation(scene(COARSE_2D, "active.shortening=paper", "active.alpha=1"), MPI.COMM_WORLD)
    sim.check_active_limit(1.6)  # omega_el = 0.96: still valid
    with pytest.raises(ActiveStrainLimitError, match="the paper's shortening J_el\\(-omega_el\\) ends at omega_el = 1"):
        sim.check_active_limit(1 / 0.6 + 1e-9)
    sim.destroy()
    inverse = Simulation(scene(COARSE_2D, "active.alpha=1"), MPI.COMM_WORLD)
    inverse.check_active_limit(2.0)  # the inverse form has no such limit
    inverse.destroy()


def test_the_parent_frame_is_one_q1_layer():
    with pytest.raises(ConfigError, match="active.frame: parent is the paper's element"):
        scene(COARSE_2D, "active.frame=parent", "mesh.degree=2")
    with pytest.raises(ConfigError, match="active.frame: parent"):
        scene(COARSE_2D, "active.frame=parent", "mesh.layers=2", "geometry.border_width=8")
