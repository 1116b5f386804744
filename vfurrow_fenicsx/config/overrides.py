"""The ``--set KEY=VALUE`` overrides: one dotted key set in a scene mapping, its value typed by the
schema (:func:`apply_override`, :func:`set_key`; a table's single factor, ``<field>.table.<i>``), the
value of a key (:func:`get_key`), and a mapping validated with its overrides, every
bad one and every error of the scene in one :class:`ConfigError` (:func:`parse_overridden`)."""

from __future__ import annotations

import re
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
    if pair_key(key) is not None:
        _set_pair_factor(data, key.strip(), parts, value)
        return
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


def get_key(data: dict[str, Any], key: str) -> Any:
    """The value of one dotted KEY in a scene mapping (``<field>.table.<i>``: the factor of the
    table's i-th pair, as :func:`set_key` sets it); :class:`ConfigError` where the mapping has none."""
    key = key.strip()
    pair = pair_key(key)
    parts = key.split(".") if pair is None else pair[0].split(".")
    node: Any = data
    for p in parts:
        if not isinstance(node, dict) or p not in node:
            raise ConfigError(f"{key}: the scene has no value there")
        node = node[p]
    if pair is not None:
        if not isinstance(node, (list, tuple)) or pair[1] >= len(node):
            raise ConfigError(f"{key}: the scene has no value there")
        node = node[pair[1]][1]
    return node


#: the schema's fields of (distance, factor) pairs, whose factors ``<field>.table.<i>`` sets one at a time
PAIR_FIELDS = ("table",)
_INDEX = re.compile(r"0|[1-9][0-9]*")  # one spelling per pair: table.1, never table.01


def pair_key(key: str) -> tuple[str, int] | None:
    """(the pairs field's dotted key, the pair's index) of a key ``...<field>.table.<i>`` that names
    one pair's factor of a pairs field of the schema, else None: the one parser of that grammar."""
    parts = key.strip().split(".")
    if len(parts) < 3 or not _INDEX.fullmatch(parts[-1]) or parts[-2] not in PAIR_FIELDS:
        return None
    section = schema_section(parts[:-2])
    if section is None or parts[-2] not in section.model_fields:
        return None
    return ".".join(parts[:-1]), int(parts[-1])


def _set_pair_factor(data: dict[str, Any], key: str, parts: list[str], value: Any) -> None:
    """Set the factor of a table's i-th pair in place: the sensitivities' key ``<field>.table.<i>``
    (runs/sensitivity.py) as a scene key, so that a fit or a study can vary one factor; the table
    itself must be in the mapping (a table is a whole list, which one factor cannot make)."""
    node: Any = data
    for p in parts[:-2]:
        node = node.get(p) if isinstance(node, dict) else None
    pairs = node.get(parts[-2]) if isinstance(node, dict) else None
    row = int(parts[-1])
    if not isinstance(pairs, (list, tuple)):
        raise ConfigError(f"{key}: the factor of a table's pair {row}, but {'.'.join(parts[:-1])} is not set "
                          f"(give the whole table, e.g. {'.'.join(parts[:-1])}=[[0, 1], [20, 0.5], [40, 0]])")
    if row >= len(pairs):
        raise ConfigError(f"{key}: the table {'.'.join(parts[:-1])} has {len(pairs)} pairs (0 to {len(pairs) - 1})")
    if isinstance(value, str):  # YAML 1.1 reads 1e-6 as a string
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key}: a table's factor is a number, got {value!r}")
    pair = list(pairs[row])
    pair[1] = value
    node[parts[-2]] = [list(p) for p in pairs[:row]] + [pair] + [list(p) for p in pairs[row + 1:]]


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
