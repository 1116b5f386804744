"""Active strain: the imposed cell shape changes Fa per region, and their schedule.

Owns the local frame (e_t circumferential about z, e_n the outward shell normal), the
through-thickness coordinate xi (-1 apical, +1 basal), the wedge profiles w(xi), the
stretches of the mesoderm (apical constriction and apico-basal elongation), of the
ectoderm (apico-basal shortening, "ectodermal pushing") and of the passive caps, and the
pseudo-time schedule omega = rate * tau. Fa is diagonal in the frame:

    Fa = I + (a_t - 1) e_t (x) e_t + (a_n - 1) e_n (x) e_n,   det Fa = a_t a_n.

Region weights chi_meso and chi_ecto (the caps take the rest) are per-cell indicators for
sharp borders or smooth functions for ``geometry.border_width`` > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import ufl
from dolfinx import fem


class ActiveStrainLimitError(RuntimeError):
    """det Fa <= 0 somewhere: the model's limit for this wedge and layering, not a solver failure."""


@dataclass
class Schedule:
    """omega_ac = rate_ac tau, omega_el = rate_el tau."""

    rate_ac: float
    rate_el: float

    def omegas(self, tau: float) -> tuple[float, float]:
        return self.rate_ac * tau, self.rate_el * tau


def wedge_normalisation(omega_ac: float) -> float:
    """omega / sinh(omega), the exponential wedge's factor that keeps its thickness mean 1."""
    return 1.0 if abs(omega_ac) < 1e-8 else omega_ac / math.sinh(omega_ac)


def circumferential_frame(mesh, normal):
    """(e_t, e_n): e_t about the z axis (the ring's centre in 2D), e_n the normal made orthogonal to it."""
    X = ufl.SpatialCoordinate(mesh)
    tiny = 1e-12  # the frame is only used where the caps' weight is not 1 (away from the axis)
    r = ufl.sqrt(X[0] ** 2 + X[1] ** 2 + tiny)
    e_t = ufl.as_vector([-X[1] / r, X[0] / r] + ([0.0] if mesh.geometry.dim == 3 else []))
    n = normal - ufl.dot(normal, e_t) * e_t
    return e_t, n / ufl.sqrt(ufl.dot(n, n) + tiny)


class ActiveStrain:
    """Fa as a UFL expression of the frame, xi, the region weights and two Constants."""

    def __init__(self, mesh, xi, e_t, e_n, chi_meso, chi_ecto, wedge: str, ectoderm: bool):
        self.mesh = mesh
        self.wedge = wedge
        self.omega_ac = fem.Constant(mesh, 0.0)
        self.omega_el = fem.Constant(mesh, 0.0)
        self.wedge_norm = fem.Constant(mesh, 1.0)
        self.ectoderm_on = fem.Constant(mesh, 1.0 if ectoderm else 0.0)
        self.xi, self.e_t, self.e_n = xi, e_t, e_n
        self.chi_meso, self.chi_ecto = chi_meso, chi_ecto

    def set_tau(self, schedule: Schedule, tau: float) -> None:
        w_ac, w_el = schedule.omegas(tau)
        self.omega_ac.value = w_ac
        self.omega_el.value = w_el
        self.wedge_norm.value = wedge_normalisation(w_ac)

    def wedge_profile(self):
        if self.wedge == "paper":
            return 1 + self.omega_ac * self.xi
        return ufl.exp(self.omega_ac * self.xi) * self.wedge_norm

    def stretches(self):
        """(a_t, a_n): the stretches along e_t and e_n, blended over the regions."""
        w_el = self.omega_el
        w_ecto = self.ectoderm_on * w_el
        meso_t, meso_n = self.wedge_profile() / (1 + w_el), 1 + w_el
        ecto_t, ecto_n = 1 + w_ecto, 1 / (1 + w_ecto)
        cap = 1 - self.chi_meso - self.chi_ecto
        a_t = self.chi_meso * meso_t + self.chi_ecto * ecto_t + cap
        a_n = self.chi_meso * meso_n + self.chi_ecto * ecto_n + cap
        return a_t, a_n

    def tensor(self, inverse: bool = False):
        a_t, a_n = self.stretches()
        if inverse:
            a_t, a_n = 1 / a_t, 1 / a_n
        d = self.mesh.geometry.dim
        return ufl.Identity(d) + (a_t - 1) * ufl.outer(self.e_t, self.e_t) + (a_n - 1) * ufl.outer(self.e_n, self.e_n)

    def det(self):
        a_t, a_n = self.stretches()
        return a_t * a_n

    def omega_fields(self):
        """Cell fields for output: (omega_ac, omega_el) with omega_el < 0 for shortening."""
        return self.chi_meso * self.omega_ac, self.chi_meso * self.omega_el - self.chi_ecto * self.ectoderm_on * self.omega_el
