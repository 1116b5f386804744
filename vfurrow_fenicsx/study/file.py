"""Study files: a base scene, overrides for every case and a sweep, expanded into validated cases.

Owns the study file (a base scene, a file or inline; overrides for every case; a sweep of
dotted keys as products, zips or explicit cases, or a list of such blocks; MPI ranks per
case), its expansion into :class:`Case` objects validated by the schema, their ids, and how
a swept value is spelt in ids, the summary and ``--list`` (:func:`format_value`).

A case's id is its parameters, never its position: a readable slug of its overrides and a short
hash of its resolved scene (:func:`case_id`), so inserting, removing or reordering sweep values
leaves the other cases' folders where they are. The ids of earlier versions (the index first,
:func:`legacy_case_id`) are known only so that a study folder written with them can be adopted.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..config import ConfigError, Scene, apply_override, parse_scene, read_scene_data, read_yaml, resolve_base, set_key

STUDY_KEYS = ("name", "base", "scene", "set", "sweep", "ranks")
SWEEP_KINDS = ("product", "zip", "cases")
RESERVED = ("name", "output.dir")  # set by the study for every case


@dataclass(frozen=True)
class Case:
    """One case of a study: its index (its place in the sweep, for ``--case`` and the summary's
    order), id, own overrides (swept key -> value) and validated scene."""

    index: int
    id: str
    overrides: dict[str, Any]
    scene: Scene

    @property
    def assignments(self) -> list[str]:
        """The overrides in ``--set`` syntax."""
        return [f"{k}={format_value(v)}" for k, v in self.overrides.items()]


@dataclass(frozen=True)
class Study:
    """A study file read, expanded and validated."""

    name: str
    path: Path
    source: dict[str, Any]  # the study as run: name explicit, base paths absolute (DIR/study.yaml)
    cases: list[Case]
    keys: list[str]  # the swept keys of all cases, in order of first appearance
    ranks: int

    def case(self, key: str | int) -> Case:
        """A case by index (``3``, ``003``: its place in the file's sweep, also in a study that holds
        only some of the cases) or id; :class:`ConfigError` when there is none."""
        text = str(key).strip()
        for case in self.cases:
            if text == case.id or (text.isdigit() and int(text) == case.index):
                return case
        indices = [c.index for c in self.cases]
        which = (f"0 to {len(indices) - 1}" if indices == list(range(len(indices)))
                 else ", ".join(map(str, indices)) or "none")
        raise ConfigError(f"--case {text}: no such case in {self.path} (indices {which}, or an id from --list)")


def format_value(value: Any) -> str:
    """A swept value as written in ids, the summary and ``--list``: YAML spelling, floats to 12 digits."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return ("inf" if value > 0 else "-inf") if math.isinf(value) else "nan" if math.isnan(value) else f"{value:.12g}"
    if isinstance(value, (int, str)):
        return str(value)
    return yaml.safe_dump(value, default_flow_style=True, width=math.inf).strip()


HASH_LENGTH = 8  # hex digits: 32 bits, a collision among a study's cases is a one in 10^7 event for 100 cases


def case_slug(overrides: dict[str, Any]) -> str:
    """``<key=value>_...``, filesystem-safe and at most 100 characters (``base`` for no overrides)."""
    slug = "_".join(f"{k}={format_value(v)}" for k, v in overrides.items())
    return re.sub(r"[^A-Za-z0-9._=+-]+", "-", slug).strip("-")[:100] or "base"


def scene_hash(scene: Scene) -> str:
    """A short hash of the resolved scene but its name and output folder (both the study's) and its
    mesh cache folder (where meshes are kept changes no answer)."""
    data = scene.to_dict()
    data.pop("name", None)
    data.get("output", {}).pop("dir", None)
    data.get("mesh", {}).pop("cache_dir", None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:HASH_LENGTH]


def case_id(overrides: dict[str, Any], scene: Scene) -> str:
    """``<slug>_<hash>``: the overrides to read, the scene's hash to tell cases apart whose slugs
    are cut or spelt alike; the same parameters give the same id wherever they are in the sweep."""
    return f"{case_slug(overrides)}_{scene_hash(scene)}"


