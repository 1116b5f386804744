"""The ``--set KEY=VALUE`` overrides: one dotted key set in a scene mapping, its value typed by the
schema (:func:`apply_override`, :func:`set_key`), and a mapping validated with its overrides, every
bad one and every error of the scene in one :class:`ConfigError` (:func:`parse_overridden`)."""

from __future__ import annotations

from typing import Any, Literal

import yaml

from .scene import Scene, parse_scene, schema_section, unknown_key
from .schema import ConfigError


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
    section = schema_section(parts[:-1])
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
