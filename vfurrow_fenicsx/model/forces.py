"""Active forces: the contractile tensions and the lateral stress of ``forces``, as energies.

Owns the scene's active forces on the reference body and their energy (docs/model.md section
12), divided by E as every energy of the model is:

- ``apical_tension`` T_a (Pa um): T_a/E x the current apical area (length per unit depth in 2D),
  Nanson's J |F^-T N| dA on the apical facets (``tension.surface_energy``);
- ``basal_tension``: the passive cortex ``material.basal_tension`` plus a signed active change
  (basal relaxation when negative; the scene keeps the sum >= 0), the same form on the basal facets;
- ``lateral_stress`` s (Pa): s/E x |F e_n| per reference volume, the current length of the
  apico-basal fibre of reference direction e_n (the active strains' shell normal): its first
  Piola stress s (F e_n / |F e_n|) (x) e_n is a uniaxial pull of s per reference area across
  the fibre, along the fibre as it now lies, whatever its stretch.

Each force at a point is magnitude x region weight x the field's factor x its ramp, the ramp
min(rate (tau - onset), 1) (``activation.ActivationFields.ramp``). A force of magnitude 0 adds no
term, so a scene without forces has exactly the forms it had before them. Every term is an energy
of u alone, so ``ufl.derivative`` gives its residual and a symmetric Newton matrix.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import ufl
from dolfinx import fem

from ..config import Forces as ForcesConfig
from ..config import Geometry as GeometryConfig
from .activation import ActivationFields
from .tension import surface_energy


class ActiveForces:
    """The acting forces of a scene on one mesh, with the passive basal cortex they add to."""

    def __init__(self, mesh, geo: GeometryConfig, forces: ForcesConfig, E: float, passive_basal: float,
                 chi_meso, chi_ecto, e_n):
        self.acting = forces.acting()
        self.fields = ActivationFields(mesh, geo, forces.fields())
        self.E, self.passive_basal = E, passive_basal
        self.e_n = e_n
        self._weights = {"mesoderm": chi_meso, "ectoderm": chi_ecto, "trunk": chi_meso + chi_ecto, "all": 1.0}
        # magnitude / E: the energy's units (um for a tension, 1 for a stress)
        self._magnitude = {name: fem.Constant(mesh, f.magnitude / E) for name, f in self.acting.items()}
        self._passive = fem.Constant(mesh, passive_basal / E)

    def set_tau(self, tau: float) -> None:
        self.fields.set_tau(tau)

    def magnitude_constant(self, name: str) -> fem.Constant:
        """The Constant of the acting force ``name``'s magnitude over E (a sensitivity moves it)."""
        return self._magnitude[name]

    @property
    def passive_constant(self) -> fem.Constant:
        """The Constant of the passive basal cortex's tension over E."""
        return self._passive

    def local(self, name: str):
        """The force ``name`` over E at each point (a UFL expression): magnitude x weight x ramp."""
        f = self.acting[name]
        return self._magnitude[name] * self._weights[f.region] * self.fields.ramp(name, f.rate)

    def basal_tension(self):
        """The basal surface's tension over E: the passive cortex plus the active change (None if both are 0)."""
        if "basal_tension" in self.acting:
            return self._passive + self.local("basal_tension") if self.passive_basal > 0 else self.local("basal_tension")
        return self._passive if self.passive_basal > 0 else None

    def energy(self, F, dx: ufl.Measure, ds_apical: ufl.Measure, ds_basal: ufl.Measure) -> ufl.Form | None:
        """The forces' energy over E at the deformation gradient F (None when no force acts)."""
        terms = []
        if "apical_tension" in self.acting:
            terms.append(surface_energy(self.local("apical_tension"), F, ds_apical))
        basal = self.basal_tension()
        if basal is not None:
            terms.append(surface_energy(basal, F, ds_basal))
        if "lateral_stress" in self.acting:
            fibre = F * self.e_n
            terms.append(self.local("lateral_stress") * ufl.sqrt(ufl.dot(fibre, fibre)) * dx)
        return sum(terms[1:], terms[0]) if terms else None

    def nominal(self, name: str, tau: float) -> float:
        """The force ``name`` (Pa um or Pa) at tau where its factor is 1 and it starts at tau = 0:
        magnitude x min(rate tau, 1) (the basal one with the passive cortex added)."""
        f = self.acting.get(name)
        value = 0.0 if f is None else f.magnitude * min(f.rate * max(tau, 0.0), 1.0)
        return value + (self.passive_basal if name == "basal_tension" else 0.0)

    def output_fields(self) -> list[fem.Function]:
        """The factor and onset fields of the forces that have a field."""
        return self.fields.output_fields()
