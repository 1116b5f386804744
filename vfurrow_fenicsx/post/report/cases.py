"""Report cases: result folders read as cases (a study's summary.csv rows, or one run folder).

Owns ``Case`` (one run folder with its summary row: scene, observables, solution, final values,
closure), ``CaseSet`` (the cases of one or more folders, their swept keys and the scene keys
that tell apart cases the swept keys label alike, and their labels),
loading them, and the choice of the reference case. The run folders are read through
``results`` (its readers, its :func:`~vfurrow_fenicsx.results.number` for the text of
summary.csv and run.json, and its closure tau rule).
"""

from __future__ import annotations

import csv
import logging
import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import yaml

from ...config import ConfigError, flatten, get_key, unit_of
from ...results import MissingData, ResultsError, Solution, number, read_observables, read_record, read_solution
from ...results import closure_tau as run_closure_tau
from ...results import unstable_tau as run_unstable_tau
from ...runs.statuses import COMPLETED, MISSING, STOPPED

logger = logging.getLogger(__name__)



class ReportError(ValueError):
    """The folder is neither a study nor a run folder (or does not exist)."""


# --------------------------------------------------------------------------- cases
@dataclass(eq=False)
class Case:
    """One run folder, with its row of the study's summary (or one made from its files)."""

    id: str
    folder: Path
    values: dict[str, str] = field(default_factory=dict)  # swept key -> value as written in summary.csv
    row: dict[str, str] = field(default_factory=dict)

    @cached_property
    def record(self) -> dict:
        try:
            return read_record(self.folder)
        except (OSError, ValueError):
            return {}

    @property
    def scene(self) -> dict:
        return self.record.get("scene") or {}

    @cached_property
    def obs(self) -> dict[str, np.ndarray] | None:
        try:
            return read_observables(self.folder)
        except (ResultsError, OSError):
            return None

    @cached_property
    def _solution(self) -> Solution | MissingData:
        try:
            return read_solution(self.folder)
        except MissingData as why:
            return why

    def solution(self) -> Solution:
        """solution.xdmf + .h5 (raises :class:`MissingData` without them or the scene)."""
        if not self.scene:
            raise MissingData("no scene in run.json")
        sol = self._solution
        if isinstance(sol, MissingData):
            raise sol
        if not sol.times():
            raise MissingData("no written time in solution.xdmf")
        return sol

    def setting(self, dotted: str):
        """A scene value by dotted key (resolved scene first, then the summary's column), or None."""
        try:
            node = get_key(self.scene, dotted) if isinstance(self.scene, dict) else None
        except ConfigError:
            node = None
        return node if node is not None else self.values.get(dotted)

    def value(self, key: str) -> str:
        """A swept key's value as text: the summary's, else the resolved scene's."""
        text = self.values.get(key, "")
        if text != "":
            return text
        v = self.setting(key)
        if isinstance(v, bool):
            return str(v).lower()
        if isinstance(v, float):
            return f"{v:g}"
        return "" if v is None else str(v)

    @property
    def dimension(self) -> int | None:
        d = number(self.setting("geometry.dimension"))
        return int(d) if math.isfinite(d) else None

    @property
    def alpha(self) -> float:
        return number(self.setting("active.alpha"))

    def final(self, name: str) -> float:
        """A final value: the summary's column, else the last row of observables.csv."""
        value = number(self.row.get(name))
        if math.isnan(value) and self.obs is not None and name in self.obs:
            value = float(self.obs[name][-1])
        return value

    @property
    def status(self) -> str:
        return self.row.get("status") or self.record.get("status", "") or MISSING

    @property
    def status_text(self) -> str:
        """The status as the report's table says it: the run's word, and for a run stopped at the
        model's limit which limit (run.json's ``limit``) and whether the flanks had closed before
        it: "closed, then stopped: a node fold (...)". A record of an earlier version says
        ``failed`` for such a limit, and so does its case: the word is read, never the reason."""
        if self.status != STOPPED:
            return self.status
        limit = str(self.record.get("limit") or "the model's limit")
        return f"closed, then stopped: {limit}" if math.isfinite(self.closure_tau) else f"stopped: {limit}"

    @property
    def closed(self) -> bool:
        c = self.final("furrow_closed")
        return c > 0 if math.isfinite(c) else math.isfinite(self.closure_tau)

    @property
    def closure_tau(self) -> float:
        """The summary's closure_tau, else the run's own (``results.closure_tau`` of observables.csv)."""
        t = number(self.row.get("closure_tau"))
        if math.isnan(t) and self.obs is not None:
            t = run_closure_tau(self.obs)
        return t

    @property
    def unstable_tau(self) -> float:
        """The summary's unstable_tau, else the run's own (``results.unstable_tau``): where its
        equilibrium first became a saddle (NaN: never, or not counted)."""
        t = number(self.row.get("unstable_tau"))
        if math.isnan(t) and self.obs is not None:
            t = run_unstable_tau(self.obs)
        return t


