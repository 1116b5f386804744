"""Nested scene mappings: merging one over another (a base scene, a preset, --set) and flattening
to dotted keys. Owns nothing of the schema; the standard library only."""

from __future__ import annotations

import copy
from typing import Any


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



def flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested scene mapping as dotted key -> value (``{"mesh": {"size": 6}}`` -> ``{"mesh.size": 6}``)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out
