"""Material: the compressible Neo-Hookean epithelium, in the intermediate configuration.

Owns the strain energy Psi(Fe) of the paper's equation (1) and the stresses derived from
it with ``ufl.diff`` (first Piola-Kirchhoff and Cauchy), and the ``Material`` Protocol the
model is written against. Plane strain in 2D: the
out-of-plane stretch is 1, so Fe:Fe gains 1 and det Fe is the in-plane determinant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import ufl


class Material(Protocol):
    """What the model asks of a material: the energy per unit intermediate volume of Fe and
    the Cauchy stress derived from it (in-plane, and the out-of-plane part of plane strain)."""

    def strain_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def cauchy_stress(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def cauchy_zz(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...


class MaterialParameterError(ValueError):
    """A material parameter outside its physical range."""


@dataclass(frozen=True)
class NeoHookean:
    """Psi = mu/2 (Fe:Fe - 3) - mu ln Je + lambda/2 (ln Je)^2.

    ``mu`` and ``lmbda`` may be floats or UFL constants; ``from_young`` builds them from
    E and nu after checking their ranges.
    """

    mu: Any
    lmbda: Any

    @staticmethod
    def lame(E: float, nu: float) -> tuple[float, float]:
        if not E > 0:
            raise MaterialParameterError(f"material.E: must be positive, got {E}")
        if not 0 <= nu < 0.5:
            raise MaterialParameterError(f"material.nu: must be in [0, 0.5), got {nu}")
        return E / (2 * (1 + nu)), E * nu / ((1 + nu) * (1 - 2 * nu))

    def strain_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        d = ufl.shape(Fe)[0]
        Je = ufl.det(Fe)
        I1 = ufl.inner(Fe, Fe) + (3 - d)  # plane strain: the out-of-plane stretch is 1
        return self.mu / 2 * (I1 - 3) - self.mu * ufl.ln(Je) + self.lmbda / 2 * ufl.ln(Je) ** 2

    def first_piola(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        Fv = ufl.variable(Fe)
        return ufl.diff(self.strain_energy(Fv), Fv)

    def cauchy_stress(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """In-plane Cauchy stress sigma = Je^-1 P Fe^T (the out-of-plane part: ``cauchy_zz``)."""
        return self.first_piola(Fe) * Fe.T / ufl.det(Fe)

    def cauchy_zz(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """Out-of-plane Cauchy stress of plane strain (zero in 3D, where it is inside sigma)."""
        if ufl.shape(Fe)[0] == 3:
            return 0 * ufl.det(Fe)
        Je = ufl.det(Fe)
        return self.lmbda * ufl.ln(Je) / Je
