"""Scene configuration: the YAML schema, its defaults, units and validation.

This module owns the one source of truth for every scene key: its type, unit, default
and one-line meaning (``docs/config.md`` is generated from it), the named presets (measured
discretisation choices that a scene's own keys override), loading a YAML file (with
its ``base:`` scenes: a file may name another, relative to itself, and override keys of
it; nested sections merge), applying dotted ``--set KEY=VALUE`` overrides typed by the
schema, and turning every validation failure into a :class:`ConfigError` that names the key.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any, ClassVar, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator


class ConfigError(ValueError):
    """A scene that cannot be run; the message names the offending key, one line per error
    (a scene with several errors has them all)."""

    def within(self, where: str) -> ConfigError:
        """The same errors, each line prefixed with ``where: `` (e.g. the study case they belong to)."""
        return ConfigError("\n".join(f"{where}: {line}" for line in str(self).splitlines()))


def _field(default: Any, unit: str, doc: str, **kw: Any) -> Any:
    return Field(default, description=doc, json_schema_extra={"unit": unit}, **kw)


class _Section(BaseModel):
    # NaN and inf are no value of any key (a YAML .nan or .inf is refused naming its key), but
    # active.alpha's inf, which says so itself
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


class Geometry(_Section):
    """The embryo body of revolution (3D) or its cross-section ring (2D)."""

    dimension: Literal[2, 3] = _field(3, "-", "3 for the embryo shell, 2 for the plane-strain cross-section ring")
    symmetry: Literal["auto", "full", "half", "quarter"] = _field(
        "auto", "-", "body simulated: full, half (left-right mirror x=0) or quarter (also the mid-transverse plane z=0; 3D "
        "only); auto = the smallest body the scene's symmetries allow (the quarter body in 3D unless an activation field "
        "is not symmetric about the middle of the egg, then the half body; the half ring in 2D), recorded in run.json")
    length: float = _field(500.0, "um", "anterior-posterior length of the embryo (apical surface)", gt=0)
    diameter: float = _field(180.0, "um", "diameter of the widest cross-section (apical surface)", gt=0)
    thickness: float = _field(32.0, "um", "thickness of the epithelium (apical to basal)", gt=0)
    profile: Literal["superellipse", "ellipsoid"] = _field(
        "superellipse", "-", "meridian outline: (r/R)^2 + |z/a|^n = 1 with n = profile_exponent (superellipse) or n = 2 "
            "(ellipsoid)")
    profile_exponent: float = _field(
        4.0, "-", "exponent n of the superellipse outline; larger n gives blunter poles (n = 2 is the "
            "ellipsoid)", ge=2.0, le=12.0)
    mesoderm_half_angle: float = _field(
        40.0, "deg", "angular half-width of the ventral mesoderm strip about the ventral midline; "
                     "0 = no mesoderm, the control: the whole trunk is ectoderm", ge=0, lt=180)
    mesoderm_center: float = _field(
        0.0, "deg", "angle of the mesoderm's centre line from the ventral midline, towards +x: the regions, every "
        "activation profile, the graded mesh, the membrane's unilateral zone and the furrow's observables are centred "
        "there, so a scene off the midline is the centred one turned about the body's axis (2D only; it runs on the "
        "full ring)", gt=-180, le=180)
    cap_length: float = _field(
        75.0, "um", "axial length of each passive pole cap (anterior, posterior), measured from the pole", gt=0)
    border_width: float = _field(
        0.0, "um", "width of the smooth transition between regions; 0 gives sharp per-cell borders as in the paper", ge=0)

    @model_validator(mode="after")
    def _check(self) -> Geometry:
        radius = self.diameter / 2
        if self.thickness >= radius:
            raise ValueError(f"geometry.thickness: must be smaller than the radius {radius:g} um, got {self.thickness:g}")
        if self.dimension == 2 and self.symmetry == "quarter":
            raise ValueError("geometry.symmetry: quarter needs the AP axis; a 2D ring is full or half")
        if self.mesoderm_center != 0 and self.dimension == 3:
            raise ValueError("geometry.mesoderm_center: a mesoderm off the ventral midline is built for the 2D ring "
                             "only (its full body closes by self-contact, which 3D has not)")
        if self.mesoderm_center != 0 and self.symmetry in ("half", "quarter"):
            raise ValueError(f"geometry.mesoderm_center: a mesoderm {self.mesoderm_center:g} deg off the ventral "
                             f"midline is not mirror-symmetric about it: use geometry.symmetry full or auto, not "
                             f"{self.symmetry}")
        if self.dimension == 3 and self.length <= self.diameter:
            raise ValueError("geometry.length: must exceed geometry.diameter (a prolate embryo)")
        if self.dimension == 3 and 2 * self.cap_length >= self.length:
            raise ValueError("geometry.cap_length: the two caps must leave a trunk (2 cap_length < length)")
        return self


MAX_MESH_SIZE = 1.0e4  # um, 20 body lengths
MAX_CELLS = 1.0e7  # a mesh estimated finer is refused before the mesher tries (the finest in use: ~1e5)


class Mesh(_Section):
    """Discretisation of the body."""

    degree: Literal[1, 2] = _field(1, "-", "polynomial degree of the displacement and of the geometry (Q1 or Q2 "
        "hexahedra/quadrilaterals)")
    layers: int = _field(
        1, "-", "element layers through the thickness (1 as in the paper; more need geometry.border_width > 0 wherever a "
                "region border separates different active strains: a mesoderm, or in 3D the caps with ectodermal pushing)",
        ge=1, le=8)
    size: float = _field(12.0, "um", "target in-surface element edge length (at most 1e4: a size beyond the body "
                         "meshes with the mesher's least counts anyway)", gt=0, le=MAX_MESH_SIZE)
    size_circumferential: float | None = _field(
        None, "um", "edge length around the body (the ventral angle theta, where the furrow varies fast); null = mesh.size",
        gt=0, le=MAX_MESH_SIZE)
    size_axial: float | None = _field(
        None, "um", "edge length along the meridian (anterior-posterior, and radially in the pole caps; 3D only); null = "
        "mesh.size", gt=0, le=MAX_MESH_SIZE)
    size_dorsal: float | None = _field(
        None, "um", "grading round the body: the edge length far from the furrow (towards the dorsal midline), reached "
        "from mesh.size_circumferential by mesh.growth per element beyond the fine zone (the mesoderm, its border, "
        "the slopes of the activation profiles and mesh.fine_margin beyond them); null = no grading, "
        "mesh.size_circumferential all round", gt=0, le=MAX_MESH_SIZE)
    growth: float = _field(1.25, "-", "grading: the ratio of neighbouring element sizes beyond the fine zone",
                           ge=1.01, le=3.0)
    fine_margin: float = _field(
        40.0, "um", "grading: how far the fine zone reaches beyond the last variation of the active strain (the "
        "furrow's flanks, which the mesoderm pulls in)", ge=0, le=MAX_MESH_SIZE)
    size_axial_edge: float = _field(
        8.0, "um", "grading along the body (3D, with mesh.size_dorsal set): the edge length over the edges of the "
        "activation fields' axial extents and mesh.fine_margin beyond them, growing by mesh.growth to mesh.size_axial",
        gt=0, le=MAX_MESH_SIZE)
    quadrature_degree: int | None = _field(
        None, "-", "quadrature degree of the volume forms; null = 2 * degree (2-point Gauss through the thickness for "
            "Q1)", ge=1, le=10)
    cache_dir: str = _field("meshes/cache", "-", "folder of generated meshes, reused for the same geometry and mesh parameters")

    @property
    def circumferential(self) -> float:
        """The edge length around the body."""
        return self.size if self.size_circumferential is None else self.size_circumferential

    @property
    def axial(self) -> float:
        """The edge length along the meridian."""
        return self.size if self.size_axial is None else self.size_axial

    @property
    def graded(self) -> bool:
        """Whether the sizes round the body are graded (``size_dorsal`` set and coarser)."""
        return self.size_dorsal is not None and self.size_dorsal > self.circumferential

    @model_validator(mode="after")
    def _check_grading(self) -> Mesh:
        if self.size_dorsal is not None and self.size_dorsal < self.circumferential:
            raise ValueError(f"mesh.size_dorsal: the far size must be at least the fine one round the body "
                             f"({self.circumferential:g} um, mesh.size_circumferential), got {self.size_dorsal:g}")
        return self


class Material(_Section):
    """The epithelium's elasticity."""

    E: float = _field(1000.0, "Pa", "Young's modulus", gt=0)
    nu: float = _field(0.3, "-", "Poisson's ratio, in [0, 0.5)", ge=0, lt=0.5)
    model: Literal["neo_hookean", "gent"] = _field(
        "neo_hookean", "-", "strain energy: the paper's compressible Neo-Hookean, or a Gent solid with its small-strain "
        "limit, which stiffens without bound as the Neo-Hookean's distortional measure I1 - 3 - 2 ln Je approaches "
        "material.jm")
    jm: float = _field(1.0, "-", "Gent's limit of I1 - 3 - 2 ln Je (material.model: gent); large is the Neo-Hookean",
                       gt=0)
    basal_tension: float = _field(
        0.0, "Pa um", "surface tension of the basal surface (its cortex): an energy basal_tension x current basal area "
        "(length per unit depth in 2D)", ge=0)