LEGACY_ID = re.compile(r"\d{3,}_.+")


def legacy_case_id(index: int, overrides: dict[str, Any], width: int = 3) -> str:
    """The id of earlier versions, ``<zero-padded index>_<slug>``: known to adopt their folders."""
    return f"{index:0{width}d}_{case_slug(overrides)}"


def _values(where: str, key: Any, values: Any) -> list[Any]:
    if not isinstance(key, str):
        raise ConfigError(f"{where}: {key!r}: keys are dotted scene keys, e.g. active.alpha")
    if not isinstance(values, list) or not values:
        raise ConfigError(f"{where}.{key}: a non-empty list of values, got {values!r}")
    return values


def _product(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, dict) or not body:
        raise ConfigError(f"{where}: a mapping of dotted keys to lists of values")
    lists = [_values(where, k, v) for k, v in body.items()]
    return [dict(zip(body, combo)) for combo in itertools.product(*lists)]


def _zip(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, dict) or not body:
        raise ConfigError(f"{where}: a mapping of dotted keys to lists of equal length")
    lists = [_values(where, k, v) for k, v in body.items()]
    if len({len(v) for v in lists}) > 1:
        lengths = ", ".join(f"{k} {len(v)}" for k, v in zip(body, lists))
        raise ConfigError(f"{where}: the lists must have equal lengths, got {lengths}")
    return [dict(zip(body, combo)) for combo in zip(*lists)]


def _cases(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, list) or not body:
        raise ConfigError(f"{where}: a non-empty list of mappings (dotted key: value), e.g. [{{active.alpha: 0}}]")
    out = []
    for i, case in enumerate(body):
        case = {} if case is None else case
        if not isinstance(case, dict) or not all(isinstance(k, str) for k in case):
            raise ConfigError(f"{where}[{i}]: a mapping of dotted keys to values, got {case!r}")
        out.append(dict(case))
    return out


_EXPAND = {"product": _product, "zip": _zip, "cases": _cases}


def expand_sweep(sweep: Any) -> list[dict[str, Any]]:
    """The cases of a ``sweep:`` (each a mapping of dotted keys to values), in order.

    A mapping is one block: ``{product: {...}}``, ``{zip: {...}}``, ``{cases: [...]}``, or plain
    ``{key: [values], ...}`` (a product). A list of blocks concatenates their cases. No sweep is
    one case, the base scene itself.
    """
    if sweep is None:
        return [{}]
    blocks = sweep if isinstance(sweep, list) else [sweep]
    if not blocks:
        raise ConfigError("sweep: an empty list of blocks")
    cases: list[dict[str, Any]] = []
    for i, block in enumerate(blocks):
        where = f"sweep[{i}]" if isinstance(sweep, list) else "sweep"
        if not isinstance(block, dict):
            raise ConfigError(f"{where}: a mapping (product, zip, cases, or dotted keys to lists), got {block!r}")
        kinds = [k for k in block if k in SWEEP_KINDS]
        if not kinds:
            cases += _product(where, block)
        elif len(block) > 1:
            raise ConfigError(f"{where}: one of product, zip or cases per block, got {', '.join(map(str, block))} "
                              "(combine blocks as a list: sweep: [{product: ...}, {cases: ...}])")
        else:
            cases += _EXPAND[kinds[0]](f"{where}.{kinds[0]}", block[kinds[0]])
    return cases


def _absolute_base(data: dict[str, Any], folder: Path) -> dict[str, Any]:
    out = dict(data)
    if isinstance(out.get("base"), str):
        out["base"] = str((folder / out["base"]).resolve())
    return out


