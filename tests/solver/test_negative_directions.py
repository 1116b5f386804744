"""The negative directions of the Newton matrix within the constraints (the equilibrium's stability):
the factorisation's count against dense linear algebra on a problem whose count is known, on 1 and
2 ranks, and None where the linear solver cannot tell."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from mpi4py import MPI

from vfurrow_fenicsx.solver.bordered import EquilibriumProblem

DIRECT = {"ksp_type": "preonly", "pc_type": "cholesky", "pc_factor_mat_solver_type": "mumps",
          "mat_mumps_icntl_13": 1, "snes_max_it": 1}


class _MeanConstraint:
    """int u_x dx + d lambda = 0 (d = -compliance: 0 exact, < 0 a penalty), the yolk's shape of constraint."""

    def __init__(self, u, compliance: float):
        mesh = u.function_space.mesh
        self.u, self.compliance = u, compliance
        self.multiplier = fem.Constant(mesh, 0.0)
        self.border_form = fem.form(ufl.TestFunction(u.function_space)[0] * ufl.dx)
        self._mean = fem.form(u[0] * ufl.dx)

    def value(self, multiplier: float) -> float:
        return self.u.function_space.mesh.comm.allreduce(fem.assemble_scalar(self._mean)) + self.diagonal() * multiplier

    def diagonal(self) -> float:
        return -self.compliance


def _problem(c: float, constraints: bool, options: dict, compliance: float = 0.0):
    """|grad u|^2 / 2 - c |u|^2 / 2 on the unit square (Q1 vectors, u = 0 on the boundary), at u = 0:
    its Hessian A - c M has the discrete Dirichlet Laplacian's eigenvalues below c (about 2 pi^2 = 19.7,
    then 5 pi^2) as negative directions, one per component, and the constraint takes u_x's first away."""
    mesh = dmesh.create_unit_square(MPI.COMM_WORLD, 8, 8, dmesh.CellType.quadrilateral)
    V = fem.functionspace(mesh, ("Lagrange", 1, (2,)))
    u, v = fem.Function(V), ufl.TestFunction(V)
    energy = (0.5 * ufl.inner(ufl.grad(u), ufl.grad(u)) - 0.5 * c * ufl.inner(u, u)) * ufl.dx
    R = ufl.derivative(energy, u, v)
    cons = [_MeanConstraint(u, compliance)] if constraints else []
    for con in cons:
        R = R + con.multiplier * v[0] * ufl.dx
    mesh.topology.create_connectivity(1, 2)
    boundary = fem.locate_dofs_topological(V, 1, dmesh.exterior_facet_indices(mesh.topology))
    bc = fem.dirichletbc(np.zeros(2), boundary, V)
    problem = EquilibriumProblem(u, R, ufl.derivative(R, u, ufl.TrialFunction(V)), [bc], cons, options)
    problem.linearise()
    return problem, cons


def _dense_count(problem, cons) -> int:
    """The negative eigenvalues of Z^T K Z + b b^T / d (serial, dense): K on the free dofs, Z the null
    space of the exact constraints' rows, a penalty's stiffness added; no inertia theorem used."""
    from scipy.linalg import null_space

    K = problem.Kr.convert("dense").getDenseArray()
    free = np.flatnonzero(~np.isclose(K - np.eye(len(K)), 0).all(axis=1))  # Dirichlet rows are the identity's
    K = K[np.ix_(free, free)]
    rows = [b.getArray(readonly=True)[free] for b in problem.borders_r]
    Z = np.eye(len(free))
    for b, con in zip(rows, cons):
        if con.compliance == 0:
            Z = Z @ null_space((b @ Z)[None, :])
        else:
            K = K + np.outer(b, b) / con.compliance
    return int(np.sum(np.linalg.eigvalsh(Z.T @ K @ Z) < 0))


@pytest.mark.parametrize(("c", "constraints", "expected"), [(10.0, False, 0), (25.0, False, 2), (25.0, True, 1),
                                                             (60.0, False, 6), (60.0, True, 5)])
def test_the_factorisation_counts_the_negative_directions_within_the_constraints(c, constraints, expected):
    problem, cons = _problem(c, constraints, DIRECT)
    assert problem.negative_directions() == expected
    if MPI.COMM_WORLD.size == 1:
        assert _dense_count(problem, cons) == expected
    problem.destroy()