class Active(_Section):
    """Imposed active cell shape changes and their pseudo-time schedule."""

    alpha: float = _field(4.0, "-", "ratio omega_ac / omega_el; 0 = no apical constriction, inf = no elongation", ge=0,
                          allow_inf_nan=True)
    rate_ac: float = _field(0.6, "1/tau", "d omega_ac / d tau (ignored when alpha = 0)", ge=0)
    rate_el: float | None = _field(
        None, "1/tau", "d omega_el / d tau; null = rate_ac / alpha (required when alpha = 0)", ge=0)
    rate_sum: float | None = _field(
        None, "1/tau", "d (omega_ac + omega_el) / d tau, split by alpha: rate_ac = rate_sum alpha / (1 + alpha), "
        "rate_el = rate_sum / (1 + alpha), finite at alpha = 0 and inf (the paper's alpha = 4 is 0.75); null = "
        "rate_ac fixed", gt=0)
    rate_norm: float | None = _field(
        None, "1/tau", "d |(omega_ac, omega_el)| / d tau, split by alpha: rate_ac = rate_norm alpha / sqrt(1 + alpha^2), "
        "rate_el = rate_norm / sqrt(1 + alpha^2); with 1, a run is a ray of the (omega_ac, omega_el) plane at the "
        "angle atan(alpha) from the omega_el axis and tau is the distance along it (the closure map); null = "
        "rate_ac fixed", gt=0)
    wedge: Literal["paper", "exponential"] = _field(
        "paper", "-", "apical constriction profile w(xi): paper = 1 + omega_ac xi, exponential = exp(omega_ac xi) omega_ac / "
            "sinh(omega_ac)")
    ectoderm: bool = _field(True, "-", "ectodermal pushing: apico-basal shortening of the ectoderm with omega_el")
    shortening: Literal["inverse", "paper"] = _field(
        "inverse", "-", "the ectoderm's apico-basal shortening: inverse = 1/(1 + omega_el) through the thickness and "
        "1 + omega_el round the body (valid for every omega_el); paper = the paper's J_el(-omega_el), 1 - omega_el "
        "through the thickness and 1/(1 - omega_el) round the body (equal to first order; its limit is omega_el = 1)")
    frame: Literal["continuum", "parent"] = _field(
        "continuum", "-", "where Fa is applied: continuum = diagonal in the local frame (e_t, e_n); parent = the "
        "paper's equation (2), J_a of equation (3) (with its shear term xi_1 omega_ac) in each element's parent "
        "coordinates, F_a = J_xi^-1 J_a J_xi: one Q1 layer only (the element's stress-free shape is the wedged "
        "cell's trapezoid, so the answer changes with the mesh by construction)")

    @field_validator("alpha", mode="before")
    @classmethod
    def _alpha_inf(cls, v: Any) -> Any:
        if isinstance(v, str) and v.strip().lower() in ("inf", "infinity", "+inf"):
            return math.inf
        return v

    @model_validator(mode="before")
    @classmethod
    def _split_rate(cls, data: Any) -> Any:
        """With rate_sum or rate_norm, alpha splits it into rate_ac and rate_el (given ones must agree)."""
        if not isinstance(data, dict):
            return data
        given = [k for k in ("rate_sum", "rate_norm") if data.get(k) is not None]
        if len(given) > 1:
            raise ValueError("active.rate_norm: give rate_sum or rate_norm, not both")
        if not given:
            return data
        key = given[0]
        try:
            alpha = cls._alpha_inf(data.get("alpha", cls.model_fields["alpha"].default))
            alpha, total = float(alpha), float(data[key])
        except (TypeError, ValueError):
            return data  # the field validators name the bad key
        if not (math.isfinite(total) and total > 0) or math.isnan(alpha) or alpha < 0:
            return data  # as here
        if math.isinf(alpha):
            split = {"rate_ac": total, "rate_el": 0.0}
        else:
            norm = 1 + alpha if key == "rate_sum" else math.sqrt(1 + alpha * alpha)
            split = {"rate_ac": total * alpha / norm, "rate_el": total / norm}
        for k, value in split.items():
            given_value = data.get(k)
            if given_value is not None and not math.isclose(float(given_value), value, rel_tol=1e-9, abs_tol=1e-15):
                raise ValueError(f"active.{k}: {given_value} contradicts {key} = {total:g} and alpha = {alpha:g} "
                                 f"(which give {value:g}); leave {k} out")
        return {**data, **split}

    @model_validator(mode="after")
    def _check(self) -> Active:
        if self.alpha == 0:
            if self.rate_el is None:
                raise ValueError("active.rate_el: alpha = 0 means no apical constriction; give rate_el explicitly")
            return self
        if self.rate_ac <= 0:
            raise ValueError(f"active.rate_ac: must be positive when alpha = {self.alpha:g} (alpha = 0 switches the wedge off)")
        if self.rate_el is not None:
            derived = 0.0 if math.isinf(self.alpha) else self.rate_ac / self.alpha
            if not math.isclose(self.rate_el, derived, rel_tol=1e-9, abs_tol=1e-15):
                raise ValueError(
                    f"active.rate_el: {self.rate_el:g} contradicts alpha = {self.alpha:g} and rate_ac = {self.rate_ac:g} "
                    f"(which give {derived:g}); leave rate_el null to derive it, or change alpha")
        return self

    @property
    def rates(self) -> tuple[float, float]:
        """(rate_ac, rate_el) resolved from alpha: the schedule is omega = rate * tau."""
        if self.alpha == 0:
            return 0.0, float(self.rate_el)
        if math.isinf(self.alpha):
            return self.rate_ac, 0.0
        return self.rate_ac, self.rate_ac / self.alpha


