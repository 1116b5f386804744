"""Scene configuration: the YAML schema, its defaults, units and validation.

The one source of truth for every scene key: its type, unit, default and one-line meaning
(``docs/config.md`` is generated from it), the named presets (measured discretisation choices
that a scene's own keys override), loading a YAML file (with its ``base:`` scenes: a file may
name another, relative to itself, and override keys of it; nested sections merge), applying
dotted ``--set KEY=VALUE`` overrides typed by the schema, and turning every validation failure
into a :class:`ConfigError` that names the key.

One module a concept, each importing only those above it in this list:

- ``mappings``: nested scene mappings merged and flattened (the standard library only);
- ``schema``: the sections (``Geometry`` ... ``Output``), their units and checks, ``ConfigError``;
- ``presets``: ``PRESETS``, ``FULL_BODY_3D``, ``DEFAULT_PRESET``, ``SIZE_KEYS``, the keys a preset
  sets on a body and a scene's preset put under it;
- ``scene``: ``Scene`` and validating a mapping into one, every error naming its key;
- ``overrides``: ``--set KEY=VALUE``, typed by the schema;
- ``files``: YAML scene files with their ``base:`` scenes;
- ``docs``: the reference ``docs/config.md``, generated from the schema.

Every name is also importable from here, as it was from the single module ``config.py``.
"""

from .docs import schema_markdown
from .files import load_scene, read_scene_data, read_yaml, resolve_base
from .mappings import flatten, merge
from .overrides import apply_override, get_key, pair_key, parse_overridden, set_key
from .presets import DEFAULT_PRESET, FULL_BODY_3D, PRESETS, SIZE_KEYS, preset_keys, with_preset
from .scene import STUDY_FILE_KEYS, Scene, parse_scene, schema_section, unit_of, unknown_key
from .schema import (
    MAX_CELLS,
    MAX_MESH_SIZE,
    Activation,
    ActivationField,
    Active,
    ConfigError,
    FieldSet,
    ForceField,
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
    default_petsc_options,
    field,
)

__all__ = [
    "DEFAULT_PRESET", "FULL_BODY_3D", "MAX_CELLS", "MAX_MESH_SIZE", "PRESETS", "SIZE_KEYS", "STUDY_FILE_KEYS",
    "Active", "Activation", "ActivationField", "ConfigError", "FieldSet", "ForceField", "Forces", "Geometry", "Load",
    "Material", "Mesh",
    "Output", "Scene", "SceneFields", "Section", "SelfContact", "Solver", "Vitelline", "Yolk",
    "apply_override", "default_petsc_options", "field", "flatten", "get_key", "load_scene", "merge", "pair_key",
    "parse_overridden", "parse_scene", "preset_keys", "read_scene_data", "read_yaml", "resolve_base",
    "schema_markdown", "schema_section",
    "set_key", "unit_of", "unknown_key", "with_preset",
]
