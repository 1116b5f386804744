"""Reading scene files: a YAML file's mapping (:func:`read_yaml`), its ``base:`` scenes merged in
(:func:`resolve_base`, :func:`read_scene_data`: a file may name another, relative to itself, and
override keys of it; nested sections merge), and a scene file read, overridden and validated
(:func:`load_scene`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .mappings import merge
from .overrides import parse_overridden
from .scene import Scene
from .schema import ConfigError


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