class ActivationField(_Section):
    """Where and when one active strain acts: its factor over the reference body (a profile of the
    distance from the ventral midline times an axial extent) and its onset in pseudo-time. The strain
    there is factor * rate * (tau - onset), 0 before the onset; the factor is 1 on the ventral
    midline for every profile but ``table``. The region weights still bound it: constriction and
    elongation act in the mesoderm, shortening in the ectoderm."""

    profile: Literal["uniform", "sigmoid", "gaussian", "table"] = _field(
        "uniform", "-", "round the body, as a function of the distance s from the ventral midline (reference apical "
        "arclength): uniform = 1; sigmoid = (1 + exp(-k s_h)) / (1 + exp(k (s - s_h))) with s_h = half_width and "
        "k = steepness; gaussian = exp(-s^2 / (2 width^2)); table = the monotone cubic (PCHIP) through the "
        "(distance, factor) pairs of table, constant beyond its ends")
    unit: Literal["um", "cells"] = _field(
        "um", "-", "unit of half_width, width and the table's distances (steepness is per unit): um, or cells of "
        "cell_width")
    cell_width: float | None = _field(None, "um", "apical width of one cell; required with unit = cells", gt=0)
    half_width: float = _field(50.0, "um | cells", "sigmoid: the distance from the ventral midline where the factor is "
                               "about 1/2", gt=0)
    steepness: float = _field(0.1, "1/um | 1/cell", "sigmoid: the slope k of the profile at its half width", gt=0)
    width: float = _field(30.0, "um | cells", "gaussian: the standard deviation of the profile", gt=0)
    table: list[tuple[float, float]] | None = _field(
        None, "um | cells, -", "table: (distance from the ventral midline, factor) pairs, distances increasing from 0, "
        "factors >= 0")
    axial_from: float = _field(
        0.0, "-", "3D: where the strain starts along the body, as a fraction of the egg length from the posterior pole "
        "(0 = the whole trunk, as without a field)", ge=0, le=1)
    axial_to: float = _field(1.0, "-", "3D: where the strain ends along the body (fraction of the egg length from the "
                             "posterior pole)", ge=0, le=1)
    axial_edge: float = _field(20.0, "um", "3D: width of the smooth (C1) edge of the axial extent", gt=0)
    onset_position: float = _field(
        0.5, "-", "3D: where the strain starts first, as a fraction of the egg length from the posterior pole", ge=0, le=1)
    onset_speed: float | None = _field(
        None, "1/tau", "3D: how fast the onset spreads from onset_position, in egg lengths per unit tau (the onset at "
        "axial fraction p is |p - onset_position| / onset_speed); null = the strain starts everywhere at tau = 0",
        gt=0)

    @field_validator("table")
    @classmethod
    def _table(cls, v: Any) -> Any:
        if v is None:
            return v
        if len(v) < 2:
            raise ValueError("give at least two (distance, factor) pairs")
        s = [p[0] for p in v]
        if s[0] < 0 or any(b <= a for a, b in zip(s, s[1:])):
            raise ValueError(f"the distances must increase from 0 or more, got {s}")
        if any(not math.isfinite(p[0]) or not math.isfinite(p[1]) or p[1] < 0 for p in v):
            raise ValueError("distances and factors must be finite, factors >= 0")
        return v

    @model_validator(mode="after")
    def _check(self) -> ActivationField:
        if self.unit == "cells" and self.cell_width is None:
            raise ValueError("cell_width: unit = cells needs the cells' apical width (um)")
        if self.profile == "table" and self.table is None:
            raise ValueError("table: profile = table needs the (distance, factor) pairs")
        if self.axial_to <= self.axial_from:
            raise ValueError(f"axial_to: must exceed axial_from = {self.axial_from:g}, got {self.axial_to:g}")
        return self

    @property
    def is_uniform(self) -> bool:
        """The strain everywhere in its region from tau = 0: today's model, with no field at all."""
        return (self.profile == "uniform" and self.axial_from == 0 and self.axial_to == 1
                and self.onset_speed is None)

    @property
    def axial(self) -> bool:
        """Whether the field varies along the body (an axial extent or an onset)."""
        return self.axial_from > 0 or self.axial_to < 1 or self.onset_speed is not None

    @property
    def z_symmetric(self) -> bool:
        """Whether the field is the same at z and -z (about the middle of the egg)."""
        extent = math.isclose(self.axial_from + self.axial_to, 1.0, abs_tol=1e-12)
        onset = self.onset_speed is None or math.isclose(self.onset_position, 0.5, abs_tol=1e-12)
        return extent and onset

    def to_um(self, value: float) -> float:
        """A distance of this field's unit in um."""
        return value * self.cell_width if self.unit == "cells" else value


class Activation(_Section):
    """Activation fields: where on the body and from when each active strain acts (uniform in its
    region from tau = 0 by default)."""

    constriction: ActivationField = Field(default_factory=ActivationField)
    elongation: ActivationField = Field(default_factory=ActivationField)
    shortening: ActivationField = Field(default_factory=ActivationField)

    STRAINS: ClassVar[tuple[str, ...]] = ("constriction", "elongation", "shortening")
    ITEM: ClassVar[str] = "strain"  # the reference's name for one subsection

    def fields(self) -> dict[str, ActivationField]:
        """The strains whose field is not uniform, by name."""
        return {name: f for name in self.STRAINS if not (f := getattr(self, name)).is_uniform}

    @property
    def z_skewed(self) -> list[str]:
        """The strains whose field (its axial extent or onset) is not symmetric about the middle of the egg."""
        return [name for name, f in self.fields().items() if not f.z_symmetric]

    def trunk_edges(self, geo: Geometry) -> list[tuple[ActivationField, float]]:
        """The edges of the fields' axial extents whose smooth span (axial_edge wide, centred on
        axial_from or axial_to) reaches into the trunk: (field, position in um from the posterior
        pole). What a mesh graded along the body refines; an edge inside a pole cap is not one."""
        if geo.dimension != 3:
            return []
        edges = []
        for f in self.fields().values():
            for end, partial in ((f.axial_from, f.axial_from > 0), (f.axial_to, f.axial_to < 1)):
                at = end * geo.length
                if partial and geo.cap_length < at + f.axial_edge / 2 and at - f.axial_edge / 2 < geo.length - geo.cap_length:
                    edges.append((f, at))
        return edges


