"""The named presets: measured discretisation choices (``PRESETS``, ``DEFAULT_PRESET``), the keys
a full 3D body takes instead (``FULL_BODY_3D``), the mesh sizes a scene's own ``mesh.size``
replaces (``SIZE_KEYS``), the keys a preset sets on a body (:func:`preset_keys`), and putting a
scene's preset under its own keys (:func:`with_preset`)."""

from __future__ import annotations

import copy
from typing import Any

from .mappings import merge
from .schema import ConfigError, Geometry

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
    # through the thickness too (docs/accuracy.md section 4b): Q2 with 4 layers. 2D (2026-12-23):
    # graded 1.5 to 6 um, within 0.25 % of the converged h, g and h/g of a scene with a basal cortex
    # at 2.6 times the default's run time; one Q1 layer (every other preset) is 7-11 % off there.
    # 3D (2026-12-24, bench/continuum_3d.py): graded 4.5 to 16 um, 16 along the body, within 0.21 %
    # of the 3D reference (the same element at the default's 2.25 to 8 um) at 0.46 of its dofs;
    # against the continuum (Q2 at x2 with 2, 4, 8 layers, to tau 1.9) +0.54 % in h, +0.10 % in g
    # and +0.44 % in h/g (docs/accuracy.md section 4c, 2026-12-24 afternoon).
    # Layers need geometry.border_width > 0, and without a basal cortex (material.basal_tension)
    # the layered basal surface creases and the run stops
    "converged": {3: {"mesh": {"degree": 2, "layers": 4, "size_circumferential": 4.5, "size_axial": 16.0,
                               "size_dorsal": 16.0}, "load": {"steps": 5}, "vitelline": {"method": "penalty"}},
                  2: {"mesh": {"degree": 2, "layers": 4, "size_circumferential": 1.5, "size_dorsal": 6.0},
                      "load": {"steps": 5}, "vitelline": {"method": "penalty"}}},
}
# preset name -> the keys its full 3D body (geometry.symmetry resolved to full) takes over its 3D
# ones. There the flanks close on each other by apical self-contact (model/self_contact.py), and
# lips whose facets are long and thin (2.25 um round the body by 16 um along it, the default's)
# rest vertex on vertex, their solves diverge on an indefinite matrix and the alpha 1 furrow stops
# at tau 1.46 after closing (docs/model.md section 9). With 3 um over the furrow it closes at its
# half body's tau and runs to 1.894 (centred and turned 20 deg alike), h and g at 1.52 its half
# body's to 0.002 % and 0.08 %; its quarter body's h/g is 0.6 % above the converged one-layer
# reference (docs/accuracy.md section 1; the default's 0.03 %; the graded meshes: section 6).
# 3.5 um reaches 1.9 centred but 1.733 turned. The fast preset's 4 um lips under 24 um facets
# stop at 1.518, under 16 um ones at 1.804 (its quarter body's h/g +0.77 % against +0.59 % at
# 24 um, 1.33 times its dofs; 2026-12-25).
FULL_BODY_3D: dict[str, dict[str, Any]] = {
    "fast": {"mesh": {"size_axial": 16.0}},
    "default": {"mesh": {"size_circumferential": 3.0}},
}
DEFAULT_PRESET = "default"  # a scene that names no preset gets it: h, g, h/g within about 0.5 % (docs/accuracy.md)
#: the preset keys that a scene's own ``mesh.size`` replaces: it sizes the mesh uniformly
SIZE_KEYS = ("size_circumferential", "size_axial", "size_dorsal")


def preset_keys(name: str, dimension: int, full_body: bool = False) -> dict[str, Any]:
    """The keys (nested) preset ``name`` sets on a body of ``dimension``; a full 3D body's are
    its ``FULL_BODY_3D`` keys over its 3D ones."""
    keys = copy.deepcopy(PRESETS[name].get(dimension, {}))
    if full_body and dimension == 3:
        keys = merge(keys, FULL_BODY_3D.get(name, {}))
    return keys


def with_preset(data: dict[str, Any], full_body: bool = False) -> dict[str, Any]:
    """The scene mapping with its ``preset``'s keys under it (:func:`preset_keys`; ``full_body``:
    the scene's body resolves to the full one): a key the scene sets (itself, in a base scene or
    by --set) wins over the preset's, and a scene that sets ``mesh.size`` takes no mesh size from
    the preset (its mesh is uniform at that size unless it grades it itself). A scene without
    ``preset`` gets ``DEFAULT_PRESET``."""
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
    keys = preset_keys(name, dimension, full_body) if dimension in (2, 3) else {}
    if isinstance(data.get("mesh"), dict) and "size" in data["mesh"] and "mesh" in keys:
        keys["mesh"] = {k: v for k, v in keys["mesh"].items() if k not in SIZE_KEYS}
    return {**merge(keys, data), "preset": name}
