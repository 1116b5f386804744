"""Activation fields: where on the reference body and from when each active strain or force acts.

Owns the evaluation of a :class:`~vfurrow_fenicsx.config.ActivationField` on the reference body:
its factor (a profile of the distance from the ventral midline times a smooth axial extent) and
its onset in pseudo-time, both interpolated as Lagrange fields of the mesh's degree, and the
local magnitudes they give as UFL expressions: a strain's grows without end, a force's ramps to
its magnitude and holds (``model.forces``),

    omega(X, tau) = factor(X) * rate * max(tau - onset(X), 0),
    ramp(X, tau)  = factor(X) * min(rate * max(tau - onset(X), 0), 1).

The distance from the ventral midline is the reference apical arclength s = |theta| r_foot of the
point's foot on the apical surface, the measure the mesoderm's smooth border uses; the axial
position is the foot's distance from the posterior pole as a fraction of the egg length.
A uniform field is no field at all: the active strain then keeps its Constant, so a scene without
fields gives today's forms exactly. A built field's parameters may be changed in place
(:meth:`ActivationFields.set_field`: the factor and onset interpolated again).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import numpy as np
import ufl
from dolfinx import fem

from ..config import ActivationField
from ..config import Geometry as GeometryConfig
from .geometry import foot_points, smoothstep


def profile(field: ActivationField, s_um: np.ndarray) -> np.ndarray:
    """The factor round the body at reference distances ``s_um`` (um) from the ventral midline."""
    s = s_um / field.to_um(1.0)  # in the field's unit
    if field.profile == "uniform":
        return np.ones_like(s)
    if field.profile == "sigmoid":
        k, h = field.steepness, field.half_width
        # normalised to 1 on the midline; the exponent is clipped where the factor is 0 to round-off
        return (1 + np.exp(-k * h)) / (1 + np.exp(np.minimum(k * (s - h), 700.0)))
    if field.profile == "gaussian":
        return np.exp(-0.5 * (s / field.width) ** 2)
    from scipy.interpolate import PchipInterpolator

    table = np.asarray(field.table, dtype=float)
    # PCHIP: C1 and without overshoot, so factors stay within the table's range (>= 0)
    values = PchipInterpolator(table[:, 0], table[:, 1], extrapolate=False)(np.clip(s, table[0, 0], table[-1, 0]))
    return np.clip(values, table[:, 1].min(), table[:, 1].max())  # round-off at the ends


def variation_extent(field: ActivationField) -> float:
    """The distance from the ventral midline (um) beyond which the profile is constant (to about
    1 % of its midline value for the sigmoid and 0.1 % for the gaussian): where a graded mesh may
    coarsen."""
    if field.profile == "uniform":
        return 0.0
    if field.profile == "sigmoid":
        return field.to_um(field.half_width + 5.0 / field.steepness)
    if field.profile == "gaussian":
        return field.to_um(3.7 * field.width)
    return field.to_um(field.table[-1][0])


def axial_fraction(geo: GeometryConfig, z_foot: np.ndarray) -> np.ndarray:
    """The distance of the foot point from the posterior pole as a fraction of the egg length."""
    return (z_foot + geo.length / 2) / geo.length


def axial_extent(field: ActivationField, geo: GeometryConfig, z_foot: np.ndarray) -> np.ndarray:
    """1 between axial_from and axial_to, with C1 edges axial_edge wide; 1 everywhere in 2D."""
    if geo.dimension == 2 or (field.axial_from == 0 and field.axial_to == 1):
        return np.ones_like(z_foot)
    z = axial_fraction(geo, z_foot) * geo.length  # um from the posterior pole
    start, end = field.axial_from * geo.length, field.axial_to * geo.length
    rise = smoothstep(z - start, field.axial_edge) if field.axial_from > 0 else 1.0
    fall = smoothstep(end - z, field.axial_edge) if field.axial_to < 1 else 1.0
    return rise * fall


def onset(field: ActivationField, geo: GeometryConfig, z_foot: np.ndarray) -> np.ndarray:
    """The pseudo-time at which the strain starts, at each foot point (0 without an onset)."""
    if field.onset_speed is None or geo.dimension == 2:
        return np.zeros_like(z_foot)
    return np.abs(axial_fraction(geo, z_foot) - field.onset_position) / field.onset_speed


class ActivationFields:
    """The non-uniform fields of a set of strains or forces on one mesh: per name a factor and an onset field."""

    def __init__(self, mesh, geo: GeometryConfig, fields: dict[str, ActivationField]):
        self.fields = dict(fields)
        self.geo = geo
        self.tau = fem.Constant(mesh, 0.0)
        self.mesh = mesh
        # a field with an onset builds its strain from its rate (rate x the time since its onset):
        # a Constant per such strain, so that a sensitivity can move the rate in a built model
        self.rate: dict[str, fem.Constant] = {}
        Q = fem.functionspace(mesh, ("Lagrange", mesh.geometry.cmaps[0].degree))
        self.factor: dict[str, fem.Function] = {}
        self.onset: dict[str, fem.Function] = {}
        for name, field in fields.items():
            self.factor[name] = fem.Function(Q, name=f"{name}_factor")
            if field.onset_speed is not None:
                self.onset[name] = fem.Function(Q, name=f"{name}_onset")
            self._interpolate(name)

    def _interpolate(self, name: str) -> None:
        field, geo = self.fields[name], self.geo

        def factor_at(x):
            _, _, theta, r_foot, z_foot = foot_points(geo, x)
            return profile(field, np.abs(theta) * r_foot) * axial_extent(field, geo, z_foot)

        self.factor[name].interpolate(factor_at)
        if name in self.onset:
            self.onset[name].interpolate(lambda x: onset(field, geo, foot_points(geo, x)[4]))

    def set_field(self, name: str, field: ActivationField) -> None:
        """Field ``name`` at other parameters on the same mesh: its factor and onset interpolated
        again in place, so the forms see them at their next assembly (a sensitivity moves a field's
        parameter so). The field keeps whether it has an onset: ``onset_speed`` set or null as built."""
        if (field.onset_speed is None) != (name not in self.onset):
            raise ValueError(f"{name}: onset_speed cannot be set or cleared in a built model")
        self.fields[name] = field
        self._interpolate(name)

    def set_tau(self, tau: float) -> None:
        self.tau.value = tau

    def magnitude(self, name: str, omega, rate: float):
        """The local magnitude of strain ``name`` whose uniform value is the Constant ``omega``
        (= rate * tau): ``omega`` itself when the strain has no field."""
        if name not in self.factor:
            return omega
        if name not in self.onset:
            return self.factor[name] * omega
        self.rate[name] = fem.Constant(self.mesh, float(rate))
        return self.factor[name] * self.rate[name] * self.elapsed(name)

    def set_rate(self, name: str, rate: float) -> None:
        """The rate of strain ``name``'s field with an onset (none else takes one: a field without
        an onset scales the schedule's omega)."""
        if name in self.rate:
            self.rate[name].value = float(rate)

    def elapsed(self, name: str):
        """The pseudo-time since field ``name`` started here: tau - onset, 0 before it (tau without an onset)."""
        if name not in self.onset:
            return self.tau
        return ufl.max_value(self.tau - self.onset[name], 0.0)

    def ramp(self, name: str, rate: float):
        """factor x min(rate x elapsed, 1): a force's share of its magnitude here, growing from the
        onset and held from onset + 1/rate on (the factor 1 where ``name`` has no field)."""
        ramp = ufl.min_value(rate * self.elapsed(name), 1.0)
        return self.factor[name] * ramp if name in self.factor else ramp

    def output_fields(self) -> list[fem.Function]:
        """The factor and onset fields, written once with the mesh for ParaView."""
        return [*self.factor.values(), *self.onset.values()]