class Yolk(_Section):
    """The constant-volume yolk enclosed by the basal surface."""

    enabled: bool = _field(True, "-", "constrain the volume enclosed by the basal surface")
    method: Literal["penalty", "lagrange"] = _field(
        "lagrange", "-", "penalty as in the paper, or lagrange: one global pressure unknown, exact volume")
    penalty: float = _field(1.0e3, "-", "penalty factor; p = penalty * E / V0 (dimensionless, so results do not depend on "
        "E)", gt=0)
    volume_fraction: float = _field(0.0, "-", "the paper's f: target volume (1 + f) V0", gt=-0.5, lt=0.5)
    max_volume_error: float = _field(
        1.0e-3, "-", "penalty only: largest relative yolk volume error |V - V_t| / V_t of a converged step; a step beyond it "
        "stops the run (the penalty's error is about |p_y| / (penalty E); lagrange is held to 1e-6)", gt=0, lt=1)


class Vitelline(_Section):
    """The rigid vitelline membrane (sliding contact of the apical surface) and furrow closure."""

    enabled: bool = _field(False, "-", "apical surface in sliding contact with the rigid vitelline membrane")
    surface: Literal["bspline", "faceted"] = _field(
        "bspline", "-", "membrane geometry: cubic B-spline meridian (smooth) or the polyline through the apical profile nodes")
    method: Literal["nullspace", "penalty"] = _field(
        "nullspace", "-", "contact enforcement: null-space (exact, held nodes slide on the surface) or one-sided penalty")
    penalty: float = _field(
        1.0e4, "-", "penalty factor: contact pressure = penalty * E * penetration / thickness, a stiffness per reference "
        "apical area (each node's spring is that times the area it carries), so mirrored bodies and meshes of any size "
        "share one pressure law; the penetration is about pressure * thickness / (penalty * E)", gt=0)
    unilateral_half_angle: float = _field(
        70.0, "deg", "apical nodes within this angle of the mesoderm's centre line (the ventral midline unless "
        "geometry.mesoderm_center; and in the caps) may detach; the rest is held "
            "(bilateral)",
        ge=0, le=180)
    unilateral_caps: bool = _field(True, "-", "the pole caps may detach from the membrane")
    closure: bool = _field(
        True, "-", "furrow closure: in half and quarter bodies the apical surface may touch but not cross the mirror plane")
    tolerance: float = _field(
        0.01, "um", "penetration that catches a free node, and the most a converged step may have (nullspace; 10 times "
        "this with the penalty) before the run stops", gt=0)
    max_sweeps: int = _field(12, "-", "most active-set sweeps (solve, release, catch) per load step", ge=1)


class SelfContact(_Section):
    """Contact of the epithelium with itself: the apical flanks of a full body's furrow, the basal
    surface at a crease (model/self_contact.py)."""

    surfaces: Literal["auto", "none", "apical", "basal", "both"] = _field(
        "auto", "-", "the surfaces that may touch themselves; auto: the apical surface of a full ring with "
        "vitelline.closure (its flanks meet where a half ring has its mirror plane) and the basal surface with "
        "mesh.layers > 1 (where it creases), in 2D; none in 3D, where a surface is named to have it")
    penalty: float = _field(
        1.0e4, "-", "penalty factor: contact pressure = penalty * E * penetration / thickness on the reference surface "
        "length each node carries, as vitelline.penalty", gt=0)
    depth: float | None = _field(
        None, "um", "deepest penetration that is still a contact (deeper, the node is behind another part of the "
        "body); default half an element layer, thickness / (2 mesh.layers), and at most 4 reference segments of the "
        "surface", gt=0)
    clearance: float = _field(
        0.01, "um", "distance at which the penalty starts to push, so that surfaces pressed together stop this much "
        "less the penalty's penetration (about 1e-3 um) apart and never cross; a full ring's flanks are closed once "
        "they are this close", gt=0)


class Load(_Section):
    """Pseudo-time stepping."""

    tau_end: float = _field(1.9, "tau", "final pseudo-time", gt=0)
    steps: int = _field(19, "-", "number of equal load steps to tau_end", ge=1)
    min_step: float = _field(1.0e-3, "tau", "smallest step a failing step may be cut to before the run stops", gt=0)
    max_cuts: int = _field(12, "-", "most successive step cuts before the run stops", ge=0)
    closure_tolerance: float = _field(
        0.01, "tau", "the furrow's closure point (closure_tau) is located by bisecting the step in which the flanks "
        "first meet, to within +- this; 0 = the tau of the first closed load step", ge=0)
    check_node_det_F: bool = _field(
        True, "-", "stop the run where det F <= 0 at an element node (min_det_F_nodes: the cell a viewer draws "
        "folded), the folding step bisected to load.closure_tolerance (so a closure before the fold inside that step "
        "is found); false checks det F at the quadrature points only (the one-layer shell folds at its apical "
        "corners from omega_ac of about 1.2, docs/stability.md)")
    stop_at_closure: bool = _field(
        False, "-", "end the run (completed) at the step where the flanks first meet, once closure_tau is located "
        "(a ray of the closure map needs nothing beyond it)")


def default_petsc_options() -> dict[str, Any]:
    """The PETSc options every scene starts from (the scene's are merged over them)."""
    return {
        "snes_type": "newtonls",
        "snes_linesearch_type": "basic",
        "snes_rtol": 1.0e-9,  # snes_atol: scaled to the problem (Solver.atol_displacement) unless set here
        "snes_stol": 0.0,
        "snes_max_it": 25,
        "snes_divergence_tolerance": 1.0e12,  # kinks (contact, penalties) may raise |R| transiently
        "ksp_type": "preonly",
        # K is a Hessian (every term has a potential: tests/solver/test_symmetry.py), so MUMPS's
        # LDL^T: about 0.7 of the LU factorisation's time (bench/README.md section 12)
        "pc_type": "cholesky",
        "pc_factor_mat_solver_type": "mumps",
        "mat_mumps_icntl_20": 0,
    }


class Solver(_Section):
    """Newton solver (PETSc SNES) and the linear solver of the displacement block."""

    petsc_options: dict[str, Any] = Field(
        default_factory=default_petsc_options, validate_default=True, json_schema_extra={"unit": "-"},
        description="PETSc options for SNES (snes_*) and for the displacement block's KSP/PC (ksp_*, pc_*, mat_*); "
                    "merged over the defaults")

    atol_displacement: float = _field(
        2.5e-11, "um", "SNES's absolute tolerance on |R| is the residual of this displacement of the stiffest dof at "
        "u = 0: atol = atol_displacement x max(max_i K_ii, the stiffest node's penalty spring with the penalty contact), "
        "K = dR/du the assembled stiffness (lambda and mu over E, the mesh's element shapes); "
        "solver.petsc_options.snes_atol, when set, is used as it is instead", gt=0, allow_inf_nan=False)

    @field_validator("petsc_options", mode="before")
    @classmethod
    def _merge(cls, v: Any) -> dict[str, Any]:
        opts = default_petsc_options()
        if v is not None:
            if not isinstance(v, dict):
                raise ValueError("must be a mapping of PETSc option names to values")
            v = {str(k).lstrip("-"): val for k, val in v.items()}
            for key, value in v.items():
                if isinstance(value, (list, dict)):
                    raise ValueError(f"solver.petsc_options.{key}: a PETSc option's value is a word, a number or "
                                     f"true/false, got {value!r}")
                if key.startswith("bordered_"):
                    raise ValueError(f"solver.petsc_options.{key}: the bordered_ solver is the exact elimination and takes no "
                        "options")
            opts.update(v)
        return opts