def test_a_penalty_constraint_counts_as_its_stiffness_says():
    """A stiff penalty takes u_x's first mode away as the exact constraint does; a soft one leaves it."""
    for compliance, expected in ((1e-9, 1), (1e6, 2)):
        problem, cons = _problem(25.0, True, DIRECT, compliance)
        assert problem.negative_directions() == expected
        if MPI.COMM_WORLD.size == 1:
            assert _dense_count(problem, cons) == expected
        problem.destroy()


@pytest.mark.mpi
def test_the_count_is_the_same_on_every_rank_and_unknown_where_the_solver_cannot_tell():
    problem, _ = _problem(25.0, True, DIRECT)
    count = problem.negative_directions()
    assert count == 1 and MPI.COMM_WORLD.allgather(count) == [1] * MPI.COMM_WORLD.size
    problem.destroy()
    for options in ({**DIRECT, "pc_type": "lu"}, {"ksp_type": "cg", "pc_type": "jacobi", "snes_max_it": 1}):
        problem, _ = _problem(25.0, True, options)
        assert problem.negative_directions() is None
        problem.destroy()
    if MPI.COMM_WORLD.size > 1:  # MUMPS's parallel root (ScaLAPACK) does not count its negative pivots
        problem, _ = _problem(25.0, True, {k: v for k, v in DIRECT.items() if k != "mat_mumps_icntl_13"})
        assert problem.negative_directions() is None
        problem.destroy()


@pytest.mark.mpi
def test_the_unstable_mode_is_the_negative_direction_the_constraint_leaves():
    """With u_x's mean held, the one direction that curves down at c = 25 is u_y's first mode: the mode
    found (SLEPc on the constrained inverse) is that, with its curvature; none at c = 10."""
    from vfurrow_fenicsx.solver.branching import unstable_mode

    problem, cons = _problem(25.0, True, DIRECT)
    curvature, mode = unstable_mode(problem)
    v = mode.getArray(readonly=True).reshape(-1, 2)
    x_part = MPI.COMM_WORLD.allreduce(float(np.sum(v[:, 0] ** 2)))
    y_part = MPI.COMM_WORLD.allreduce(float(np.sum(v[:, 1] ** 2)))
    assert curvature < 0 and x_part <= 1e-12 * y_part
    assert np.all(v[:, 1] * np.sign(v[np.argmax(np.abs(v[:, 1])), 1]) >= -1e-12)  # one sign: the first mode
    if MPI.COMM_WORLD.size == 1:  # the curvature is the constrained Hessian's negative eigenvalue
        from scipy.linalg import null_space

        K = problem.Kr.convert("dense").getDenseArray()
        free = np.flatnonzero(~np.isclose(K - np.eye(len(K)), 0).all(axis=1))
        b = problem.borders_r[0].getArray(readonly=True)[free]
        Z = null_space(b[None, :])
        assert curvature == pytest.approx(np.linalg.eigvalsh(Z.T @ K[np.ix_(free, free)] @ Z)[0], rel=1e-6)
    mode.destroy()
    problem.destroy()
    problem, _ = _problem(10.0, True, DIRECT)
    assert unstable_mode(problem) is None
    problem.destroy()


def test_the_unstable_modes_eigensolver_takes_the_scenes_branch_options(capfd):
    """``solver.petsc_options`` ``branch_eps_*`` reach SLEPc's eigensolver of the unstable mode (under
    the problem's prefix), are not taken for misspelt options, and a misspelt one is."""
    from vfurrow_fenicsx.solver.bordered import unread_options
    from vfurrow_fenicsx.solver.branching import unstable_mode

    assert unread_options({**DIRECT, "branch_eps_tol": 1e-9, "branch_eps_max_it": 500}, MPI.COMM_WORLD) == []
    assert unread_options({"branch_eps_tolx": 1e-9}, MPI.COMM_WORLD) == ["branch_eps_tolx"]
    problem, _ = _problem(25.0, True, {**DIRECT, "branch_eps_tol": 1e-9, "branch_eps_view": True})
    capfd.readouterr()
    curvature, mode = unstable_mode(problem)
    shown = capfd.readouterr().out
    assert f"({problem.prefix}branch_)" in shown and "tolerance: 1e-09" in shown
    assert curvature < 0
    mode.destroy()
    problem.destroy()
