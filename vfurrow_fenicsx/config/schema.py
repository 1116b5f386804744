"""The scene schema's sections: every key's type, unit, default and one-line meaning (the
pydantic models ``Geometry`` ... ``Output``, each with its own checks), the limits of a mesh's
size, the default PETSc options, and :class:`ConfigError`, what every failure to read a scene
becomes. ``docs/config.md`` is generated from these (:mod:`.docs`); the whole scene that holds
them is :class:`~.scene.Scene`. Imports nothing of the package."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator


class ConfigError(ValueError):
    """A scene that cannot be run; the message names the offending key, one line per error
    (a scene with several errors has them all)."""

    def within(self, where: str) -> ConfigError:
        """The same errors, each line prefixed with ``where: `` (e.g. the study case they belong to)."""
        return ConfigError("\n".join(f"{where}: {line}" for line in str(self).splitlines()))



def field(default: Any, unit: str, doc: str, **kw: Any) -> Any:
    """A schema key: its default, its unit (shown in docs/config.md) and its one-line meaning."""
    return Field(default, description=doc, json_schema_extra={"unit": unit}, **kw)


class Section(BaseModel):
    """A section of the schema (and the scene itself): unknown keys, NaN and inf are refused."""

    # NaN and inf are no value of any key (a YAML .nan or .inf is refused naming its key), but
    # active.alpha's inf, which says so itself
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


class Geometry(Section):
    """The embryo body of revolution (3D) or its cross-section ring (2D)."""

    dimension: Literal[2, 3] = field(3, "-", "3 for the embryo shell, 2 for the plane-strain cross-section ring")
    symmetry: Literal["auto", "full", "half", "quarter"] = field(
        "auto", "-", "body simulated: full, half (left-right mirror x=0) or quarter (also the mid-transverse plane z=0; 3D "
        "only); auto = the smallest body the scene's symmetries allow (the quarter body in 3D unless an activation or "
        "force field is not symmetric about the middle of the egg, then the half body; the half ring in 2D; the full ring "
        "or body when geometry.mesoderm_center is not 0), recorded in run.json")
    length: float = field(500.0, "um", "anterior-posterior length of the embryo (apical surface)", gt=0)
    diameter: float = field(180.0, "um", "diameter of the widest cross-section (apical surface)", gt=0)
    thickness: float = field(32.0, "um", "thickness of the epithelium (apical to basal)", gt=0)
    profile: Literal["superellipse", "ellipsoid"] = field(
        "superellipse", "-", "meridian outline: (r/R)^2 + |z/a|^n = 1 with n = profile_exponent (superellipse) or n = 2 "
            "(ellipsoid)")
    profile_exponent: float = field(
        4.0, "-", "exponent n of the superellipse outline; larger n gives blunter poles (n = 2 is the "
            "ellipsoid)", ge=2.0, le=12.0)
    mesoderm_half_angle: float = field(
        40.0, "deg", "angular half-width of the ventral mesoderm strip about the ventral midline; "
                     "0 = no mesoderm, the control: the whole trunk is ectoderm", ge=0, lt=180)
    mesoderm_center: float = field(
        0.0, "deg", "angle of the mesoderm's centre line from the ventral midline, towards +x: the regions, every "
        "activation profile, the graded mesh, the membrane's unilateral zone and the furrow's observables are centred "
        "there, so a scene off the midline is the centred one turned about the body's axis (it runs on the full ring "
        "or body)", gt=-180, le=180)
    cap_length: float = field(
        75.0, "um", "axial length of each passive pole cap (anterior, posterior), measured from the pole", gt=0)
    border_width: float = field(
        0.0, "um", "width of the smooth transition between regions; 0 gives sharp per-cell borders as in the paper", ge=0)

    @model_validator(mode="after")
    def _check(self) -> Geometry:
        radius = self.diameter / 2
        if self.thickness >= radius:
            raise ValueError(f"geometry.thickness: must be smaller than the radius {radius:g} um, got {self.thickness:g}")
        if self.dimension == 2 and self.symmetry == "quarter":
            raise ValueError("geometry.symmetry: quarter needs the AP axis; a 2D ring is full or half")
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


class Mesh(Section):
    """Discretisation of the body."""

    degree: Literal[1, 2] = field(1, "-", "polynomial degree of the displacement and of the geometry (Q1 or Q2 "
        "hexahedra/quadrilaterals)")
    layers: int = field(
        1, "-", "element layers through the thickness (1 as in the paper; more need geometry.border_width > 0 wherever a "
                "region border separates different active strains: a mesoderm, or in 3D the caps with ectodermal pushing)",
        ge=1, le=8)
    size: float = field(12.0, "um", "target in-surface element edge length (at most 1e4: a size beyond the body "
                         "meshes with the mesher's least counts anyway)", gt=0, le=MAX_MESH_SIZE)
    size_circumferential: float | None = field(
        None, "um", "edge length around the body (the ventral angle theta, where the furrow varies fast); null = mesh.size",
        gt=0, le=MAX_MESH_SIZE)
    size_axial: float | None = field(
        None, "um", "edge length along the meridian (anterior-posterior, and radially in the pole caps; 3D only); null = "
        "mesh.size", gt=0, le=MAX_MESH_SIZE)
    size_dorsal: float | None = field(
        None, "um", "grading round the body: the edge length far from the furrow (towards the dorsal midline), reached "
        "from mesh.size_circumferential by mesh.growth per element beyond the fine zone (the mesoderm, its border, "
        "the slopes of the activation profiles and mesh.fine_margin beyond them); null = no grading, "
        "mesh.size_circumferential all round", gt=0, le=MAX_MESH_SIZE)
    growth: float = field(1.25, "-", "grading: the ratio of neighbouring element sizes beyond the fine zone",
                           ge=1.01, le=3.0)
    fine_margin: float = field(
        40.0, "um", "grading: how far the fine zone reaches beyond the last variation of the active strain (the "
        "furrow's flanks, which the mesoderm pulls in)", ge=0, le=MAX_MESH_SIZE)
    size_axial_edge: float = field(
        8.0, "um", "grading along the body (3D, with mesh.size_dorsal set): the edge length over the edges of the "
        "activation fields' axial extents and mesh.fine_margin beyond them, growing by mesh.growth to mesh.size_axial",
        gt=0, le=MAX_MESH_SIZE)
    quadrature_degree: int | None = field(
        None, "-", "quadrature degree of the volume forms; null = 2 * degree (2-point Gauss through the thickness for "
            "Q1)", ge=1, le=10)
    cache_dir: str = field("meshes/cache", "-", "folder of generated meshes, reused for the same geometry and mesh parameters")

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


class Material(Section):
    """The epithelium's elasticity."""

    E: float = field(1000.0, "Pa", "Young's modulus", gt=0)
    nu: float = field(0.3, "-", "Poisson's ratio, in [0, 0.5)", ge=0, lt=0.5)
    model: Literal["neo_hookean", "gent"] = field(
        "neo_hookean", "-", "strain energy: the paper's compressible Neo-Hookean, or a Gent solid with its small-strain "
        "limit, which stiffens without bound as the Neo-Hookean's distortional measure I1 - 3 - 2 ln Je approaches "
        "material.jm")
    jm: float = field(1.0, "-", "Gent's limit of I1 - 3 - 2 ln Je (material.model: gent); large is the Neo-Hookean",
                       gt=0)
    basal_tension: float = field(
        0.0, "Pa um", "surface tension of the basal surface (its cortex): an energy basal_tension x current basal area "
        "(length per unit depth in 2D)", ge=0)
    volumetric: Literal["full", "reduced"] = field(
        "full", "-", "quadrature of the volumetric energy lambda/2 (ln Je)^2: full = the volume forms' rule "
        "(mesh.quadrature_degree), reduced = one point per direction fewer than the element needs (Q1: its centre, Q2: "
        "2-point Gauss): selective reduced integration, the mixed displacement-pressure element with a discontinuous "
        "pressure condensed out (Q1-P0, Q2-Q1disc), which does not lock as nu -> 0.5")