class Output(_Section):
    """Where and what to write."""

    dir: str = _field("results/run", "-", "output folder (solution.xdmf, observables.csv, run.json); a scene file's "
                      "default is results/<file name without .yaml>, never its base scene's")
    xdmf: bool = _field(True, "-", "write the XDMF time series")
    every: int = _field(1, "-", "write the XDMF fields every n-th converged step (the last step is always written)", ge=1)
    cross_section_z: float = _field(
        233.0, "um", "position of the observed cross-section, as reference distance from the posterior pole", ge=0)
    yolk_sections: list[float] = _field(
        [100.0, 140.0, 180.0, 220.0, 250.0], "um",
        "material sections (reference distance from the posterior pole) whose yolk area, position and furrow depth are "
        "recorded")

    def sections(self) -> list[tuple[str, float]]:
        """Every material section the scene observes (3D), with the key that asks for it."""
        return [("output.cross_section_z", self.cross_section_z)] + [("output.yolk_sections", s)
                                                                     for s in self.yolk_sections]


# preset name -> dimension -> the keys it sets, chosen from the measurements of docs/accuracy.md
# (bench/accuracy.py): the error of h/g against the converged one-layer reference at tau 1.9 is
# about 0.6 % (fast), 0.1 % (default) and 0.3 % or less (accurate) in 3D and 2D. Fewer load steps
# and the penalty membrane change no result there (to 1e-4) and halve the Newton iterations;
# the furrow varies fast round the body and slowly along it, so the circumferential size is the
# one that counts. accurate keeps the exact contact and the 19 steps the finest 2D mesh needs
# to settle the closure's active set.
PRESETS: dict[str, dict[int, dict[str, Any]]] = {
    # graded too (2026-12-18): 4 um over the furrow to 12 um dorsally, h/g +0.6 % with h and g within
    # 1.5 %, at 1.16 times the dofs of 8 um uniform (h/g +2.2 %) and its time; 2D 3 to 6 um, +0.4 %
    "fast": {3: {"mesh": {"size_circumferential": 4.0, "size_axial": 24.0, "size_dorsal": 12.0}, "load": {"steps": 5},
                 "vitelline": {"method": "penalty"}},
             2: {"mesh": {"size_circumferential": 3.0, "size_dorsal": 6.0}, "load": {"steps": 5},
                 "vitelline": {"method": "penalty"}}},
    # graded round the body (docs/accuracy.md, section 6): 2.25 um over the furrow growing to 8 um
    # dorsally gives h/g within 0.03 % (h, g within 0.5 %) at the dofs of a uniform 4 um mesh
    "default": {3: {"mesh": {"size_circumferential": 2.25, "size_axial": 16.0, "size_dorsal": 8.0},
                    "load": {"steps": 5}, "vitelline": {"method": "penalty"}},
                2: {"mesh": {"size_circumferential": 0.75, "size_dorsal": 3.0}, "load": {"steps": 5},
                    "vitelline": {"method": "penalty"}}},
    # uniform: a coarser dorsal mesh lowers h and g together (by 0.3-0.4 % at 1.5 um graded to 4-6 um,
    # docs/accuracy.md section 6), and h and g each are what this preset is for
    "accurate": {3: {"mesh": {"size_circumferential": 2.25, "size_axial": 12.0}},
                 2: {"mesh": {"size_circumferential": 0.375}}},
    # the paper's discretisation, for like-with-like comparisons: the schema's own keys (one Q1
    # layer of size 12, 19 load steps, the null-space membrane), +6.7 % in h/g in 3D
    "paper": {3: {}, 2: {}},
    # through the thickness too (2026-12-23, docs/accuracy.md section 4b): Q2 with 4 layers, graded
    # 1.5 to 6 um, within 0.25 % of the converged h, g and h/g of a scene with a basal cortex at 2.6
    # times the default's run time; one Q1 layer (every other preset) is 7-11 % off there. 2D only: the 3D
    # converged reference is not measured. Layers need geometry.border_width > 0, and without a
    # basal cortex (material.basal_tension) the layered basal surface creases and the run stops
    "converged": {2: {"mesh": {"degree": 2, "layers": 4, "size_circumferential": 1.5, "size_dorsal": 6.0},
                      "load": {"steps": 5}, "vitelline": {"method": "penalty"}}},
}
DEFAULT_PRESET = "default"  # a scene that names no preset gets it: h, g, h/g within about 0.5 % (docs/accuracy.md)
#: the preset keys that a scene's own ``mesh.size`` replaces: it sizes the mesh uniformly
SIZE_KEYS = ("size_circumferential", "size_axial", "size_dorsal")


