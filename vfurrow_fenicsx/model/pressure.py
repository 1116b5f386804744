"""The volumetric pressure Newton carries on the reduced rule (``material.volumetric: reduced``).

Owns the Newton matrix of the volumetric energy lambda/2 (ln Je)^2 on its reduced Gauss rule
(``material.reduced_rule``), built from a pressure p at each of the rule's points that Newton
carries from iterate to iterate (a ``solver`` NewtonState), instead of from lambda ln Je of the
iterate.

Why. The reduced rule is the mixed displacement-pressure element with its discontinuous pressure
condensed out (``material.elastic_energy_parts``). Newton on the condensed energy sets the pressure
to lambda ln Je(u_k) at every iterate, and near nu = 1/2 that is where it fails: an isochoric
first-order motion (a rotation, the shell's bending) changes the volume at second order, so an
iterate whose step turns the cells by 0.1 has ln Je off by 1e-2, and times lambda / mu = 500 (nu
0.499) the pressure and its geometric stiffness lambda ln Je d2(ln Je) are off by 5 mu: the next
step overshoots, and the 3D Q2 reference inverted its cells within a few iterations from the first
step (docs/stability.md, section 3). Newton on the two-field energy (Simo, Taylor and Pister 1985)
updates the pressure by its linearisation, p_(k+1) = lambda (ln Je + d(ln Je)[du]) at the previous
iterate, which has no second-order error: its matrix is

    K = K_dist + int det(Fa) (lambda d(ln Je)[du] d(ln Je)[v] + p d2(ln Je)[v, du]) dX   (reduced rule)

and its residual, once p is eliminated, is the condensed energy's gradient: the same equations,
the same converged answer, only the path differs. K is the Hessian of the two-field energy at (u,
p): symmetric, and the condensed Hessian when p = lambda ln Je (at convergence, and at the start of
every solve, where p is reset from the state it starts at).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import basix
import basix.ufl
import ufl
from dolfinx import fem


def pressure_space(mesh, degree: int) -> fem.FunctionSpace:
    """The discontinuous pressure of elements of ``degree``: one degree less, its nodes at the points
    of the reduced Gauss rule (Q1: DG0, the centre; Q2: DQ1 on the Gauss-Legendre points, 2 per
    direction), so that the field at those points is exactly the values interpolated into it: the
    values a quadrature element would hold, in a space every dolfinx tool (output, Expression) takes."""
    if degree == 1:
        return fem.functionspace(mesh, ("DG", 0))
    element = basix.ufl.element("DG", mesh.basix_cell(), degree - 1, lagrange_variant=basix.LagrangeVariant.gl_warped)
    return fem.functionspace(mesh, element)


class CarriedPressure:
    """The pressure p = lambda ln Je at the points of the reduced rule ``dx_reduced`` (a discontinuous
    field of one degree less, ``pressure_space``), the volumetric Newton matrix built from it, and its
    update per Newton iterate."""

    def __init__(self, u: fem.Function, lmbda, Fe: ufl.core.expr.Expr, det_Fa: ufl.core.expr.Expr,
                 dx_reduced: ufl.Measure):
        mesh = u.function_space.mesh
        self.Q = pressure_space(mesh, u.function_space.element.basix_element.degree)
        self.p = fem.Function(self.Q, name="volumetric_pressure")
        self.u = u
        self._u_prev = fem.Function(u.function_space)  # the iterate the pressure was last linearised at
        self._step = fem.Function(u.function_space)
        ln_J = ufl.ln(ufl.det(Fe))
        self._hessian = (lmbda, ln_J, det_Fa, dx_reduced)
        points = self.Q.element.interpolation_points
        ln_J_prev = ufl.replace(ln_J, {u: self._u_prev})
        self._at_state = fem.Expression(lmbda * ln_J, points)
        self._linearised = fem.Expression(
            lmbda * (ln_J_prev + ufl.derivative(ln_J_prev, self._u_prev, self._step)), points)

    def hessian(self, v, du) -> ufl.Form:
        """The volumetric part of the Newton matrix, with the carried pressure in its geometric term."""
        lmbda, ln_J, det_Fa, dx = self._hessian
        d_v = ufl.derivative(ln_J, self.u, v)
        return det_Fa * (lmbda * ufl.derivative(ln_J, self.u, du) * d_v + self.p * ufl.derivative(d_v, self.u, du)) * dx

    def reset(self, u: fem.Function) -> None:
        """At a solve's start: p = lambda ln Je of the state it starts from."""
        self.p.interpolate(self._at_state)
        self._u_prev.x.array[:] = u.x.array

    def advance(self, u: fem.Function) -> None:
        """Before the matrix at the iterate u: p linearised from the last iterate along the step taken."""
        self._step.x.array[:] = u.x.array - self._u_prev.x.array
        self.p.interpolate(self._linearised)
        self._u_prev.x.array[:] = u.x.array
