"""Patch test: a uniform Fa on a free block gives u = (Fa - I) X and zero stress."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from mpi4py import MPI

from vfurrow_fenicsx.model.active import ActiveStrain, Schedule
from vfurrow_fenicsx.model.material import NeoHookean
from vfurrow_fenicsx.solver.bordered import EquilibriumProblem

OPTIONS = {"snes_type": "newtonls", "snes_linesearch_type": "bt", "snes_rtol": 1e-12, "snes_atol": 1e-12,
           "snes_max_it": 20, "ksp_type": "preonly", "pc_type": "lu"}


def _pins(V, d):
    """3-2-1 pin on corners of the unit block: removes rigid modes, admits u = (Fa - I) X."""
    mesh = V.mesh
    mesh.topology.create_connectivity(0, mesh.topology.dim)
    bcs = []
    corners = [((0, 0, 0), range(d)), ((1, 0, 0), (1, 2)), ((0, 1, 0), (2,))] if d == 3 else \
        [((0, 0), (0, 1)), ((1, 0), (1,))]
    for p, comps in corners:
        p = np.array(p, float)
        verts = dmesh.locate_entities(mesh, 0, lambda x, p=p: np.linalg.norm(x[:d].T - p, axis=1) < 1e-10)
        for c in comps:
            if c < d:
                bcs.append(fem.dirichletbc(0.0, fem.locate_dofs_topological(V.sub(c), 0, verts), V.sub(c)))
    return bcs


@pytest.mark.mpi
@pytest.mark.parametrize("d, wedge, region", [(3, "paper", "mesoderm"), (2, "paper", "mesoderm"),
                                              (3, "exponential", "mesoderm"), (3, "paper", "ectoderm"),
                                              (2, "paper", "cap")])
@pytest.mark.slow
def test_uniform_active_strain_is_stress_free(d, wedge, region):
    comm = MPI.COMM_WORLD
    if d == 3:
        mesh = dmesh.create_unit_cube(comm, 3, 3, 3, dmesh.CellType.hexahedron)
    else:
        mesh = dmesh.create_unit_square(comm, 4, 4, dmesh.CellType.quadrilateral)
    V = fem.functionspace(mesh, ("Lagrange", 1, (d,)))
    u = fem.Function(V)
    e_t = ufl.as_vector([1.0, 0.0, 0.0][:d])
    e_n = ufl.as_vector([0.0, 1.0, 0.0][:d])
    one = fem.Constant(mesh, 1.0)
    chi_meso, chi_ecto = {"mesoderm": (one, 0 * one), "ectoderm": (0 * one, one), "cap": (0 * one, 0 * one)}[region]
    active = ActiveStrain(mesh, fem.Constant(mesh, 0.3), e_t, e_n, chi_meso, chi_ecto, wedge, True)
    active.set_tau(Schedule(0.6, 0.15), 1.0)  # omega_ac = 0.6, omega_el = 0.15
    mat = NeoHookean(*NeoHookean.lame(1.0, 0.3))
    F = ufl.Identity(d) + ufl.grad(u)
    Fe = F * active.tensor(inverse=True)
    dx = ufl.dx(metadata={"quadrature_degree": 2})
    R = ufl.derivative(active.det() * mat.strain_energy(Fe) * dx, u, ufl.TestFunction(V))
    J = ufl.derivative(R, u, ufl.TrialFunction(V))
    problem = EquilibriumProblem(u, R, J, _pins(V, d), [], OPTIONS)
    record = problem.solve()
    assert record.converged

    w = 1 + 0.6 * 0.3 if wedge == "paper" else np.exp(0.6 * 0.3) * 0.6 / np.sinh(0.6)
    stretch = np.array({"mesoderm": [w / 1.15, 1.15, 1.0],      # wedge and apico-basal elongation
                        "ectoderm": [1.15, 1 / 1.15, 1.0],      # apico-basal shortening
                        "cap": [1.0, 1.0, 1.0]}[region][:d])
    X = V.tabulate_dof_coordinates()[:, :d]
    exact = (stretch - 1) * X
    assert np.max(np.abs(u.x.array.reshape(-1, d) - exact)) < 1e-10
    sigma = mat.cauchy_stress(Fe)
    vm = fem.Expression(ufl.sqrt(ufl.inner(sigma, sigma)), V.element.interpolation_points)
    n = mesh.topology.index_map(mesh.topology.dim).size_local
    assert np.max(np.abs(vm.eval(mesh, np.arange(n, dtype=np.int32)))) < 1e-10
    problem.destroy()
