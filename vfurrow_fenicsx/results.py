"""Results: a run folder read back from its files alone, without dolfinx.

Owns reading what a run leaves (``runs.files`` names the files, ``runs.output`` writes them): the
observables as arrays (``observables.csv``), the record (``run.json``), the written solution
(``solution.xdmf`` + ``.h5`` through h5py, with ``solution_structure.npy``) and the material
sections built from it exactly as the observables build theirs (``model.sections``). It also
owns, once, how the figures and the studies read a number from these files (:func:`number`),
a run's closure tau (:func:`closure_tau`) and where it first became a saddle
(:func:`unstable_tau`), its yolk section columns and its sensitivities
(``sensitivities.csv``, :func:`read_sensitivities`). ``post`` (figures,
report) and ``study`` read runs through this module only.

``read_run(folder)`` gives a :class:`RunFolder`; ``read_observables``, ``read_record`` and
``read_solution`` read one file each. A missing folder or ``observables.csv`` raises
:class:`ResultsError`; a file one figure needs and the folder lacks raises
:class:`MissingData` (that figure is left out, the others are drawn).
"""

from __future__ import annotations

import csv
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .model.sections import Section, SectionError, material_section
from .runs.columns import (
    CLOSURE_TAU,
    NEGATIVE_DIRECTIONS,
    SENSITIVITY_COLUMNS,
    first_closure,
    first_unstable,
    yolk_section_labels,
)
from .runs.files import OBSERVABLES_CSV, SENSITIVITIES_CSV, SOLUTION, SOLUTION_STRUCTURE, RecordError
from .runs.files import read_record as read_run_record
from .runs.statuses import MISSING


class ResultsError(ValueError):
    """The folder cannot be read as a run (missing, or without observables)."""


class MissingData(Exception):
    """One figure's data is not in this folder; the others can still be drawn."""


def number(text: Any) -> float:
    """A number from observables.csv, summary.csv or run.json text (true/false, inf and .inf
    included), else NaN."""
    if isinstance(text, bool | int | float):
        return float(text)
    t = str(text or "").strip().lower()
    if t in ("true", "yes"):
        return 1.0
    if t in ("false", "no"):
        return 0.0
    if t in (".inf", "+.inf"):
        return math.inf
    try:
        return float(t)
    except ValueError:
        return math.nan