@dataclass
class CaseSet:
    """The cases of one or more folders, with the swept keys and labels."""

    sources: list[Path]
    cases: list[Case]
    keys: list[str]
    title: str

    def label(self, case: Case) -> str:
        """The case's swept values that set it apart (key = value unit), else its name (no hash id)."""
        parts = self._apart(case)
        mixed = len({c.dimension for c in self.cases}) > 1
        text = ", ".join(parts) if parts else self.name(case)
        return f"{case.dimension}D, {text}" if mixed and case.dimension else text

    def case_title(self, case: Case) -> str:
        """What a figure of one case is titled by: every swept key's value (key = value unit; the
        dimension as 2D / 3D), else its name; never the case id's hash."""
        parts = [self.setting_text(k, case.value(k)) for k in self.keys
                 if k != "geometry.dimension" and case.value(k) != ""]
        where = f"{case.dimension}D" if case.dimension else ""
        return ", ".join([p for p in (where, *parts) if p]) if parts else ", ".join(
            p for p in (where, self.name(case)) if p)

    def name(self, case: Case) -> str:
        """The case's readable name: its scene's name (a study case's without the study's prefix) or
        folder, without the hash of a study case id (``base_8a48232c`` -> ``the base scene``)."""
        name = str(case.scene.get("name") or "")
        text = name.split("/")[-1] if name and name != "scene" else case.id.split("/")[-1]
        text = HASH_TAIL.sub("", text)
        return "the base scene" if text == "base" else text

    def setting_text(self, key: str, value: str) -> str:
        """``key = value unit`` as a title says it (the short key; no unit for a pure number)."""
        unit = unit_of(key)
        return f"{self.short(key)} = {value}" + (f" {unit}" if unit not in ("", "-") and value != "" else "")

    def _apart(self, case: Case) -> list[str]:
        """``key = value`` of the keys whose value sets the case apart from most cases."""
        parts = []
        for key in self.keys:
            values = [c.value(key) for c in self.cases]
            if len(set(values)) < 2 or key == "geometry.dimension":
                continue
            mode = max(set(values), key=values.count)
            if 2 * values.count(mode) <= len(values) or case.value(key) != mode:
                parts.append(self.setting_text(key, case.value(key)))
        return parts

    def differing_keys(self) -> list[str]:
        """The scene keys that tell apart cases the swept keys label alike (e.g. in a merged report,
        two 3D alpha = 4 cases whose yolk.volume_fraction differs), in the scene's order."""
        by_label: dict[tuple, list[Case]] = {}
        for case in self.cases:
            by_label.setdefault((case.dimension, *self._apart(case)), []).append(case)
        found: list[str] = []
        for alike in by_label.values():
            scenes = [flatten(c.scene) for c in alike if c.scene]
            if len(scenes) < 2:
                continue
            for key in dict.fromkeys(k for s in scenes for k in s):
                if key not in found and key not in NOT_SETTINGS and len({repr(s.get(key)) for s in scenes}) > 1:
                    found.append(key)
        return found

    def short(self, key: str) -> str:
        last = key.split(".")[-1]
        clash = sum(k.split(".")[-1] == last for k in self.keys) > 1
        return key if clash or last in ("enabled", "method", "size", "degree") else last


