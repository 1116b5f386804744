"""The whole scene: :class:`Scene` (every section, the preset, the checks across sections, the
body geometry.symmetry: auto picks) and validating a mapping into one (:func:`parse_scene`,
every error one line naming its key, the "did you mean" of an unknown key)."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, Field, PrivateAttr, ValidationError, model_validator

from .mappings import flatten
from .presets import DEFAULT_PRESET, FULL_BODY_3D, SIZE_KEYS, preset_keys, with_preset
from .schema import (
    MAX_CELLS,
    Activation,
    Active,
    ConfigError,
    Forces,
    Geometry,
    Load,
    Material,
    Mesh,
    Output,
    SceneFields,
    Section,
    SelfContact,
    Solver,
    Vitelline,
    Yolk,
    field,
)


class Scene(Section):
    """A complete scene: every section with its defaults."""

    name: str = field("scene", "-", "label of the scene, copied into run.json")
    preset: Literal["fast", "default", "accurate", "paper", "converged"] = field(
        DEFAULT_PRESET, "-", "a named speed/accuracy choice of discretisation keys (see the presets below and "
        "docs/accuracy.md); keys the scene sets itself win, and a scene's own mesh.size replaces the preset's mesh "
        "sizes; paper = the paper's discretisation (the schema's own keys)")
    geometry: Geometry = Field(default_factory=Geometry)
    mesh: Mesh = Field(default_factory=Mesh)
    material: Material = Field(default_factory=Material)
    active: Active = Field(default_factory=Active)
    activation: Activation = Field(default_factory=Activation)
    forces: Forces = Field(default_factory=Forces)
    yolk: Yolk = Field(default_factory=Yolk)
    vitelline: Vitelline = Field(default_factory=Vitelline)
    self_contact: SelfContact = Field(default_factory=SelfContact)
    load: Load = Field(default_factory=Load)
    solver: Solver = Field(default_factory=Solver)
    output: Output = Field(default_factory=Output)
    _body_reason: str | None = PrivateAttr(None)  # set when geometry.symmetry: auto is resolved
    _full_body_keys: dict[str, Any] = PrivateAttr(default_factory=dict)  # set by parse_scene: FULL_BODY_3D's, held

    @property
    def has_closure(self) -> bool:
        """Whether the furrow's flanks close against the mirror plane (``vitelline.closure`` in a
        half or quarter body; a full body has no mirror plane)."""
        return self.vitelline.closure and self.geometry.symmetry != "full"

    @property
    def varying_fields(self) -> SceneFields:
        """Every field of the scene that varies over the body: the activation's and the acting forces'."""
        return SceneFields(activation=self.activation, forces=self.forces)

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
        for f, _ in self.varying_fields.trunk_edges(g):
            zone = f.axial_edge + 2 * m.fine_margin
            growing = math.log1p(rate * ramp / fine) / rate  # int_0^ramp dd / (fine + rate d)
            rows += max(0.0, zone / fine + 2 * growing - (zone + 2 * ramp) / far)
        return rows

    @property
    def self_contact_surfaces(self) -> list[str]:
        """The surfaces in contact with themselves (``self_contact.surfaces``, auto resolved)."""
        asked = self.self_contact.surfaces
        if asked == "auto":
            asked = self._auto_surfaces()
        return {"none": [], "both": ["apical", "basal"]}.get(asked, [asked])

    def _auto_surfaces(self) -> str:
        """What ``self_contact.surfaces: auto`` is for this body: the apical surface of a full body
        with closure, the basal one of a layered 2D ring (3D basal self-contact is asked for by
        name: measured in 2D only, docs/model.md 9)."""
        apical = self.geometry.symmetry == "full" and self.vitelline.closure
        basal = self.mesh.layers > 1 and self.geometry.dimension == 2
        return "both" if apical and basal else "apical" if apical else "basal" if basal else "none"

    @property
    def has_contact(self) -> bool:
        """Whether apical nodes are held on an obstacle: the membrane, or the mirror plane of closure."""
        return self.vitelline.enabled or self.has_closure

    def unused_keys(self) -> list[str]:
        """Keys the scene sets itself (not its preset) to other than their defaults that nothing
        reads (:meth:`unused_by_reason`, in one list)."""
        return [key for keys in self.unused_by_reason().values() for key in keys]

    def unused_by_reason(self) -> dict[str, list[str]]:
        """The keys of :meth:`unused_keys` by why nothing reads them: the membrane's shape and
        unilateral zone without the membrane, the contact's keys without any contact (a half
        body's closure on the mirror plane reads method, penalty, tolerance and max_sweeps;
        tolerance also sets the self-contact's penetration check and, in 3D, the depth of every
        surface crossing the checks count: ``runs.checks.self_penetration_bound``), the penalty's
        keys with the null-space method, and the self-contact's keys where no surface has it (a
        3D body that names none)."""
        vit = self.vitelline
        reasons: dict[str, set[str]] = {}
        if not self.has_contact:
            reasons["no contact (vitelline.enabled false and no closure on a mirror plane)"] = {
                "surface", "unilateral_half_angle", "unilateral_caps", "method", "penalty", "penalty_step_solves",
                "max_sweeps"} | (set() if self.self_contact_surfaces or self.geometry.dimension == 3 else {"tolerance"})
        else:
            if not vit.enabled:
                reasons["no membrane (vitelline.enabled: false)"] = {"surface", "unilateral_half_angle", "unilateral_caps"}
            if vit.method != "penalty":
                reasons["the null-space contact (vitelline.method: nullspace)"] = {"penalty", "penalty_step_solves"}
        out = {reason: self._set_keys("vitelline", vit, keys) for reason, keys in reasons.items()}
        if not self.self_contact_surfaces:
            out["no self-contact (self_contact.surfaces resolves to none)"] = self._set_keys(
                "self_contact", self.self_contact, set(SelfContact.model_fields) - {"surfaces"})
        return {reason: keys for reason, keys in out.items() if keys}

    def _set_keys(self, name: str, section: Section, keys: set[str]) -> list[str]:
        """Those of ``keys`` of ``section`` (``name``.key) that the scene sets itself, not its
        preset, to other than their defaults: a key at its default (a base scene's spelt-out
        default) changes nothing either way."""
        preset = flatten(preset_keys(self.preset, self.geometry.dimension, self.geometry.symmetry == "full"))
        return [f"{name}.{k}" for k, f in type(section).model_fields.items()
                if k in keys and k in section.model_fields_set and f"{name}.{k}" not in preset
                and getattr(section, k) != f.default]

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
            for key, f in self.varying_fields.fields().items():
                if f.axial:
                    raise ValueError(f"{key}: a 2D ring has no axis; axial_from, axial_to and "
                                     "onset_speed are 3D keys")
            if self.self_contact.shape == "smooth":  # the patches are triangles'
                raise ValueError("self_contact.shape: smooth is 3D only (a 2D ring's contact surface is its polyline)")
        if self.self_contact.edges and (self.geometry.dimension == 2 or self.self_contact.shape == "smooth"):
            raise ValueError("self_contact.edges: edges press on edges on a 3D faceted surface only (a 2D ring's "
                             "segments are its facets; the smooth patches have no edges of their own)")
        basal = self.forces.basal_tension
        least = self.material.basal_tension + min(basal.magnitude * basal.largest_factor, 0.0)
        if least < 0:
            raise ValueError(f"forces.basal_tension.magnitude: {basal.magnitude:g} Pa um relaxes the basal cortex "
                             f"below zero (material.basal_tension = {self.material.basal_tension:g} Pa um, the "
                             f"field's largest factor {basal.largest_factor:g}): a negative surface tension has no "
                             "least energy; relax it by at most the passive tension")
        skewed = self.varying_fields.z_skewed
        if self.geometry.dimension == 3 and self.geometry.symmetry == "quarter" and skewed:
            raise ValueError(f"geometry.symmetry: the quarter body mirrors the embryo about the middle of the egg "
                             f"(z = 0), but {', '.join(skewed)} is not symmetric about it (its "
                             "axial extent or onset); use half, or auto")
        if self.geometry.symmetry == "auto":
            symmetry, self._body_reason = self._smallest_body()
            self.geometry.symmetry = symmetry
        if self.self_contact.surfaces == "auto":  # resolved as the body is: run.json says what ran
            self.self_contact.surfaces = self._auto_surfaces()
        if self.load.min_step > self.load.tau_end / self.load.steps:
            raise ValueError("load.min_step: must not exceed the nominal step tau_end / steps")
        return self

    def _smallest_body(self) -> tuple[str, str]:
        """The body geometry.symmetry: auto picks, and why. A scene is mirror-symmetric in x = 0
        (the regions and the fields depend on |theta| only) unless its mesoderm is off the ventral
        midline (``geometry.mesoderm_center``: then the full ring or body); in
        3D the mid-transverse plane z = 0 is a mirror unless an activation or force field's axial
        extent or onset is off-centre (the outline, the caps and the membrane are symmetric about it)."""
        centre = self.geometry.mesoderm_center
        if centre != 0:
            # the body's only mirror left would be z = 0, which no body here is cut by alone
            body = "ring" if self.geometry.dimension == 2 else "body"
            return "full", (f"auto: the full {body} (geometry.mesoderm_center = {centre:g} deg: the scene is not "
                            "mirror-symmetric about the ventral midline)")
        if self.geometry.dimension == 2:
            return "half", "auto: the half ring (every scene is mirror-symmetric about the ventral midline)"
        skewed = self.varying_fields.z_skewed
        if skewed:
            return "half", (f"auto: the half body ({', '.join(skewed)}: the axial extent or the "
                            "onset is not symmetric about the middle of the egg, so z = 0 is no mirror plane)")
        return "quarter", ("auto: the quarter body (the scene is mirror-symmetric about the ventral midline and about "
                           "the middle of the egg, z = 0)")

    @property
    def body_reason(self) -> str:
        """Why the simulated body is the one it is (run.json's ``body``), and the preset's keys for a
        full 3D body that it took (``presets.FULL_BODY_3D``: those the scene did not set itself)."""
        reason = self._body_reason or f"given by the scene: geometry.symmetry = {self.geometry.symmetry}"
        if self._full_body_keys:
            held = ", ".join(f"{k}={v:g}" for k, v in self._full_body_keys.items())
            reason += (f"; on the {self.preset} preset's mesh for a full 3D body ({held}: its lips carry the "
                       "flanks' self-contact, docs/model.md section 9)")
        return reason

    def mesh_keys(self) -> list[str]:
        """``--set`` keys that give another scene this one's mesh sizes: a half body compared with a
        full body, which its preset may mesh otherwise (``presets.FULL_BODY_3D``)."""
        return [f"mesh.{k}={getattr(self.mesh, k)!r}" for k in ("size", *SIZE_KEYS) if getattr(self.mesh, k) is not None]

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
    section = schema_section(parts[:-1])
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


def parse_scene(data: dict[str, Any]) -> Scene:
    """Validate a nested mapping into a :class:`Scene` (its preset applied); raise :class:`ConfigError`."""
    if not isinstance(data, dict):
        raise ConfigError("the scene must be a mapping of sections")
    # an empty section (`load:` with nothing under it) keeps its defaults, as in a base's merge
    sections = {k for k, f in Scene.model_fields.items() if isinstance(f.annotation, type) and issubclass(f.annotation, Section)}
    data = {k: v for k, v in data.items() if not (v is None and k in sections)}
    try:
        scene = Scene.model_validate(with_preset(data))
    except ValidationError as err:
        scene, error = None, err
    # the body is the scene's to resolve (geometry.symmetry: auto), and a full 3D body has its own
    # mesh keys in some presets (presets.FULL_BODY_3D): the scene again with those under it, also
    # where the first pass failed (on the mesh the full body does not use)
    if scene is None or (scene.geometry.dimension == 3 and scene.geometry.symmetry == "full"
                         and scene.preset in FULL_BODY_3D):
        full_data = with_preset(data, full_body=True)
        try:
            full = Scene.model_validate(full_data)
        except ValidationError as err:
            raise ConfigError(_format_errors(err if scene is not None else error)) from None
        if full.geometry.dimension == 3 and full.geometry.symmetry == "full":
            plain = flatten(with_preset(data))
            full._full_body_keys = {k: v for k, v in flatten(full_data).items() if plain.get(k) != v}
            return full
    if scene is None:
        raise ConfigError(_format_errors(error)) from None
    return scene


def schema_section(path: list[str]) -> type[BaseModel] | None:
    """The section of the schema at a dotted path (``["mesh"]`` -> ``Mesh``; ``[]`` -> ``Scene``), None if none."""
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
    section = schema_section(parts[:-1])
    field = section.model_fields.get(parts[-1]) if section is not None else None
    return "" if field is None else str((field.json_schema_extra or {}).get("unit", ""))