class Scene(_Section):
    """A complete scene: every section with its defaults."""

    name: str = _field("scene", "-", "label of the scene, copied into run.json")
    preset: Literal["fast", "default", "accurate", "paper", "converged"] = _field(
        DEFAULT_PRESET, "-", "a named speed/accuracy choice of discretisation keys (see the presets below and "
        "docs/accuracy.md); keys the scene sets itself win, and a scene's own mesh.size replaces the preset's mesh "
        "sizes; paper = the paper's discretisation (the schema's own keys)")
    geometry: Geometry = Field(default_factory=Geometry)
    mesh: Mesh = Field(default_factory=Mesh)
    material: Material = Field(default_factory=Material)
    active: Active = Field(default_factory=Active)
    activation: Activation = Field(default_factory=Activation)
    yolk: Yolk = Field(default_factory=Yolk)
    vitelline: Vitelline = Field(default_factory=Vitelline)
    self_contact: SelfContact = Field(default_factory=SelfContact)
    load: Load = Field(default_factory=Load)
    solver: Solver = Field(default_factory=Solver)
    output: Output = Field(default_factory=Output)
    _body_reason: str | None = PrivateAttr(None)  # set when geometry.symmetry: auto is resolved

    @property
    def has_closure(self) -> bool:
        """Whether the furrow's flanks close against the mirror plane (``vitelline.closure`` in a
        half or quarter body; a full body has no mirror plane)."""
        return self.vitelline.closure and self.geometry.symmetry != "full"

    @property
    def estimated_cells(self) -> float:
        """About how many cells the mesher makes of the whole body (its own rounding and clamps aside)."""
        g, m = self.geometry, self.mesh
        around = math.pi * g.diameter / m.circumferential
        along = g.length / m.axial if g.dimension == 3 else 1.0
        return around * (along + self._edge_rows) * m.layers

    @property
    def _edge_rows(self) -> float:
        """About how many node rows a graded mesh adds along the body over the edges of axial extents
        (``meshing.axial_fine_zones``): a zone's rows at size_axial_edge and, either side, the rows
        of the sizes growing linearly back (by growth - 1 per um, over at most the trunk's length),
        less the rows a uniform trunk has there. An upper bound where zones overlap or leave the trunk."""
        g, m = self.geometry, self.mesh
        fine, far, rate = m.size_axial_edge, m.axial, m.growth - 1.0
        if g.dimension != 3 or not m.graded or fine >= far:
            return 0.0
        # the length over which the sizes grow back, at most the trunk's
        ramp = min((far - fine) / rate, g.length - 2 * g.cap_length)
        rows = 0.0
        for f, _ in self.activation.trunk_edges(g):
            zone = f.axial_edge + 2 * m.fine_margin
            growing = math.log1p(rate * ramp / fine) / rate  # int_0^ramp dd / (fine + rate d)
            rows += max(0.0, zone / fine + 2 * growing - (zone + 2 * ramp) / far)
        return rows

    @property
    def self_contact_surfaces(self) -> list[str]:
        """The surfaces in contact with themselves (``self_contact.surfaces``, auto resolved)."""
        asked = self.self_contact.surfaces
        if asked == "auto":
            if self.geometry.dimension != 2:  # 3D: asked for by name (its onset, docs/model.md section 9)
                return []
            return ((["apical"] if self.geometry.symmetry == "full" and self.vitelline.closure else [])
                    + (["basal"] if self.mesh.layers > 1 else []))
        return {"none": [], "both": ["apical", "basal"]}.get(asked, [asked])

    @property
    def has_contact(self) -> bool:
        """Whether apical nodes are held on an obstacle: the membrane, or the mirror plane of closure."""
        return self.vitelline.enabled or self.has_closure

    def unused_keys(self) -> list[str]:
        """Keys the scene sets itself (not its preset) to other than their defaults that nothing reads: the membrane's shape and
        unilateral zone without the membrane, the contact's keys without any contact (a half
        body's closure on the mirror plane reads method, penalty, tolerance and max_sweeps; the
        self-contact's check reads tolerance)."""
        vit = self.vitelline
        unused = set()
        if not vit.enabled:
            unused |= {"surface", "unilateral_half_angle", "unilateral_caps"}
        if not self.has_contact:
            unused |= {"method", "penalty", "max_sweeps"} | (set() if self.self_contact_surfaces else {"tolerance"})
        preset = flatten(PRESETS.get(self.preset, {}).get(self.geometry.dimension, {}))
        # a key at its default (a base scene's spelt-out default) changes nothing either way
        return [f"vitelline.{k}" for k, f in Vitelline.model_fields.items() if k in unused and k in vit.model_fields_set
                and f"vitelline.{k}" not in preset and getattr(vit, k) != f.default]

    @model_validator(mode="after")
    def _check(self) -> Scene:
        cells = self.estimated_cells
        if not cells <= MAX_CELLS:
            m = self.mesh
            key = ("mesh.size_axial_edge" if self._edge_rows > self.geometry.length / m.axial
                   else "mesh.size_circumferential" if m.size_circumferential is not None and m.circumferential <= m.axial
                   else "mesh.size_axial" if m.size_axial is not None and self.geometry.dimension == 3 else "mesh.size")
            g = self.geometry
            raise ValueError(f"{key}: the mesh would have about {cells:.2g} cells (at most {MAX_CELLS:.0e}) on a body "
                             f"{g.length:g} um long (geometry.length) and {g.diameter:g} um across (geometry.diameter): "
                             "a larger element size")
        if self.active.frame == "parent" and (self.mesh.layers != 1 or self.mesh.degree != 1):
            raise ValueError("active.frame: parent is the paper's element, one Q1 layer (mesh.layers 1, mesh.degree 1); "
                             f"got {self.mesh.layers} layer(s) of degree {self.mesh.degree}")
        if self.mesh.layers > 1 and self.geometry.border_width == 0:
            # the crease forms where the active strain jumps across a sharp region border
            borders = []
            if self.geometry.mesoderm_half_angle > 0:
                borders.append("mesoderm-ectoderm")
            if self.geometry.dimension == 3 and self.active.ectoderm and self.active.rates[1] > 0:
                borders.append("trunk-cap")
            if borders:
                raise ValueError(
                    f"mesh.layers: more than one layer with sharp borders creases the basal surface at the "
                    f"{' and '.join(borders)} border{'s' if len(borders) > 1 else ''}, where the active strain "
                    f"jumps; set geometry.border_width > 0 (see docs/model.md)")
        if self.geometry.dimension == 3:
            g = self.geometry
            for key, s in self.output.sections():
                if not g.cap_length < s < g.length - g.cap_length:
                    trunk_end = g.length - g.cap_length
                    raise ValueError(f"{key}: {s:g} um is not in the trunk ({g.cap_length:g} to {trunk_end:g} um)")
        if self.geometry.dimension == 2:
            for name, f in self.activation.fields().items():
                if f.axial:
                    raise ValueError(f"activation.{name}: a 2D ring has no axis; axial_from, axial_to and "
                                     "onset_speed are 3D keys")
        skewed = self.activation.z_skewed
        if self.geometry.dimension == 3 and self.geometry.symmetry == "quarter" and skewed:
            raise ValueError(f"geometry.symmetry: the quarter body mirrors the embryo about the middle of the egg "
                             f"(z = 0), but activation.{', activation.'.join(skewed)} is not symmetric about it (its "
                             "axial extent or onset); use half, or auto")
        if self.geometry.symmetry == "auto":
            symmetry, self._body_reason = self._smallest_body()
            self.geometry.symmetry = symmetry
        if self.load.min_step > self.load.tau_end / self.load.steps:
            raise ValueError("load.min_step: must not exceed the nominal step tau_end / steps")
        return self

    def _smallest_body(self) -> tuple[str, str]:
        """The body geometry.symmetry: auto picks, and why. A scene is mirror-symmetric in x = 0
        (the regions and the fields depend on |theta| only) unless its mesoderm is off the ventral
        midline (``geometry.mesoderm_center``, 2D: then the full ring); in
        3D the mid-transverse plane z = 0 is a mirror unless an activation field's axial extent or
        onset is off-centre (the outline, the caps and the membrane are symmetric about it)."""
        if self.geometry.dimension == 2:
            if self.geometry.mesoderm_center != 0:
                return "full", (f"auto: the full ring (geometry.mesoderm_center = {self.geometry.mesoderm_center:g} "
                                "deg: the scene is not mirror-symmetric about the ventral midline)")
            return "half", "auto: the half ring (every scene is mirror-symmetric about the ventral midline)"
        skewed = self.activation.z_skewed
        if skewed:
            return "half", (f"auto: the half body (activation.{', activation.'.join(skewed)}: the axial extent or the "
                            "onset is not symmetric about the middle of the egg, so z = 0 is no mirror plane)")
        return "quarter", ("auto: the quarter body (the scene is mirror-symmetric about the ventral midline and about "
                           "the middle of the egg, z = 0)")

    @property
    def body_reason(self) -> str:
        """Why the simulated body is the one it is (run.json's ``body``)."""
        return self._body_reason or f"given by the scene: geometry.symmetry = {self.geometry.symmetry}"

    def to_dict(self) -> dict[str, Any]:
        d = self.model_dump(mode="json")
        d["active"]["alpha"] = "inf" if math.isinf(self.active.alpha) else self.active.alpha
        return d