NOT_SETTINGS = {"name", "output.dir", "mesh.cache_dir"}  # differ between any two folders
HASH_TAIL = re.compile(r"_[0-9a-f]{8}$")  # a study case id's scene hash (study.file.case_id)


def _summary_rows(folder: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(folder / "summary.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        names = list(reader.fieldnames or [])
    for required in ("case", "folder"):
        if required not in names:
            raise ReportError(f"{folder / 'summary.csv'} has no '{required}' column")
    end = names.index("status") if "status" in names else len(names)
    return names[names.index("folder") + 1:end], rows


def load_cases(folders: list[str | Path]) -> CaseSet:
    """The cases of study folders (``summary.csv``) and single run folders, in order."""
    sources = [Path(f) for f in folders]
    cases: list[Case] = []
    keys: list[str] = []
    for source in sources:
        if not source.is_dir():
            raise ReportError(f"folder {source} does not exist")
        prefix = f"{source.name}/" if len(sources) > 1 else ""
        if (source / "summary.csv").is_file():
            swept, rows = _summary_rows(source)
            keys += [k for k in swept if k not in keys]
            for row in rows:
                cases.append(Case(prefix + row["case"], source / row["folder"], {k: row.get(k, "") for k in swept}, row))
        elif (source / "observables.csv").is_file() or (source / "run.json").is_file():
            # a run folder is its own case: its name alone (prefixed, it read "a/a")
            name = source.name if source.name not in {c.id for c in cases} else f"{source.parent.name}/{source.name}"
            case = Case(name, source)
            case.row = {"status": case.record.get("status", ""), "reason": case.record.get("reason", ""),
                        "wall_time": str(case.record.get("wall_time", "")),
                        "tau_reached": str(case.record.get("tau_reached", ""))}
            if case.obs is not None and "newton_iterations" in case.obs:
                case.row["newton_iterations"] = f"{np.nansum(case.obs['newton_iterations']):g}"
            cases.append(case)
        else:
            raise ReportError(f"{source} is neither a study folder (summary.csv) nor a run folder (observables.csv)")
    if not cases:
        raise ReportError(f"no cases in {', '.join(map(str, sources))}")
    study = CaseSet(sources, cases, keys, _title(sources))
    study.keys += [k for k in study.differing_keys() if k not in study.keys]
    return study


def _title(sources: list[Path]) -> str:
    names = []
    for source in sources:
        name = source.resolve().name
        spec = source / "study.yaml"
        if spec.is_file():
            try:
                data = yaml.safe_load(spec.read_text()) or {}
                name = str(data.get("name") or name) if isinstance(data, dict) else name
            except (OSError, ValueError, yaml.YAMLError):
                pass
        names.append(name)
    return " + ".join(names)


def reference_case(study: CaseSet, wanted: str | None = None) -> Case:
    """``wanted`` (a case id), else the 3D case closest to the paper's reference scene."""
    if wanted is not None:
        for case in study.cases:
            if case.id == wanted or case.id.endswith(f"/{wanted}"):
                return case
        raise ReportError(f"no case {wanted!r} (cases: {', '.join(c.id for c in study.cases)})")
    runs = [c for c in study.cases if c.scene]

    def score(case: Case) -> tuple:
        s = case.scene
        return (case.dimension == 3, case.alpha == 4.0, s.get("yolk", {}).get("volume_fraction") == 0,
                bool(s.get("vitelline", {}).get("enabled")), bool(s.get("yolk", {}).get("enabled")),
                bool(s.get("active", {}).get("ectoderm")), case.status == COMPLETED)

    return max(runs, key=score) if runs else study.cases[0]