# --------------------------------------------------------------------------- one file each
def read_observables(folder: str | Path) -> dict[str, np.ndarray]:
    """observables.csv as column name -> float array (one entry per converged step)."""
    folder = Path(folder)
    path = folder / OBSERVABLES_CSV
    if not path.is_file():
        raise ResultsError(f"no {OBSERVABLES_CSV} in {folder} (not a results folder, or no step converged)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ResultsError(f"{path} has no rows (no step converged)")
    return {name: np.array([number(r[name]) for r in rows]) for name in rows[0]}


def read_rows(folder: str | Path) -> list[dict[str, str]]:
    """observables.csv as its rows of text ([] if there is none)."""
    try:
        with open(Path(folder) / OBSERVABLES_CSV, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def read_record(folder: str | Path) -> dict:
    """run.json, or {} when the folder has no readable one."""
    try:
        return read_run_record(Path(folder), with_scene=False)
    except RecordError:
        return {}


@dataclass(frozen=True)
class SensitivityRow:
    """One row of sensitivities.csv: dJ/dp of observable J with respect to key p at a step."""

    step: int
    tau: float
    observable: str
    key: str
    value: float
    dJ_dp: float
    normalised: float           # (p / J) dJ/dp
    method: str
    differentiable: bool
    note: str
    observable_value: float = math.nan  # J


def read_sensitivities(folder: str | Path) -> list[SensitivityRow]:
    """sensitivities.csv (``sensitivity``'s output) as rows; :class:`MissingData` if the folder has none."""
    path = Path(folder) / SENSITIVITIES_CSV
    if not path.is_file():
        raise MissingData(f"no {SENSITIVITIES_CSV} in {folder} (run `sensitivity` on the folder first)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    missing = set(SENSITIVITY_COLUMNS) - set(rows[0] if rows else SENSITIVITY_COLUMNS)
    if missing:
        raise MissingData(f"{path} lacks the columns {', '.join(sorted(missing))}")
    return [SensitivityRow(int(number(r["step"])), number(r["tau"]), r["observable"], r["key"], number(r["value"]),
                           number(r["dJ_dp"]), number(r["normalised"]), r["method"],
                           number(r["differentiable"]) == 1.0, r.get("note") or "", number(r["observable_value"]))
            for r in rows]


def closure_tau(observables: dict[str, Any] | list[dict[str, Any]]) -> float:
    """The run's closure tau: the first converged step with furrow_closed = 1 (NaN if none).

    Taken from the rows' own ``closure_tau`` column, the run's record of it; a folder written
    before that column existed gets the same rule (``runs.columns.first_closure``) applied to
    its ``furrow_closed`` column. Takes the arrays of :func:`read_observables` or rows of text."""
    columns = _columns(observables)
    if CLOSURE_TAU in columns and len(columns[CLOSURE_TAU]):
        return float(columns[CLOSURE_TAU][-1])
    if "furrow_closed" in columns and "tau" in columns:
        return first_closure(columns["tau"], columns["furrow_closed"])
    return math.nan


def unstable_tau(observables: dict[str, Any] | list[dict[str, Any]]) -> float:
    """The tau of the run's first step whose equilibrium is a saddle (``negative_directions`` > 0,
    the rule of ``runs.columns.first_unstable``); NaN if none, or if the run did not count them.
    Takes the arrays of :func:`read_observables` or rows of text."""
    columns = _columns(observables)
    if NEGATIVE_DIRECTIONS not in columns or "tau" not in columns:
        return math.nan
    return first_unstable(columns["tau"], columns[NEGATIVE_DIRECTIONS])[0]


def _columns(observables: dict[str, Any] | list[dict[str, Any]]) -> dict[str, Any]:
    """The arrays of :func:`read_observables` as they are, or columns of rows of text."""
    if not isinstance(observables, list):
        return observables
    if not observables:
        return {}
    return {k: np.array([number(r.get(k)) for r in observables]) for k in observables[0]}


def yolk_sections(observables: dict[str, np.ndarray]) -> list[str]:
    """The labels s of the yolk_area_<s> / section_z_<s> column pairs, by increasing s."""
    return yolk_section_labels(observables)


# --------------------------------------------------------------------------- the solution
@dataclass
class Solution:
    """Reference nodes, cells and the written times of solution.xdmf (+ .h5)."""

    h5: Path
    X: np.ndarray                       # (nodes, 3) reference coordinates, um
    cells: np.ndarray                   # (cells, nodes per cell) node indices
    fields: dict[str, list[tuple[float, str]]]  # name -> [(time, h5 dataset)]
    structure: np.ndarray | None = None  # (nodes, 3) meshing.STRUCTURE indices, None if not written

    def section(self, scene: dict, surface: str, i: int | None = None) -> Section:
        """The ``surface`` section at ``output.cross_section_z`` at written time i (None: reference)."""
        if self.structure is None:
            raise MissingData(f"no {SOLUTION_STRUCTURE} (a run from before the structured sections)")
        geo = scene["geometry"]
        x = self.X if i is None else self.X + self.values("displacement", i)
        try:
            return material_section(self.X, x, self.structure, surface, float(scene["output"]["cross_section_z"]),
                                    float(geo["length"]) / 2, int(geo["dimension"]), int(scene["mesh"]["degree"]))
        except SectionError as err:
            raise MissingData(str(err)) from err

    def times(self, name: str = "displacement") -> list[float]:
        return [t for t, _ in self.fields.get(name, [])]

    def values(self, name: str, i: int) -> np.ndarray:
        """Nodal values of field ``name`` at its i-th written time (vectors padded to 3)."""
        import h5py

        with h5py.File(self.h5, "r") as f:
            data = np.asarray(f[self.fields[name][i][1]][()], dtype=float)
        return pad3(data) if data.shape[1] > 1 else data[:, 0]


def pad3(a: np.ndarray) -> np.ndarray:
    """(N, 2) or (N, 3) points as (N, 3) (2D padded with z = 0)."""
    return np.hstack([a, np.zeros((len(a), 3 - a.shape[1]))]) if a.shape[1] < 3 else a


def _dataset(item: ET.Element) -> str:
    return item.text.strip().split(":", 1)[1]


def read_solution(folder: str | Path) -> Solution:
    """Parse solution.xdmf for the mesh and the time series, to read them from the .h5."""
    import h5py

    folder = Path(folder)
    path = folder / SOLUTION
    if not path.is_file():
        raise MissingData(f"no {SOLUTION} (output.xdmf off?)")
    try:
        domain = ET.parse(path).getroot().find("Domain")
    except ET.ParseError as err:
        raise MissingData(f"{SOLUTION} unreadable ({err}; is the run still writing it?)") from err
    # one series of grids holding every field (``runs.series``), or, as dolfinx's XDMFFile wrote
    # them before, a mesh grid and a series per field: the same rule reads both
    mesh = next((g for g in domain.iter("Grid") if g.find("Geometry") is not None), None)
    if mesh is None:
        raise MissingData(f"no written step in {SOLUTION}")
    fields: dict[str, list[tuple[float, str]]] = {}
    for series in domain.findall("Grid[@CollectionType='Temporal']"):
        for grid in series.findall("Grid"):
            time = float(grid.find("Time").get("Value"))
            for attribute in grid.findall("Attribute"):
                fields.setdefault(attribute.get("Name"), []).append((time, _dataset(attribute.find("DataItem"))))
    h5 = folder / mesh.find("Geometry/DataItem").text.strip().split(":", 1)[0]
    try:
        with h5py.File(h5, "r") as f:
            X = pad3(np.asarray(f[_dataset(mesh.find("Geometry/DataItem"))][()], dtype=float))
            cells = np.asarray(f[_dataset(mesh.find("Topology/DataItem"))][()], dtype=np.int64)
    except OSError as err:
        raise MissingData(f"{h5.name} unreadable ({err})") from err
    structure_file = folder / SOLUTION_STRUCTURE
    structure = np.load(structure_file) if structure_file.is_file() else None
    if structure is not None and len(structure) != len(X):
        raise MissingData(f"{structure_file.name} has {len(structure)} nodes, solution.h5 {len(X)}")
    return Solution(h5, X, cells, fields, structure)


# --------------------------------------------------------------------------- a run folder
class RunFolder:
    """A finished (or failed, or running) run's folder, read lazily from its files.

    ``observables`` (column -> array), ``record`` (run.json), ``scene`` (the resolved scene
    as a mapping), ``status``, ``closure_tau``, ``solution`` (the written fields) and
    ``section(surface, i)`` (a material section at the observed cross-section at written
    time i, None for the reference).
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise ResultsError(f"results folder {self.folder} does not exist")

    def __repr__(self) -> str:
        return f"RunFolder({str(self.folder)!r})"

    @cached_property
    def observables(self) -> dict[str, np.ndarray]:
        return read_observables(self.folder)

    @cached_property
    def record(self) -> dict:
        return read_record(self.folder)

    @property
    def scene(self) -> dict:
        return self.record.get("scene") or {}

    @property
    def status(self) -> str:
        return str(self.record.get("status", MISSING))

    @property
    def closure_tau(self) -> float:
        return closure_tau(self.observables)

    @property
    def unstable_tau(self) -> float:
        """Where the run's equilibrium first became a saddle (:func:`unstable_tau`)."""
        return unstable_tau(self.observables)

    @cached_property
    def solution(self) -> Solution:
        return read_solution(self.folder)

    def section(self, surface: str = "apical", i: int | None = -1) -> Section:
        """The ``surface`` material section at ``output.cross_section_z``, at written time ``i``
        (-1: the last; None: the reference)."""
        if i is not None and i < 0:
            i += len(self.solution.times())
        return self.solution.section(self.scene, surface, i)


def read_run(folder: str | Path) -> RunFolder:
    """A run folder to read back (:class:`RunFolder`); :class:`ResultsError` if it does not exist."""
    return RunFolder(folder)
