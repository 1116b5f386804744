"""Material: the compressible epithelium, in the intermediate configuration.

Owns the strain energies Psi(Fe), the paper's Neo-Hookean (its equation (1)) and a Gent
solid that stiffens as it strains, each the sum of a distortional part and the volumetric part
lambda/2 (ln Je)^2, the elastic energy of a body on either rule for that part
(``elastic_energy_parts``: the full rule, or the reduced one that keeps nu -> 1/2 from locking), the
stresses derived from them with ``ufl.diff`` (first Piola-Kirchhoff and Cauchy), and the
``Material`` Protocol the model is written against. Plane strain in 2D: the out-of-plane stretch
is 1, so Fe:Fe gains 1 and det Fe is the in-plane determinant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import ufl


class Material(Protocol):
    """What the model asks of a material: the energy per unit intermediate volume of Fe, split
    into its distortional part and the volumetric part that carries lambda (the one that locks
    as nu -> 1/2), their sum, and the Cauchy stress derived from it (in-plane, and the
    out-of-plane part of plane strain)."""

    def distortional_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def volumetric_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def strain_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def cauchy_stress(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...

    def cauchy_zz(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr: ...


class MaterialParameterError(ValueError):
    """A material parameter outside its physical range."""


def _first_piola(material, Fe):
    Fv = ufl.variable(Fe)
    return ufl.diff(material.strain_energy(Fv), Fv)


def _volumetric(lmbda, Fe):
    return lmbda / 2 * ufl.ln(ufl.det(Fe)) ** 2


def _plane_strain_zz(lmbda, Fe):
    """The out-of-plane Cauchy stress of plane strain for an energy whose I1 part has no
    out-of-plane stretch beyond 1: lambda ln Je / Je (zero in 3D, where it is inside sigma)."""
    if ufl.shape(Fe)[0] == 3:
        return 0 * ufl.det(Fe)
    Je = ufl.det(Fe)
    return lmbda * ufl.ln(Je) / Je


VOLUMETRIC_RULES = ("full", "reduced")


def elastic_energy_parts(material: Material, Fe: ufl.core.expr.Expr, det_Fa: ufl.core.expr.Expr, dx: ufl.Measure,
                         degree: int, volumetric: str) -> tuple[ufl.Form, ufl.Form | None]:
    """The elastic energy int det(Fa) Psi(Fe) dX of a body of Lagrange elements of ``degree``
    (``material.volumetric``), as (the part on ``dx``, the part on the reduced rule or None); the
    energy is their sum. ``full``: all of Psi on ``dx``. ``reduced``: the volumetric part on
    the Gauss rule one point per direction short of the element's (Q1: its centre; Q2: 2 per
    direction), the distortional part on ``dx``. That is the mixed element with a discontinuous
    pressure of one degree less (Q1-P0, Q2-Q1disc), its pressure condensed out cell by cell
    (Malkus and Hughes 1978), so that nu -> 1/2 does not lock; the distortional part on the full
    rule leaves no spurious zero-energy mode, and the energy stays an energy (its Hessian the
    Newton matrix)."""
    if volumetric not in VOLUMETRIC_RULES:
        raise ValueError(f"material.volumetric: one of {VOLUMETRIC_RULES}, got {volumetric!r}")
    if volumetric == "full":
        return det_Fa * material.strain_energy(Fe) * dx, None
    return (det_Fa * material.distortional_energy(Fe) * dx,
            det_Fa * material.volumetric_energy(Fe) * reduced_rule(dx, degree))


def reduced_rule(dx: ufl.Measure, degree: int) -> ufl.Measure:
    """``dx`` on the Gauss rule of the reduced volumetric energy of elements of ``degree``: one point
    per direction short of the element's full rule (quadrature degree 2 (degree - 1))."""
    return dx.reconstruct(metadata={"quadrature_degree": 2 * (degree - 1)})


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

    def distortional_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """mu/2 (Fe:Fe - 3) - mu ln Je: zero stress at Fe = I, and of order mu in a volume change."""
        d = ufl.shape(Fe)[0]
        I1 = ufl.inner(Fe, Fe) + (3 - d)  # plane strain: the out-of-plane stretch is 1
        return self.mu / 2 * (I1 - 3) - self.mu * ufl.ln(ufl.det(Fe))

    def volumetric_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return _volumetric(self.lmbda, Fe)

    def strain_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return self.distortional_energy(Fe) + self.volumetric_energy(Fe)

    def first_piola(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return _first_piola(self, Fe)

    def cauchy_stress(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """In-plane Cauchy stress sigma = Je^-1 P Fe^T (the out-of-plane part: ``cauchy_zz``)."""
        return self.first_piola(Fe) * Fe.T / ufl.det(Fe)

    def cauchy_zz(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """Out-of-plane Cauchy stress of plane strain (zero in 3D, where it is inside sigma)."""
        return _plane_strain_zz(self.lmbda, Fe)


@dataclass(frozen=True)
class Gent:
    """Psi = -mu Jm/2 ln(1 - x/Jm) + lambda/2 (ln Je)^2, x = I1 - 3 - 2 ln Je.

    x is the Neo-Hookean's distortional measure (its energy is mu/2 x + lambda/2 (ln Je)^2),
    non-negative and of second order in the strain, so this Gent solid (Gent 1996, applied to
    it) has the Neo-Hookean's small-strain limit for every ``jm``, tends to it as jm -> inf
    (Psi = mu/2 x + mu x^2 / (4 Jm) + ...), and stiffens without bound as x approaches ``jm``:
    a strain-stiffening solid, in which a crease does not nucleate when ``jm`` is small (Jin and
    Suo, J. Mech. Phys. Solids 74:68, 2015). A state with x >= Jm has no energy (NaN): Newton
    cuts the step. With I1 - 3 in place of x the small-strain limit would gain a bulk stiffness
    of mu / Jm: the Gent of rubber, which is nearly incompressible, does not have to care."""

    mu: Any
    lmbda: Any
    jm: Any

    def distortional_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        d = ufl.shape(Fe)[0]
        x = ufl.inner(Fe, Fe) + (3 - d) - 3 - 2 * ufl.ln(ufl.det(Fe))
        return -self.mu * self.jm / 2 * ufl.ln(1 - x / self.jm)

    def volumetric_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return _volumetric(self.lmbda, Fe)

    def strain_energy(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return self.distortional_energy(Fe) + self.volumetric_energy(Fe)

    def first_piola(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return _first_piola(self, Fe)

    def cauchy_stress(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """In-plane Cauchy stress sigma = Je^-1 P Fe^T (the out-of-plane part: ``cauchy_zz``)."""
        return self.first_piola(Fe) * Fe.T / ufl.det(Fe)

    def cauchy_zz(self, Fe: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        """Out-of-plane Cauchy stress of plane strain: P = mu Jm/(Jm - x) (Fe - Fe^-T) + lambda ln Je Fe^-T,
        whose distortional part vanishes for the out-of-plane stretch of 1, so it is the Neo-Hookean's."""
        return _plane_strain_zz(self.lmbda, Fe)