class Active(Section):
    """Imposed active cell shape changes and their pseudo-time schedule (alpha: 0 with rate_el: 0 and
    ectoderm: false switches them all off, for a scene driven by ``forces`` alone)."""

    alpha: float = field(4.0, "-", "ratio omega_ac / omega_el; 0 = no apical constriction, inf = no elongation", ge=0,
                          allow_inf_nan=True)
    rate_ac: float = field(0.6, "1/tau", "d omega_ac / d tau (ignored when alpha = 0)", ge=0)
    rate_el: float | None = field(
        None, "1/tau", "d omega_el / d tau; null = rate_ac / alpha (required when alpha = 0)", ge=0)
    rate_sum: float | None = field(
        None, "1/tau", "d (omega_ac + omega_el) / d tau, split by alpha: rate_ac = rate_sum alpha / (1 + alpha), "
        "rate_el = rate_sum / (1 + alpha), finite at alpha = 0 and inf (the paper's alpha = 4 is 0.75); null = "
        "rate_ac fixed", gt=0)
    rate_norm: float | None = field(
        None, "1/tau", "d |(omega_ac, omega_el)| / d tau, split by alpha: rate_ac = rate_norm alpha / sqrt(1 + alpha^2), "
        "rate_el = rate_norm / sqrt(1 + alpha^2); with 1, a run is a ray of the (omega_ac, omega_el) plane at the "
        "angle atan(alpha) from the omega_el axis and tau is the distance along it (the closure map); null = "
        "rate_ac fixed", gt=0)
    wedge: Literal["paper", "exponential"] = field(
        "paper", "-", "apical constriction profile w(xi): paper = 1 + omega_ac xi, exponential = exp(omega_ac xi) omega_ac / "
            "sinh(omega_ac)")
    ectoderm: bool = field(True, "-", "ectodermal pushing: apico-basal shortening of the ectoderm with omega_el")
    shortening: Literal["inverse", "paper"] = field(
        "inverse", "-", "the ectoderm's apico-basal shortening: inverse = 1/(1 + omega_el) through the thickness and "
        "1 + omega_el round the body (valid for every omega_el); paper = the paper's J_el(-omega_el), 1 - omega_el "
        "through the thickness and 1/(1 - omega_el) round the body (equal to first order; its limit is omega_el = 1)")
    frame: Literal["continuum", "parent"] = field(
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


class ActivationField(Section):
    """Where and when one active strain acts: its factor over the reference body (a profile of the
    distance from the ventral midline times an axial extent) and its onset in pseudo-time. The strain
    there is factor * rate * (tau - onset), 0 before the onset; the factor is 1 on the ventral
    midline for every profile but ``table``. The region weights still bound it: constriction and
    elongation act in the mesoderm, shortening in the ectoderm."""

    profile: Literal["uniform", "sigmoid", "gaussian", "table"] = field(
        "uniform", "-", "round the body, as a function of the distance s from the ventral midline (reference apical "
        "arclength): uniform = 1; sigmoid = (1 + exp(-k s_h)) / (1 + exp(k (s - s_h))) with s_h = half_width and "
        "k = steepness; gaussian = exp(-s^2 / (2 width^2)); table = the monotone cubic (PCHIP) through the "
        "(distance, factor) pairs of table, constant beyond its ends")
    unit: Literal["um", "cells"] = field(
        "um", "-", "unit of half_width, width and the table's distances (steepness is per unit): um, or cells of "
        "cell_width")
    cell_width: float | None = field(None, "um", "apical width of one cell; required with unit = cells", gt=0)
    half_width: float = field(50.0, "um | cells", "sigmoid: the distance from the ventral midline where the factor is "
                               "about 1/2", gt=0)
    steepness: float = field(0.1, "1/um | 1/cell", "sigmoid: the slope k of the profile at its half width", gt=0)
    width: float = field(30.0, "um | cells", "gaussian: the standard deviation of the profile", gt=0)
    table: list[tuple[float, float]] | None = field(
        None, "um | cells, -", "table: (distance from the ventral midline, factor) pairs, distances increasing from 0, "
        "factors >= 0")
    axial_from: float = field(
        0.0, "-", "3D: where the strain (or force) starts along the body, as a fraction of the egg length from the "
        "posterior pole (0 = the whole trunk, as without a field)", ge=0, le=1)
    axial_to: float = field(1.0, "-", "3D: where the strain (or force) ends along the body (fraction of the egg length "
                             "from the posterior pole)", ge=0, le=1)
    axial_edge: float = field(20.0, "um", "3D: width of the smooth (C1) edge of the axial extent", gt=0)
    onset_position: float = field(
        0.5, "-", "3D: where the strain (or force) starts first, as a fraction of the egg length from the posterior "
        "pole", ge=0, le=1)
    onset_speed: float | None = field(
        None, "1/tau", "3D: how fast the onset spreads from onset_position, in egg lengths per unit tau (the onset at "
        "axial fraction p is |p - onset_position| / onset_speed); null = it starts everywhere at tau = 0",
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

    @property
    def largest_factor(self) -> float:
        """The most the profile's factor reaches: 1 on the midline, or the table's largest factor."""
        return max(p[1] for p in self.table) if self.profile == "table" else 1.0


class FieldSet(Section):
    """A section of alike fields (``ITEM`` names one), one per name of ``NAMES``."""

    NAMES: ClassVar[tuple[str, ...]] = ()
    ITEM: ClassVar[str] = "field"

    def fields(self) -> dict[str, ActivationField]:
        """The fields that vary over the body or in their onset, by name (a uniform one is no field)."""
        return {name: f for name in self.NAMES if not (f := getattr(self, name)).is_uniform}

    @property
    def z_skewed(self) -> list[str]:
        """The fields whose axial extent or onset is not symmetric about the middle of the egg."""
        return [name for name, f in self.fields().items() if not f.z_symmetric]

    def trunk_edges(self, geo: Geometry) -> list[tuple[ActivationField, float]]:
        """The edges of the fields' axial extents whose smooth span reaches into the trunk (:func:`trunk_edges`)."""
        return trunk_edges(self.fields().values(), geo)


def trunk_edges(fields: Iterable[ActivationField], geo: Geometry) -> list[tuple[ActivationField, float]]:
    """The edges of the fields' axial extents whose smooth span (axial_edge wide, centred on
    axial_from or axial_to) reaches into the trunk: (field, position in um from the posterior
    pole). What a mesh graded along the body refines; an edge inside a pole cap is not one."""
    if geo.dimension != 3:
        return []
    edges = []
    for f in fields:
        for end, partial in ((f.axial_from, f.axial_from > 0), (f.axial_to, f.axial_to < 1)):
            at = end * geo.length
            if partial and geo.cap_length < at + f.axial_edge / 2 and at - f.axial_edge / 2 < geo.length - geo.cap_length:
                edges.append((f, at))
    return edges


class Activation(FieldSet):
    """Activation fields: where on the body and from when each active strain acts (uniform in its
    region from tau = 0 by default)."""

    constriction: ActivationField = Field(default_factory=ActivationField)
    elongation: ActivationField = Field(default_factory=ActivationField)
    shortening: ActivationField = Field(default_factory=ActivationField)

    NAMES: ClassVar[tuple[str, ...]] = ("constriction", "elongation", "shortening")
    ITEM: ClassVar[str] = "strain"  # the reference's name for one subsection


class ForceField(ActivationField):
    """One active force: its magnitude, where it acts (a region, and within it the factor of an
    activation field: a profile of the distance from the ventral midline times an axial extent) and
    how it grows (from its onset, linearly to its magnitude, then held). The force there is
    magnitude * region weight * factor * min(rate * (tau - onset), 1), 0 before the onset, and
    enters the energy divided by E, as every energy does (docs/model.md section 12)."""

    magnitude: float = field(
        0.0, "Pa um | Pa", "the force where its factor and ramp are 1 (0 = off): a surface tension in Pa um for "
        "apical_tension and basal_tension (the basal one a signed change of material.basal_tension, the passive "
        "cortex: negative is basal relaxation), a stress in Pa for lateral_stress; apical_tension and lateral_stress "
        "contract (>= 0)")
    rate: float = field(
        1.0, "1/tau", "the ramp's slope: the force grows as min(rate (tau - onset), 1), its full magnitude from "
        "tau = onset + 1/rate on", gt=0)
    region: Literal["mesoderm", "ectoderm", "trunk", "all"] = field(
        "mesoderm", "-", "the region weight it acts within: the mesoderm's, the ectoderm's, the trunk's (both) or 1 "
        "(the caps too)")


class Forces(FieldSet):
    """Active forces, contractile tensions and stresses that drive the model beside (or instead of)
    the active strains, each an energy (docs/model.md section 12): apical_tension on the apical
    surface (energy tension x current apical area), basal_tension on the basal surface (added to
    material.basal_tension), lateral_stress along the shell's reference normal e_n (energy stress x
    the current length |F e_n| of the apico-basal fibre, per reference volume). Off by default."""

    apical_tension: ForceField = Field(default_factory=ForceField)
    basal_tension: ForceField = Field(default_factory=ForceField)
    lateral_stress: ForceField = Field(default_factory=ForceField)

    NAMES: ClassVar[tuple[str, ...]] = ("apical_tension", "basal_tension", "lateral_stress")
    ITEM: ClassVar[str] = "force"
    CONTRACTILE: ClassVar[tuple[str, ...]] = ("apical_tension", "lateral_stress")

    def acting(self) -> dict[str, ForceField]:
        """The forces with a magnitude, by name."""
        return {name: f for name in self.NAMES if (f := getattr(self, name)).magnitude != 0}

    def fields(self) -> dict[str, ActivationField]:
        """The acting forces whose field varies over the body or in its onset, by name."""
        return {name: f for name, f in self.acting().items() if not f.is_uniform}

    @model_validator(mode="after")
    def _check(self) -> Forces:
        for name in self.CONTRACTILE:
            if getattr(self, name).magnitude < 0:
                raise ValueError(f"forces.{name}.magnitude: a contractile force is >= 0, got "
                                 f"{getattr(self, name).magnitude:g} (a negative one would lengthen without bound "
                                 "what it acts on)")
        return self


class SceneFields:
    """Every field of a scene that varies over the body (the activation's and the forces'), by its
    dotted key: what a graded mesh refines for and what decides the body's symmetry."""

    def __init__(self, **sets: FieldSet):
        self._fields = {f"{section}.{name}": f for section, s in sets.items() for name, f in s.fields().items()}

    def fields(self) -> dict[str, ActivationField]:
        return dict(self._fields)

    @property
    def z_skewed(self) -> list[str]:
        """The dotted keys of the fields not symmetric about the middle of the egg."""
        return [key for key, f in self._fields.items() if not f.z_symmetric]

    def trunk_edges(self, geo: Geometry) -> list[tuple[ActivationField, float]]:
        return trunk_edges(self._fields.values(), geo)


class Yolk(Section):
    """The constant-volume yolk enclosed by the basal surface."""

    enabled: bool = field(True, "-", "constrain the volume enclosed by the basal surface")
    method: Literal["penalty", "lagrange"] = field(
        "lagrange", "-", "penalty as in the paper, or lagrange: one global pressure unknown, exact volume")
    penalty: float = field(1.0e3, "-", "penalty factor; p = penalty * E / V0 (dimensionless, so results do not depend on "
        "E)", gt=0)
    volume_fraction: float = field(0.0, "-", "the paper's f: target volume (1 + f) V0", gt=-0.5, lt=0.5)
    max_volume_error: float = field(
        1.0e-3, "-", "penalty only: largest relative yolk volume error |V - V_t| / V_t of a converged step; a step beyond it "
        "stops the run (the penalty's error is about |p_y| / (penalty E); lagrange is held to 1e-6)", gt=0, lt=1)


class Vitelline(Section):
    """The rigid vitelline membrane (sliding contact of the apical surface) and furrow closure."""

    enabled: bool = field(False, "-", "apical surface in sliding contact with the rigid vitelline membrane")
    surface: Literal["bspline", "faceted"] = field(
        "bspline", "-", "membrane geometry: cubic B-spline meridian (smooth) or the polyline through the apical profile nodes")
    method: Literal["nullspace", "penalty"] = field(
        "nullspace", "-", "contact enforcement: null-space (exact, held nodes slide on the surface) or one-sided penalty")
    penalty: float = field(
        1.0e4, "-", "penalty factor: contact pressure = penalty * E * penetration / thickness, a stiffness per reference "
        "apical area (each node's spring is that times the area it carries), so mirrored bodies and meshes of any size "
        "share one pressure law; the penetration is about pressure * thickness / (penalty * E)", gt=0)
    penalty_step_solves: int = field(
        64, "-", "penalty only: the most back-solves of Newton's factorisation a Newton iteration spends finding which "
        "springs its step leaves on (one per spring that changes; the set of the linearised step, so the contact zone's "
        "edge does not move one node an iteration); 0 = the set follows Newton's iterates (docs/model.md section 8)",
        ge=0)
    unilateral_half_angle: float = field(
        70.0, "deg", "apical nodes within this angle of the mesoderm's centre line (the ventral midline unless "
        "geometry.mesoderm_center; and in the caps) may detach; the rest is held "
            "(bilateral)",
        ge=0, le=180)
    unilateral_caps: bool = field(True, "-", "the pole caps may detach from the membrane")
    closure: bool = field(
        True, "-", "furrow closure: in half and quarter bodies the apical surface may touch but not cross the mirror plane")
    tolerance: float = field(
        0.01, "um", "penetration that catches a free node, and the most a converged step may have (nullspace; 10 times "
        "this with the penalty) before the run stops; 10 times this is also how far a surface may pass into itself "
        "(self_penetration; in 3D the depth from which an edge through a triangle counts in apical_crossings and "
        "basal_crossings, with or without contact)", gt=0)
    max_sweeps: int = field(12, "-", "most active-set sweeps (solve, release, catch) per load step", ge=1)


class SelfContact(Section):
    """Contact of the epithelium with itself: the apical flanks of a full body's furrow, the basal
    surface at a crease (model/self_contact.py)."""

    surfaces: Literal["auto", "none", "apical", "basal", "both"] = field(
        "auto", "-", "the surfaces that may touch themselves; auto: the apical surface of a full ring or body with "
        "vitelline.closure (its flanks meet where a half body has its mirror plane) and, in 2D, the basal surface "
        "with mesh.layers > 1 (where it creases; in 3D it is named to have it); resolved in the scene (run.json)")
    penalty: float = field(
        1.0e4, "-", "penalty factor: contact pressure = penalty * E * penetration / thickness on the reference surface "
        "length each node carries, as vitelline.penalty", gt=0)
    depth: float | None = field(
        None, "um", "deepest penetration that is still a contact (deeper, the node is behind another part of the "
        "body); default half an element layer, thickness / (2 mesh.layers), and at most 4 reference segments of the "
        "surface", gt=0)
    clearance: float = field(
        0.01, "um", "gap from which the penalty pushes as the full spring (its onset starts it, softly, at 1.5 times "
        "this), so that surfaces pressed together stop this much less the penalty's penetration (about 1e-3 um) apart "
        "and never cross; a full body's section is closed once its flanks are within 1.5 times this of each other", gt=0)
    shape: Literal["faceted", "smooth"] = field(
        "faceted", "-", "the contact surface a node presses on: faceted = the surface's triangles (2D: segments) "
        "themselves; smooth (3D only) = a curved patch over each triangle through its corners' nodal normals (the "
        "area-weighted mean of their facets' normals), tangent-continuous at the nodes (docs/model.md section 9)")
    edges: bool = field(
        False, "-", "3D, faceted: two edges of the surface that cross each other's path also press on each other "
        "(a penalty on their distance where their closest points are inside both, faded out towards their ends, where "
        "the nodes' own pairs hold): two convex lips meeting ridge across ridge have every node outside the other and "
        "pass through each other edge first without it; experimental: the size-10 symmetric full body fails with it at "
        "tau 1.41 (at snes_max_it 100: 1.52), where without it it runs to 1.9 (docs/model.md section 9)")


class Load(Section):
    """Pseudo-time stepping."""

    tau_end: float = field(1.9, "tau", "final pseudo-time", gt=0)
    steps: int = field(19, "-", "number of equal load steps to tau_end", ge=1)
    stops: list[float] = field(
        [], "tau", "taus a load step ends at besides the steps' grid (never stepped over, as the grid is not): "
        "a converged step, a row, at each; what a fit's targets ask for (docs/guide/fitting.md)")
    min_step: float = field(1.0e-3, "tau", "smallest step a failing step may be cut to before the run stops", gt=0)
    max_cuts: int = field(12, "-", "most successive step cuts before the run stops", ge=0)
    closure_tolerance: float = field(
        0.01, "tau", "the furrow's closure point (closure_tau) is located by bisecting the step in which the flanks "
        "first meet, to within +- this; 0 = the tau of the first closed load step", ge=0)
    check_node_det_F: bool = field(
        True, "-", "stop the run where det F <= 0 at an element node (min_det_F_nodes: the cell a viewer draws "
        "folded), the folding step bisected to load.closure_tolerance (so a closure before the fold inside that step "
        "is found); false checks det F at the quadrature points only (the one-layer shell folds at its apical "
        "corners from omega_ac of about 1.2, docs/stability.md)")
    stop_at_closure: bool = field(
        False, "-", "end the run (completed) at the step where the flanks first meet, once closure_tau is located "
        "(a ray of the closure map needs nothing beyond it)")
    predictor: Literal["none", "secant", "tangent"] = field(
        "none", "-", "the first Newton iterate of a load step: none = the last converged state; secant = extrapolated "
        "from the last two converged states (the displacement and the multipliers, in proportion to the steps; the "
        "contact's active set as it is); tangent = the last converged state moved along the path's tangent, "
        "u - K^-1 R(u, tau_new), one back-solve with the factorisation Newton made last (no new one)")

    branch: Literal["found", "stable"] = field(
        "found", "-", "which equilibrium a step keeps: found = the one Newton converges to, stable or a saddle "
        "(observables.csv's negative_directions says which); stable = where a step reaches a saddle from a stable "
        "state (a full body's symmetric furrow past its symmetry-breaking bifurcation, docs/model.md section 9), the "
        "state Newton reaches from it pushed along its unstable mode by each of load.branch_pushes in turn, one way "
        "then the other, the first with fewer negative directions; needs a linear solver that counts them "
        "(MUMPS's Cholesky)")
    branch_pushes: list[float] = field(
        [1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0], "um",
        "load.branch: stable: the pushes along the unstable mode (its largest nodal move), tried in turn (the 3D "
        "full body's tilted furrow is reached by 1-3 um at tau 0.9, by 5-20 um at 1.0, by 30 um on mesh.size 20 at "
        "1.1: bench/README.md 13a, fifth addendum)")

    @field_validator("branch_pushes")
    @classmethod
    def _positive_pushes(cls, v: list[float]) -> list[float]:
        bad = [p for p in v if not (math.isfinite(p) and p > 0)]
        if bad or not v:
            raise ValueError(f"a push is a length > 0 (um), got {bad[0] if bad else 'none'}")
        return v

    @field_validator("stops")
    @classmethod
    def _positive_stops(cls, v: list[float]) -> list[float]:
        bad = [s for s in v if not (math.isfinite(s) and s > 0)]
        if bad:
            raise ValueError(f"a stop is a tau > 0, got {bad[0]!r}")
        return sorted(set(v))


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
        # the root node factorised on one rank (not ScaLAPACK's grid), so that the factorisation counts
        # every negative pivot on any number of ranks (the step's negative_directions, its stability):
        # 1.01 and 1.04 of the time on 2 ranks (the 3D reference; the converged preset), bench/README.md 13a
        "mat_mumps_icntl_13": 1,
    }


class Solver(Section):
    """Newton solver (PETSc SNES) and the linear solver of the displacement block."""

    petsc_options: dict[str, Any] = Field(
        default_factory=default_petsc_options, validate_default=True, json_schema_extra={"unit": "-"},
        description="PETSc options for SNES (snes_*), for the displacement block's KSP/PC (ksp_*, pc_*, mat_*) and "
                    "for SLEPc's eigensolver of a saddle's unstable mode (branch_eps_*, load.branch: stable); merged over "
                    "the defaults")

    atol_displacement: float = field(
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


class Output(Section):
    """Where and what to write."""

    dir: str = field("results/run", "-", "output folder (solution.xdmf, observables.csv, run.json); a scene file's "
                      "default is results/<file name without .yaml>, never its base scene's")
    xdmf: bool = field(True, "-", "write the XDMF time series")
    every: int = field(1, "-", "write the XDMF fields every n-th converged step (the last step is always written)", ge=1)
    cross_section_z: float = field(
        233.0, "um", "position of the observed cross-section, as reference distance from the posterior pole", ge=0)
    yolk_sections: list[float] = field(
        [100.0, 140.0, 180.0, 220.0, 250.0], "um",
        "material sections (reference distance from the posterior pole) whose yolk area, position and furrow depth are "
        "recorded")

    def sections(self) -> list[tuple[str, float]]:
        """Every material section the scene observes (3D), with the key that asks for it."""
        return [("output.cross_section_z", self.cross_section_z)] + [("output.yolk_sections", s)
                                                                     for s in self.yolk_sections]
