"""Yolk: the volume enclosed by the basal surface and its constraint.

Owns V_y(u) = -(1/d) int_basal x . (J F^-T N) dA (divergence theorem; x . n vanishes on
symmetry planes through the origin, so it holds for half and quarter bodies), its derivative
dV_y[v] = -int_basal v . (J F^-T N) dA (the flux of v through the yolk's boundary), the target
(1 + f) V0, and the global pressure unknown. Both methods are one Lagrangian,

    L = Pi_el - p_y (V_y - V_t) - p_y^2 / (2 p),

with p = penalty * E / V0 for ``penalty`` (eliminating p_y gives the paper's
Pi_el + p/2 (V_y - V_t)^2, rank-one Hessian included) and 1/p = 0 for ``lagrange``
(exact volume). p_y is the yolk pressure in Pa, positive when the yolk pushes outward.
The solver sees the scaled unknown pi = p_y / (E s) with s = 1/thickness, which balances
the bordered Newton matrix.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import ufl
from dolfinx import fem


class YolkConstraint:
    """One global unknown (the yolk pressure) and its constraint row."""

    def __init__(self, u, ds_basal, E: float, thickness: float, method: str, penalty: float,
                 volume_fraction: float, quadrature_degree: int):
        mesh = u.function_space.mesh
        d = mesh.geometry.dim
        X = ufl.SpatialCoordinate(mesh)
        N = ufl.FacetNormal(mesh)
        F = ufl.Identity(d) + ufl.grad(u)
        ds = ds_basal(metadata={"quadrature_degree": quadrature_degree})
        self.volume_ufl = -(1.0 / d) * ufl.dot(X + u, ufl.cofac(F) * N) * ds  # cofac(F) = J F^-T (Nanson)
        self.volume_form = fem.form(self.volume_ufl)
        self.V0 = self.volume()  # u is zero when the constraint is built: the reference volume
        self.target = (1 + volume_fraction) * self.V0
        self.E, self.scale = E, 1.0 / thickness
        # 1/p in the scaled Lagrangian (energy divided by E): p / E = penalty / V0
        self.compliance = 0.0 if method == "lagrange" else self.V0 / penalty
        self.multiplier = fem.Constant(mesh, 0.0)  # pi, scaled yolk pressure
        v = ufl.TestFunction(u.function_space)
        # dV[v] is the flux of v through the basal surface (the yolk's boundary but for the
        # symmetry planes, across which no admissible v moves it): the derivative of V in every
        # direction the Dirichlet rows leave free, exactly, since the quadrature integrates the
        # volume of a Q1 or Q2 surface exactly. It halves the cost of the yolk's Hessian against
        # ufl.derivative(volume_ufl), whose (X + u) . d2 cofac(F) terms cancel (bench/README.md).
        self.dvolume_ufl = -ufl.dot(v, ufl.cofac(F) * N) * ds
        self.border_form = fem.form(-self.scale * self.dvolume_ufl)

    def residual_term(self):
        """Contribution -s pi dV/du to the scaled displacement residual (a UFL form)."""
        return -self.scale * self.multiplier * self.dvolume_ufl

    def volume(self) -> float:
        comm = self.volume_form.mesh.comm
        return comm.allreduce(fem.assemble_scalar(self.volume_form))

    def value(self, multiplier: float) -> float:
        """Constraint row c = -s (V - V_t) - s^2 pi / p, zero at the solution."""
        return -self.scale * (self.volume() - self.target) - self.scale**2 * self.compliance * multiplier

    def diagonal(self) -> float:
        return -self.scale**2 * self.compliance

    def pressure(self, multiplier: float) -> float:
        """Yolk pressure in Pa from the scaled unknown."""
        return self.E * self.scale * multiplier