STUDY_FILE_KEYS = ("sweep", "scene", "set", "ranks")
"""Keys of a study file that no scene has: a scene file holding one is a study given to ``run``."""


def unknown_key(dotted: str) -> str:
    """The message of an unknown dotted key, with the schema's closest name ("did you mean") and,
    for a study's own keys, the command that takes them."""
    import difflib

    parts = dotted.split(".")
    if len(parts) == 1 and parts[0] in STUDY_FILE_KEYS:
        return (f"{dotted}: unknown key (a scene has no {dotted}: this looks like a study file; run it with "
                "'python -m vfurrow_fenicsx study FILE')")
    section = _schema_section(parts[:-1])
    names = list(section.model_fields) if section is not None else []
    close = difflib.get_close_matches(parts[-1], names, n=1, cutoff=0.6)
    hint = f"; did you mean {'.'.join([*parts[:-1], close[0]])}?" if close else ""
    return f"{dotted}: unknown key{hint}"


def _format_errors(err: ValidationError) -> str:
    """Every error of the validation, one line each, in the schema's order."""
    return "\n".join(dict.fromkeys(_format_error(e) for e in err.errors()))


def _format_error(e: dict[str, Any]) -> str:
    loc = ".".join(str(p) for p in e["loc"] if p not in ("__root__",))
    msg = e["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
        # model validators name the key themselves
        if ":" in msg.split(" ")[0] or not loc:
            # a section used in several places (an activation field) names its key without the path
            return msg if not loc or msg.startswith(loc.split(".")[0] + ".") else f"{loc}.{msg}"
    if e["type"] == "extra_forbidden":
        return unknown_key(loc)
    return f"{loc}: {msg} (got {e.get('input')!r})" if "input" in e and not isinstance(e["input"], dict) else f"{loc}: {msg}"


def with_preset(data: dict[str, Any]) -> dict[str, Any]:
    """The scene mapping with its ``preset``'s keys under it: a key the scene sets (itself, in a
    base scene or by --set) wins over the preset's, and a scene that sets ``mesh.size`` takes no
    mesh size from the preset (its mesh is uniform at that size unless it grades it itself).
    A scene without ``preset`` gets ``DEFAULT_PRESET``."""
    name = data.get("preset", DEFAULT_PRESET)
    if name is None:
        raise ConfigError(f"preset: null is not a preset; choose from {', '.join(PRESETS)} (paper: the paper's "
                          "discretisation, the schema's own keys)")
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"preset: unknown preset {name!r}; choose from {', '.join(PRESETS)}")
    geometry, dimension = data.get("geometry"), Geometry.model_fields["dimension"].default
    if isinstance(geometry, dict):
        dimension = geometry.get("dimension", dimension)
    # a wrong dimension (or geometry) is the schema's to report
    if dimension in (2, 3) and dimension not in PRESETS[name]:
        raise ConfigError(f"preset: {name} is measured for {' and '.join(f'{d}D' for d in PRESETS[name])} only, "
                          f"not for a {dimension}D scene (docs/accuracy.md)")
    keys = copy.deepcopy(PRESETS[name].get(dimension, {})) if dimension in (2, 3) else {}
    if isinstance(data.get("mesh"), dict) and "size" in data["mesh"] and "mesh" in keys:
        keys["mesh"] = {k: v for k, v in keys["mesh"].items() if k not in SIZE_KEYS}
    return {**merge(keys, data), "preset": name}


def parse_scene(data: dict[str, Any]) -> Scene:
    """Validate a nested mapping into a :class:`Scene` (its preset applied); raise :class:`ConfigError`."""
    if not isinstance(data, dict):
        raise ConfigError("the scene must be a mapping of sections")
    # an empty section (`load:` with nothing under it) keeps its defaults, as in a base's merge
    sections = {k for k, f in Scene.model_fields.items() if isinstance(f.annotation, type) and issubclass(f.annotation, _Section)}
    data = {k: v for k, v in data.items() if not (v is None and k in sections)}
    data = with_preset(data)
    try:
        return Scene.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_format_errors(err)) from None


def _schema_section(path: list[str]) -> type[BaseModel] | None:
    model: type[BaseModel] = Scene
    for part in path:
        field = model.model_fields.get(part)
        if field is None:
            return None
        ann = field.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            model = ann
        else:
            return None
    return model


def unit_of(dotted: str) -> str:
    """The schema's unit of a dotted scene key (``um``, ``Pa``, ``-``), from its field's metadata;
    '' for a key the schema does not know (or one inside a free mapping such as petsc_options)."""
    parts = dotted.split(".")
    section = _schema_section(parts[:-1])
    field = section.model_fields.get(parts[-1]) if section is not None else None
    return "" if field is None else str((field.json_schema_extra or {}).get("unit", ""))


def apply_override(data: dict[str, Any], assignment: str) -> None:
    """Apply one ``KEY=VALUE`` override in place; VALUE is parsed as YAML and typed by the schema."""
    if "=" not in assignment:
        raise ConfigError(f"--set {assignment!r}: expected KEY=VALUE, e.g. --set active.alpha=6")
    key, raw = assignment.split("=", 1)
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    set_key(data, key, value, raw)


def set_key(data: dict[str, Any], key: str, value: Any, raw: str | None = None) -> None:
    """Set one dotted KEY to an already parsed VALUE in place, typed by the schema as ``--set`` does.

    ``raw`` is the value as written, kept for string keys given digits (default ``str(value)``).
    """
    parts = key.strip().split(".")
    free_form = len(parts) == 3 and parts[:2] == ["solver", "petsc_options"]
    section = _schema_section(parts[:-1])
    if not free_form and (section is None or parts[-1] not in section.model_fields):
        raise ConfigError(unknown_key(key.strip()))
    numeric = free_form or (section is not None and _is_numeric(section.model_fields[parts[-1]].annotation))
    if numeric and isinstance(value, str):  # YAML 1.1 reads 1e-6 as a string
        try:
            value = float(value) if value.strip().lower() not in ("inf", "nan") else value
        except ValueError:
            pass
    elif not numeric and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (str(value) if raw is None else raw).strip()  # a string key given digits: keep them as written
    node = data
    for p in parts[:-1]:
        if node.get(p, "") is None:  # an empty section (`load:`) keeps its defaults, as in a base's merge
            node[p] = {}
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(f"{key.strip()}: {p} is not a section")
    node[parts[-1]] = value


def _is_numeric(annotation) -> bool:
    """Whether a schema field takes numbers (float, int, or an optional one)."""
    import typing

    args = typing.get_args(annotation) or (annotation,)
    if typing.get_origin(annotation) is Literal:
        return all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
    return any(a in (int, float) for a in args)


def merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """Deep merge of two scene mappings: a key of ``over`` replaces the base's value, except that
    mappings merge key by key (and an empty section leaves the base's as it is). Neither is changed."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        elif value is None and isinstance(out.get(key), dict):
            continue
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_yaml(p: Path, what: str = "a scene") -> dict[str, Any]:
    """The mapping of a YAML file; :class:`ConfigError` in one line for anything else (no file, a
    folder, unreadable, not UTF-8, not YAML, not a mapping)."""
    if p.is_dir():
        raise ConfigError(f"{p}: a folder, not {what} file")
    if not p.is_file():
        raise ConfigError(f"config file not found: {p}")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    except UnicodeDecodeError as err:
        raise ConfigError(f"{p}: not a text file in UTF-8 (byte {err.start}: {err.reason})") from None
    except OSError as err:
        raise ConfigError(f"{p}: cannot be read ({err.strerror or err})") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{p}: not valid YAML: {' '.join(str(err).split())}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{p}: {what} is a mapping of sections")
    return data


def resolve_base(data: dict[str, Any], relative_to: str | Path, source: str | Path,
                 _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """A scene mapping with its ``base:`` chain merged in (a base file is named relative to
    ``relative_to``, the folder of ``source``, the file or place the mapping came from).

    The base's ``name`` and ``output.dir`` are not inherited (a scene is named by its own file,
    and its results go to its own folder, :func:`read_scene_data`). A cycle, a missing
    base or a ``base`` that is not a file name raises :class:`ConfigError` naming the files.
    """
    data = dict(data)
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str) or not base.strip():
        raise ConfigError(f"{source}: base: must be the file name of a scene, got {base!r}")
    path = Path(relative_to) / base
    key = path.resolve()
    if key in _chain:
        names = " -> ".join(_shown(p) for p in (*_chain, key))
        raise ConfigError(f"{source}: base: scenes that name each other in a cycle: {names}")
    if path.is_dir():
        raise ConfigError(f"{source}: base: {base}: a folder, not a scene file: {path}")
    if not path.is_file():
        raise ConfigError(f"{source}: base: {base}: config file not found: {path}")
    parent = resolve_base(read_yaml(path), path.parent, path, (*_chain, key))
    parent.pop("name", None)
    if isinstance(parent.get("output"), dict):  # else bad input, which validation names
        parent["output"] = {k: v for k, v in parent["output"].items() if k != "dir"}
    return merge(parent, data)


def _shown(path: Path) -> str:
    """A resolved path as the user would write it: relative to the working folder when inside it."""
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def read_scene_data(path: str | Path) -> dict[str, Any]:
    """The mapping of a scene file with its ``base:`` scenes merged in, ``name`` defaulting to the
    file's stem and ``output.dir`` to ``results/<file's stem>`` (never a base scene's); not yet
    validated."""
    p = Path(path)
    data = resolve_base(read_yaml(p), p.parent, p, (p.resolve(),))
    data.setdefault("name", p.stem)
    output = data.setdefault("output", {})
    if isinstance(output, dict):  # else bad input, which validation names
        output.setdefault("dir", f"results/{p.stem}")
    return data


def load_scene(path: str | Path | None, overrides: list[str] | tuple[str, ...] = ()) -> Scene:
    """Read a YAML scene (or the defaults when ``path`` is None) and apply overrides."""
    return parse_overridden({} if path is None else read_scene_data(path), overrides)


def parse_overridden(data: dict[str, Any], overrides: list[str] | tuple[str, ...] = ()) -> Scene:
    """Apply the overrides to the mapping in place and validate it; one :class:`ConfigError` with
    every bad override and every error of the scene, one line each."""
    errors = []
    for assignment in overrides:
        try:
            apply_override(data, assignment)
        except ConfigError as err:
            errors.append(str(err))
    try:
        scene = parse_scene(data)
    except ConfigError as err:
        errors.append(str(err))
    if errors:
        raise ConfigError("\n".join(errors))
    return scene


def flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested scene mapping as dotted key -> value (``{"mesh": {"size": 6}}`` -> ``{"mesh.size": 6}``)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def schema_markdown() -> str:
    """The scene reference as Markdown, generated from the schema (docs/config.md)."""
    lines = ["# Scene reference", "",
             "Generated by `python -m vfurrow_fenicsx schema-doc` from `vfurrow_fenicsx/config.py`; do not edit by hand.", ""]
    lines += ["## `preset`", "",
              "`preset: NAME` sets these keys under the scene's own (a key the scene, a base scene or `--set` gives wins). "
              "What each costs and buys is measured in `docs/accuracy.md`.", "",
              "| preset | 3D keys | 2D keys |", "|---|---|---|"]
    for name, by_dimension in PRESETS.items():
        shown = [", ".join(f"`{k}={v}`" for k, v in flatten(by_dimension.get(d, {})).items()) or "none" for d in (3, 2)]
        lines.append(f"| `{name}` | {shown[0]} | {shown[1]} |")
    lines += ["", f"A scene without `preset` gets `{DEFAULT_PRESET}`; `paper` keeps the paper's discretisation "
              "(the schema's own keys below) for like-with-like comparisons. The presets were chosen on the "
              "reference scenes (tau to 1.9); `load.steps` is a count, so a scene that goes much further in tau may "
              "need more. A scene that sets `mesh.size` takes none of the preset's mesh sizes "
              f"({', '.join(f'`mesh.{k}`' for k in SIZE_KEYS)}): its mesh is uniform at that size unless it sets "
              "them itself.", ""]
    for name, field in Scene.model_fields.items():
        ann = field.annotation
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            continue
        lines += [f"## `{name}`", "", " ".join((ann.__doc__ or "").split()), ""]
        subsections = [k for k, f in ann.model_fields.items()
                       if isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel)]
        if subsections:  # a section of alike subsections (activation): their keys once, under <name>
            sub = ann.model_fields[subsections[0]].annotation
            lines += [f"`<{getattr(ann, 'ITEM', 'key')}>` is one of {', '.join(f'`{k}`' for k in subsections)}. "
                      f"{' '.join((sub.__doc__ or '').split())}", ""]
        lines += ["| key | default | unit | meaning |", "|---|---|---|---|"]
        lines += _schema_rows(ann, name)
        lines.append("")
    return "\n".join(lines) + "\n"


def _schema_rows(section: type[BaseModel], prefix: str) -> list[str]:
    """The reference table's rows of a section; the keys of its subsections (all of one kind) once,
    under ``prefix.<ITEM>`` (the section's name for one of them)."""
    rows, shown = [], False
    defaults = section().model_dump(mode="json")
    for key, f in section.model_fields.items():
        if isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel):
            if not shown:
                rows += _schema_rows(f.annotation, f"{prefix}.<{getattr(section, 'ITEM', 'key')}>")
                shown = True
            continue
        unit = (f.json_schema_extra or {}).get("unit", "-").replace("|", "\\|")
        default = defaults[key]
        if isinstance(default, dict):
            default = ", ".join(f"{k}={v}" for k, v in default.items())
        meaning = (f.description or "").replace("|", "\\|")
        rows.append(f"| `{prefix}.{key}` | `{default}` | {unit} | {meaning} |")
    return rows