def base_and_set(p: Path, data: dict[str, Any], what: str) -> tuple[dict[str, Any], list[str]]:
    """The scene a study (or a fit: ``what``) file names, unvalidated (``base: FILE``, relative to the
    file, or ``scene: {...}``), and its ``set:`` overrides, each checked on its own (none may set a
    ``RESERVED`` key); :class:`ConfigError` in one line naming the file and the key."""
    if ("base" in data) == ("scene" in data):
        raise ConfigError(f"{p}: {what} names its scene: either base: FILE (relative to the file) or scene: {{...}}")
    if "base" in data:
        if not isinstance(data["base"], str):
            raise ConfigError(f"{p}: base: the file name of a scene, got {data['base']!r}")
        base = p.parent / data["base"]
        if not base.is_file():
            raise ConfigError(f"{p}: base: {data['base']}: config file not found: {base}")
        scene_data = read_scene_data(base)
    else:
        if not isinstance(data["scene"], dict):
            raise ConfigError(f"{p}: scene: a mapping of scene sections (it may say base: FILE)")
        scene_data = resolve_base(data["scene"], p.parent, f"{p}: scene")
    common = data.get("set", [])
    common = [common] if isinstance(common, str) else common
    if not isinstance(common, list) or not all(isinstance(a, str) for a in common):
        raise ConfigError(f"{p}: set: a list of KEY=VALUE strings, e.g. [load.steps=19]")
    checked = copy.deepcopy(scene_data)  # in order on the scene: a table's factor needs the table
    for a in common:
        try:
            apply_override(checked, a)
        except ConfigError as err:
            raise ConfigError(f"{p}: set: {err}") from None
        if a.split("=", 1)[0].strip() in RESERVED:
            raise ConfigError(f"{p}: set: {a.split('=', 1)[0].strip()}: set by the {what.split()[-1]} for every "
                              f"{'case' if 'study' in what else 'run'}")
    return scene_data, common


def load_study(path: str | Path) -> Study:
    """Read a study file, expand its sweep and validate every case; :class:`ConfigError` names
    the offending key (and the case)."""
    p = Path(path)
    data = read_yaml(p, "a study")
    unknown = [k for k in data if k not in STUDY_KEYS]
    if unknown:
        sections = [k for k in unknown if k in Scene.model_fields]
        hint = (f"; {sections[0]} is a section of a scene: this looks like a scene file, run it with "
                f"'python -m vfurrow_fenicsx run {p}'" if sections else "")
        raise ConfigError(f"{p}: {unknown[0]}: unknown key (a study has {', '.join(STUDY_KEYS)}){hint}")
    name = data.get("name", p.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9._+-]+", name):
        raise ConfigError(f"{p}: name: letters, digits and . _ + - only, got {name!r}")
    scene_data, common = base_and_set(p, data, "a study")
    ranks = data.get("ranks", 1)
    if isinstance(ranks, bool) or not isinstance(ranks, int) or ranks < 1:
        raise ConfigError(f"{p}: ranks: a whole number of MPI ranks per case, at least 1, got {ranks!r}")
    try:
        sweeps = expand_sweep(data.get("sweep"))
    except ConfigError as err:
        raise ConfigError(f"{p}: {err}") from None

    cases, keys = [], []
    seen: dict[str, int] = {}
    for index, overrides in enumerate(sweeps):
        label = case_slug(overrides)
        case_data = copy.deepcopy(scene_data)
        for a in common:
            apply_override(case_data, a)
        try:
            for key, value in overrides.items():
                if key.strip() in RESERVED:
                    raise ConfigError(f"{key}: set by the study for every case")
                set_key(case_data, key, value)
            case_data["name"] = name
            scene = parse_scene(case_data)
        except ConfigError as err:
            raise err.within(f"case {index} ({label})") from None
        cid = case_id(overrides, scene)
        if cid in seen:
            raise ConfigError(f"{p}: cases {seen[cid]} and {index} are the same case ({cid}); remove one")
        seen[cid] = index
        scene.name = f"{name}/{cid}"
        cases.append(Case(index, cid, dict(overrides), scene))
        keys += [k for k in overrides if k not in keys]

    source = _absolute_base(data, p.parent)
    if isinstance(source.get("scene"), dict):
        source["scene"] = _absolute_base(source["scene"], p.parent)
    source = {"name": name, **{k: v for k, v in source.items() if k != "name"}}
    return Study(name, p, source, cases, keys, ranks)


