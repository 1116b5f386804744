"""Active strain: the imposed cell shape changes Fa per region, and their schedule.

Owns the local frame (e_t circumferential about z, e_n the outward shell normal), the
through-thickness coordinate xi (-1 apical, +1 basal), the wedge profiles w(xi), the
stretches of the mesoderm (apical constriction and apico-basal elongation), of the
ectoderm (apico-basal shortening, "ectodermal pushing") and of the passive caps, and the
pseudo-time schedule omega = rate * tau. Fa is diagonal in the frame:

    Fa = I + (a_t - 1) e_t (x) e_t + (a_n - 1) e_n (x) e_n,   det Fa = a_t a_n.

Region weights chi_meso and chi_ecto (the caps take the rest) are per-cell indicators for
sharp borders or smooth functions for ``geometry.border_width`` > 0. Within them each strain's
magnitude is the schedule's omega, or its activation field's local value (``activation``).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem

from ..solver.errors import ModelLimit
from .activation import ActivationFields


class ActiveStrainLimitError(ModelLimit):
    """det Fa <= 0 somewhere (or the paper's shortening at omega_el = 1), found before the step
    is tried: the model's limit for this wedge and layering, not a solver failure."""

    what = "det Fa <= 0 (the wedge)"


@dataclass
class Schedule:
    """omega_ac = rate_ac tau, omega_el = rate_el tau."""

    rate_ac: float
    rate_el: float

    def omegas(self, tau: float) -> tuple[float, float]:
        return self.rate_ac * tau, self.rate_el * tau


def wedge_normalisation(omega_ac: float) -> float:
    """omega / sinh(omega), the exponential wedge's factor that keeps its thickness mean 1."""
    if abs(omega_ac) < 1e-8:
        return 1.0
    return omega_ac / math.sinh(omega_ac) if abs(omega_ac) < 700 else 0.0  # sinh overflows past 710; the factor is < 1e-300


def circumferential_frame(mesh, normal):
    """(e_t, e_n): e_t about the z axis (the ring's centre in 2D), e_n the normal made orthogonal to it."""
    X = ufl.SpatialCoordinate(mesh)
    tiny = 1e-12  # the frame is only used where the caps' weight is not 1 (away from the axis)
    r = ufl.sqrt(X[0] ** 2 + X[1] ** 2 + tiny)
    e_t = ufl.as_vector([-X[1] / r, X[0] / r] + ([0.0] if mesh.geometry.dim == 3 else []))
    n = normal - ufl.dot(normal, e_t) * e_t
    return e_t, n / ufl.sqrt(ufl.dot(n, n) + tiny)


class ActiveStrain:
    """Fa as a UFL expression of the frame, xi, the region weights and two Constants.

    ``shortening`` is the ectoderm's form: ``inverse`` (a_t = 1 + w, a_n = 1/(1 + w)) or
    ``paper`` (the paper's J_el(-w): a_t = 1/(1 - w), a_n = 1 - w). ``frame`` is where Fa acts:
    ``continuum`` (diagonal in (e_t, e_n)) or ``parent`` (the paper's equation (2): J_a in each
    element's parent coordinates, with the wedge's shear term, mapped by the element's Jacobian;
    :func:`parent_axes` picks each cell's parent axes).
    """

    def __init__(self, mesh, xi, e_t, e_n, chi_meso, chi_ecto, wedge: str, ectoderm: bool,
                 shortening: str = "inverse", frame: str = "continuum",
                 fields: ActivationFields | None = None, rates: tuple[float, float] = (0.0, 0.0)):
        self.mesh = mesh
        self.wedge, self.shortening, self.frame = wedge, shortening, frame
        self.omega_ac = fem.Constant(mesh, 0.0)
        self.omega_el = fem.Constant(mesh, 0.0)
        self.wedge_norm = fem.Constant(mesh, 1.0)
        self.fields = fields
        # the local magnitudes: the Constants themselves where a strain has no activation field
        magnitude = fields.magnitude if fields is not None else (lambda name, omega, rate: omega)
        self.w_ac = magnitude("constriction", self.omega_ac, rates[0])
        self.w_el = magnitude("elongation", self.omega_el, rates[1])
        self.w_sh = magnitude("shortening", self.omega_el, rates[1])
        if self.w_ac is self.omega_ac:
            self._wedge_norm = self.wedge_norm
        else:  # omega / sinh(omega) point by point, 1 where the constriction has not started
            w = self.w_ac
            self._wedge_norm = ufl.conditional(ufl.lt(abs(w), 1e-8), 1.0, w / ufl.sinh(w))
        self.ectoderm_on = fem.Constant(mesh, 1.0 if ectoderm else 0.0)
        self.xi, self.e_t, self.e_n = xi, e_t, e_n
        self.chi_meso, self.chi_ecto = chi_meso, chi_ecto
        self.axes = parent_axes(mesh, e_t, e_n) if frame == "parent" else None
        self.reference = reference_coordinates(mesh) if frame == "parent" else None

    def set_tau(self, schedule: Schedule, tau: float) -> None:
        w_ac, w_el = schedule.omegas(tau)
        self.omega_ac.value = w_ac
        self.omega_el.value = w_el
        self.wedge_norm.value = wedge_normalisation(w_ac)
        if self.fields is not None:
            self.fields.set_tau(tau)

    def wedge_profile(self, xi=None):
        """w(xi), the mesoderm's circumferential stretch across the thickness (xi: -1 apical, +1 basal)."""
        xi = self.xi if xi is None else xi
        if self.wedge == "paper":
            return 1 + self.w_ac * xi
        return ufl.exp(self.w_ac * xi) * self._wedge_norm

    def wedge_slope(self, xi):
        """dw/dxi: the shear term of the parent-domain wedge (the paper's xi_1 omega_ac, per unit xi_1)."""
        if self.wedge == "paper":
            return self.w_ac
        return self.w_ac * ufl.exp(self.w_ac * xi) * self._wedge_norm

    def ectoderm_stretches(self):
        """(a_t, a_n) of the ectoderm's apico-basal shortening (``shortening``)."""
        w = self.ectoderm_on * self.w_sh
        if self.shortening == "paper":
            return 1 / (1 - w), 1 - w
        return 1 + w, 1 / (1 + w)

    def stretches(self, xi=None):
        """(a_t, a_n): the stretches along e_t and e_n (the parent frame: along xi_1 and xi_2), blended over the regions."""
        w_el = self.w_el
        meso_t, meso_n = self.wedge_profile(xi) / (1 + w_el), 1 + w_el
        ecto_t, ecto_n = self.ectoderm_stretches()
        cap = 1 - self.chi_meso - self.chi_ecto
        a_t = self.chi_meso * meso_t + self.chi_ecto * ecto_t + cap
        a_n = self.chi_meso * meso_n + self.chi_ecto * ecto_n + cap
        return a_t, a_n

    def tensor(self, inverse: bool = False):
        if self.frame == "parent":
            return self._parent_tensor(inverse)
        a_t, a_n = self.stretches()
        if inverse:
            a_t, a_n = 1 / a_t, 1 / a_n
        d = self.mesh.geometry.dim
        return ufl.Identity(d) + (a_t - 1) * ufl.outer(self.e_t, self.e_t) + (a_n - 1) * ufl.outer(self.e_n, self.e_n)

    def det(self):
        a_t, a_n = self.stretches(self._thickness_xi())
        return a_t * a_n  # J_a is triangular in the parent frame: its determinant is the diagonal's

    def thickness_stretch(self):
        """a_n, the apico-basal stretch (the paper's shortening must keep it positive)."""
        return self.stretches(self._thickness_xi())[1]

    def _thickness_xi(self):
        """The through-thickness coordinate the wedge reads: the field xi, or the parent xi_2."""
        return self._parent_xi()[1] if self.frame == "parent" else None

    def totals(self) -> dict[str, object]:
        """The integrands of the active strains' totals over a surface (``runs.columns.ACTIVATION_TOTALS``):
        omega_ac and omega_el where the mesoderm is, the shortening's magnitude (>= 0) where the
        ectoderm is (0 with the ectoderm passive)."""
        return {"omega_ac_total": self.chi_meso * self.w_ac, "omega_el_total": self.chi_meso * self.w_el,
                "omega_sh_total": self.chi_ecto * self.ectoderm_on * self.w_sh}

    def omega_fields(self):
        """Cell fields for output: (omega_ac, omega_el) with omega_el < 0 for shortening."""
        return self.chi_meso * self.w_ac, self.chi_meso * self.w_el - self.chi_ecto * self.ectoderm_on * self.w_sh

    # ---------------------------------------------------------------- the paper's element
    def _parent_xi(self):
        """(xi_1, xi_2, ...): the parent coordinates in [-1, 1] of the point in its element."""
        return self.axes * (2 * self.reference - ufl.as_vector([1.0] * self.mesh.geometry.dim))

    def parent_matrix(self):
        """J_a in the parent coordinates (xi_1 round the body, xi_2 apical to basal, xi_3 along the
        meridian): the paper's J_el J_ac in the mesoderm, J_el(-omega_el) in the ectoderm, I in the caps."""
        d = self.mesh.geometry.dim
        xi = self._parent_xi()
        w_el = self.w_el
        ecto_t, ecto_n = self.ectoderm_stretches()
        rows = [[0.0] * d for _ in range(d)]
        rows[0][0] = self.wedge_profile(xi[1]) / (1 + w_el)
        rows[0][1] = xi[0] * self.wedge_slope(xi[1]) / (1 + w_el)
        rows[1][1] = 1 + w_el
        if d == 3:
            rows[2][2] = 1.0
        meso = ufl.as_matrix(rows)
        ecto = ufl.as_matrix([[ecto_t if (i == j == 0) else ecto_n if (i == j == 1) else 1.0 if i == j else 0.0
                               for j in range(d)] for i in range(d)])
        cap = 1 - self.chi_meso - self.chi_ecto
        return self.chi_meso * meso + self.chi_ecto * ecto + cap * ufl.Identity(d)

    def _parent_tensor(self, inverse: bool):
        """F_a = J_xi^-1 J_a J_xi (the paper's equation (2)), J_xi = d xi / dX."""
        J_xi = 2 * self.axes * ufl.JacobianInverse(self.mesh)
        J_a = self.parent_matrix()
        return ufl.inv(J_xi) * (ufl.inv(J_a) if inverse else J_a) * J_xi


def parent_axes(mesh, e_t, e_n) -> fem.Function:
    """Per cell, the signed permutation S that gives the paper's parent coordinates from dolfinx's
    reference coordinates r in [0, 1]^d: xi = S (2 r - 1), xi_1 along the reference axis closest to
    e_t, xi_2 along the one closest to -e_n (so xi_2 = -1 on the apical side, +1 on the basal),
    xi_3 (3D) along the remaining one. A DG0 tensor field, chosen at each cell's midpoint."""
    d = mesh.geometry.dim
    S = fem.functionspace(mesh, ("DG", 0, (d, d)))
    J = ufl.Jacobian(mesh)
    along = fem.Expression(ufl.as_vector([ufl.dot(J[:, k], e) for e in (e_t, e_n) for k in range(d)]),
                           S.element.interpolation_points)
    cell_map = mesh.topology.index_map(mesh.topology.dim)
    n_cells = cell_map.size_local + cell_map.num_ghosts
    values = along.eval(mesh, np.arange(n_cells, dtype=np.int32)).reshape(n_cells, 2, d)
    k_t = np.argmax(np.abs(values[:, 0]), axis=1)
    normal = np.abs(values[:, 1]).copy()
    normal[np.arange(n_cells), k_t] = -1.0  # the thickness axis is another axis than the round one
    k_n = np.argmax(normal, axis=1)
    table = np.zeros((n_cells, d, d))
    cells = np.arange(n_cells)
    table[cells, 0, k_t] = np.sign(values[cells, 0, k_t])
    table[cells, 1, k_n] = -np.sign(values[cells, 1, k_n])
    if d == 3:
        k_m = 3 - k_t - k_n
        table[cells, 2, k_m] = 1.0
    axes = fem.Function(S, name="parent_axes")
    blocks = S.dofmap.list[:, 0]
    axes.x.array.reshape(-1, d * d)[blocks] = table.reshape(n_cells, d * d)
    return axes


def reference_coordinates(mesh) -> fem.Function:
    """The point's coordinates r in its cell's reference cell [0, 1]^d, as a discontinuous Q1 field
    (exact: Q1 reproduces them; FFCx takes no ``CellCoordinate`` in these forms)."""
    d = mesh.geometry.dim
    W = fem.functionspace(mesh, ("DG", 1, (d,)))
    points = W.element.interpolation_points  # the reference vertices, in the element's dof order
    r = fem.Function(W, name="reference_coordinates")
    r.x.array.reshape(-1, d)[W.dofmap.list] = points[None, :, :d]
    return r
