"""Fit files: a scene, the parameters to fit with their bounds, and a target, read and validated.

Owns the fit file (``FIT.yaml``: ``name``, the scene as a study names it, ``base: FILE`` or
``scene: {...}`` with ``set:`` overrides, ``parameters``, ``target``, ``minimise``, ``max_runs``,
``jacobian``), its
validation (every error one line naming the file and the key), the targets (h, g, h/g, the
yolk pressure at given taus; the closure tau, a row without tau), the objective (``minimise``: an
observable at a tau, the least of it that meets the targets exactly), the target's residuals (relative
to the target value, times the square root of the weight: :meth:`Fit.residual_scale`) and the
scene of one forward run at given parameter values (:meth:`Fit.scene_at`: the parameters set, the
run taken to the last target tau with a load step ending at each target tau, ``load.stops``), and
the fit folder's file names (``FIT_CSV``, ``FIT_JSON``, ``RUNS``, ``FIT_RUN``).

Standard library, yaml and the schema only (no solver): ``--list``-like reading needs none.
"""

from __future__ import annotations

import copy
import csv
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ConfigError, Scene, get_key, parse_scene, read_yaml, set_key
from ..config.overrides import apply_override
from ..runs.columns import CLOSURE_TAU, SENSITIVE_OBSERVABLES
from ..study.file import base_and_set, case_id

FIT_KEYS = ("name", "base", "scene", "set", "parameters", "target", "minimise", "max_runs", "jacobian")
DEFAULT_MAX_RUNS = 20
#: how a fit's Jacobian is made: the sensitivities of each forward run (no extra run), or scipy's
#: forward differences of full runs (n more runs per Jacobian)
JACOBIANS = ("adjoint", "2-point")
RESERVED = ("load.stops",)  # set by the fit for every forward run (beside the study's name and output.dir)
FIT_CSV = "fit.csv"  # a row per forward run: the parameters, the residuals, the misfit
FIT_JSON = "fit.json"  # the fitted values, their confidence, the misfit and how the fit ended
RUNS = "runs"  # the forward runs' folders, one per parameter values (``Fit.scene_at``'s id)
FIT_RUN = "fit_run.json"  # in a forward run's folder: its observables and derivatives at the target taus


@dataclass(frozen=True)
class Parameter:
    """A scene key the fit moves: its bounds and where it starts."""

    key: str
    lower: float
    upper: float
    start: float


@dataclass(frozen=True)
class Target:
    """The observables' target values at one tau, each with its weight; ``tau`` None: the run's
    closure tau's (``{closure_tau: value}``, the tau where the flanks first meet). ``outline``: the
    points (um, the section's plane) of a measured ``outline_surface`` section at the tau, each a
    residual of its distance from the computed section, ``outline_weight`` shared among them."""

    tau: float | None
    values: dict[str, float]
    weights: dict[str, float]
    outline: tuple[tuple[float, float], ...] = ()
    outline_surface: str = "apical"
    outline_weight: float = 1.0
    outline_z: float | None = None  # um from the posterior pole: a 3D body's section (None: output.cross_section_z)


@dataclass(frozen=True)
class MeasuredOutline:
    """One measured outline of a target tau: its points (n, 2, um), surface, a 3D body's section z
    (None: the scene's), and ``first``, the index k of its first point's residual ``outline_<k>``
    among the tau's outlines (several at one tau: an apical and a basal one, sections at other z)."""

    points: np.ndarray
    surface: str
    z: float | None
    first: int


OUTLINE = "outline"  # the residuals of a target's outline points: outline_<k>, k from 0 in the file's order
OUTLINE_SURFACES = ("apical", "basal")


def outline_entry(k: int) -> str:
    return f"{OUTLINE}_{k}"


def entry_label(tau: float | None, name: str) -> str:
    """A residual's name in fit.csv: ``h@1.9``, or ``closure_tau`` (a run's, at no given tau)."""
    return name if tau is None else f"{name}@{tau:g}"


@dataclass(frozen=True)
class Fit:
    """A fit file read and validated."""

    name: str
    path: Path
    scene_data: dict[str, Any]  # the scene's mapping with the file's ``set`` applied (not yet the parameters)
    parameters: list[Parameter]
    targets: list[Target]
    max_runs: int
    length: float = 1.0  # um: an outline distance's scale in the misfit (the scene's shell thickness)
    # (tau, observables) of ``minimise``: the least of their sum subject to the targets met exactly; None: least squares
    objective: tuple[float, tuple[str, ...]] | None = None
    jacobian: str = "adjoint"  # one of JACOBIANS

    @property
    def keys(self) -> list[str]:
        return [p.key for p in self.parameters]

    @property
    def observables(self) -> list[str]:
        """The observables any target names, in ``SENSITIVE_OBSERVABLES``' order (closure_tau last)."""
        named = {n for t in self.targets for n in t.values} | (set(self.objective[1]) if self.objective else set())
        return [n for n in (*SENSITIVE_OBSERVABLES, CLOSURE_TAU) if n in named]

    @property
    def objective_label(self) -> str:
        """The objective's name in fit.csv and the log: ``omega_ac_total@1.5``, a sum's joined by +."""
        return entry_label(self.objective[0], "+".join(self.objective[1])) if self.objective else ""

    @property
    def taus(self) -> list[float]:
        return sorted({t.tau for t in self.targets if t.tau is not None} | ({self.objective[0]} if self.objective
                                                                             else set()))

    @property
    def closure(self) -> bool:
        """Whether the closure tau is a target."""
        return any(t.tau is None for t in self.targets)

    def wanted(self) -> dict[float, list[str]]:
        """The observables each target tau (and the objective's) asks for, by tau (the closure tau's
        target not among them)."""
        named: dict[float, set[str]] = {tau: set() for tau in self.taus}
        for t in self.targets:
            if t.tau is not None:
                named[t.tau] |= set(t.values)
        if self.objective:
            named[self.objective[0]] |= set(self.objective[1])
        return {tau: [n for n in SENSITIVE_OBSERVABLES if n in names] for tau, names in named.items()}

    def _outline_firsts(self) -> list[int]:
        """Per target, the index k of its outline's first point among its tau's outlines (the rule
        of the residuals' names ``outline_<k>``: k counts on over a tau's outlines in the rows' order)."""
        count: dict[float | None, int] = {}
        firsts = []
        for t in self.targets:
            firsts.append(count.get(t.tau, 0))
            count[t.tau] = firsts[-1] + len(t.outline)
        return firsts

    def outlines(self) -> dict[float, list[MeasuredOutline]]:
        """The measured outlines of each target tau that has any, in the targets' order."""
        out: dict[float, list[MeasuredOutline]] = {}
        for t, first in zip(self.targets, self._outline_firsts()):
            if t.outline:
                out.setdefault(t.tau, []).append(MeasuredOutline(np.array(t.outline, dtype=float), t.outline_surface,
                                                                 t.outline_z, first))
        return out

    def residual_entries(self) -> list[tuple[float, str, float, float]]:
        """(tau, observable, target value, weight) of every residual, in the targets' order: the
        observables, then each outline point (``outline_<k>``, k counting on over a tau's outlines,
        target 0: its distance, the outline's weight shared out among its points)."""
        out = []
        for t, first in zip(self.targets, self._outline_firsts()):
            out += [(t.tau, name, value, t.weights[name]) for name, value in t.values.items()]
            out += [(t.tau, outline_entry(first + k), 0.0, t.outline_weight / len(t.outline))
                    for k in range(len(t.outline))]
        return out

    def residual_scale(self) -> list[float]:
        """The factor of each residual's difference J - target: sqrt(weight) / |target| (a relative
        misfit); an outline point's distance: sqrt(weight) / ``length`` (so an outline's part of the
        misfit is its mean squared distance over the shell thickness squared, times its weight)."""
        return [math.sqrt(w) / (self.length if name.startswith(OUTLINE + "_") else abs(v))
                for _, name, v, w in self.residual_entries()]

    def scene_at(self, values: dict[str, float]) -> tuple[Scene, str]:
        """The scene of the forward run at ``values`` (key -> value) and its run's id: the parameters
        set, ``load.tau_end`` the last target tau in steps of about the scene's own size (with a
        closure tau target, the scene's own tau_end at least, and ``load.stop_at_closure`` where no
        tau is a target), a step ending at each target tau (``load.stops``). The id is :func:`~..study.file.case_id`'s: the
        same values give the same folder."""
        data = copy.deepcopy(self.scene_data)
        for key, value in values.items():
            set_key(data, key, float(value))
        nominal = parse_scene(copy.deepcopy(data)).load
        step = nominal.tau_end / nominal.steps
        # a closure target: the scene's own tau_end at least (the flanks must meet within it), and
        # no step beyond the closure where no target tau is
        last = max([*self.taus, nominal.tau_end] if self.closure else self.taus)
        load = data.setdefault("load", {})
        load.update(tau_end=last, steps=max(1, math.ceil(last / step - 1e-9)), stops=[t for t in self.taus if t < last])
        if self.closure and not self.taus:
            load["stop_at_closure"] = True
        data["name"] = self.name
        scene = parse_scene(data)
        rid = case_id({k: float(v) for k, v in values.items()}, scene)
        scene.name = f"{self.name}/{rid}"
        return scene, rid


def _number(where: str, value: Any, what: str = "a number") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ConfigError(f"{where}: {what}, got {value!r}")
    return float(value)


def _parameters(p: Path, data: Any, scene: Scene) -> list[Parameter]:
    if not isinstance(data, dict) or not data:
        raise ConfigError(f"{p}: parameters: a mapping of scene keys to bounds, e.g. {{active.alpha: [2, 8]}}")
    out = []
    for key, spec in data.items():
        where = f"{p}: parameters.{key}"
        start = None
        if isinstance(spec, dict):
            unknown = [k for k in spec if k not in ("bounds", "start")]
            if unknown or "bounds" not in spec:
                raise ConfigError(f"{where}: [lower, upper] or {{bounds: [lower, upper], start: value}}")
            start = None if spec.get("start") is None else _number(f"{where}.start", spec["start"])
            spec = spec["bounds"]
        if not isinstance(spec, list) or len(spec) != 2:
            raise ConfigError(f"{where}: bounds [lower, upper], got {spec!r}")
        lower, upper = (_number(f"{where}: bounds", v) for v in spec)
        if not lower < upper:
            raise ConfigError(f"{where}: bounds [lower, upper] with lower < upper, got {spec!r}")
        try:
            set_key(scene.to_dict(), key, lower)
            value: Any = get_key(scene.to_dict(), key) if start is None else start
        except ConfigError as err:
            raise ConfigError(f"{where}: {err}") from None
        if start is None:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
                raise ConfigError(f"{where}: the scene's value is {value!r}, not a finite number; give a start")
            start = float(value)
        if not lower <= start <= upper:
            raise ConfigError(f"{where}: start {start:g} is outside the bounds [{lower:g}, {upper:g}]")
        out.append(Parameter(str(key), lower, upper, start))
    return out


def _targets(p: Path, data: Any) -> list[Target]:
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{p}: target: a list of observable values at a tau, e.g. [{{tau: 1.9, h: 30.0, g: 80.0}}], "
                          f"or the closure tau, [{{{CLOSURE_TAU}: 1.4}}]")
    out, seen, outlines_seen = [], set(), set()
    for i, row in enumerate(data):
        where = f"{p}: target[{i}]"
        if isinstance(row, dict) and CLOSURE_TAU in row:
            if "tau" in row or set(row) - {CLOSURE_TAU, "weight"}:
                raise ConfigError(f"{where}: {CLOSURE_TAU} is the tau where the flanks first meet: give it in a row "
                                  f"of its own, without tau, e.g. {{{CLOSURE_TAU}: 1.4}}")
            tau = None
        elif not isinstance(row, dict) or "tau" not in row:
            raise ConfigError(f"{where}: a mapping with tau and observable values, e.g. {{tau: 1.9, h: 30.0}}, or "
                              f"{{{CLOSURE_TAU}: 1.4}}")
        else:
            tau = _number(f"{where}.tau", row["tau"], "a tau > 0")
            if tau <= 0:
                raise ConfigError(f"{where}.tau: a tau > 0, got {tau:g}")
        # a tau's observable values in one row; its outlines (an apical, a basal, sections at other z) a row each
        only_outline = tau is not None and OUTLINE in row and not (set(row) - {"tau", "weight", OUTLINE, "surface", "z"})
        if tau in seen and not only_outline:
            raise ConfigError(f"{where}.tau: tau {tau:g} has a target already; give its values in one row" if tau is
                              not None else f"{where}: {CLOSURE_TAU} has a target already")
        if not only_outline:
            seen.add(tau)
        values = {}
        for name, value in row.items():
            if name in ("tau", "weight", OUTLINE, "surface", "z"):
                continue
            if name not in SENSITIVE_OBSERVABLES and name != CLOSURE_TAU:
                raise ConfigError(f"{where}: {name}: not an observable a fit can target; choose from "
                                  f"{', '.join(SENSITIVE_OBSERVABLES)} (or {CLOSURE_TAU}, in a row without tau)")
            values[name] = _number(f"{where}.{name}", value)
            if values[name] == 0:
                raise ConfigError(f"{where}.{name}: a target of 0 has no relative misfit; give a non-zero value")
        outline, surface, z = _outline(p, where, row) if tau is not None else ((), "apical", None)
        if outline:
            if (tau, surface, z) in outlines_seen:
                raise ConfigError(f"{where}: tau {tau:g} has {'an' if surface == 'apical' else 'a'} {surface} {OUTLINE}"
                                  f"{'' if z is None else f' at z {z:g}'} already; one per surface and section")
            outlines_seen.add((tau, surface, z))
        if not values and not outline:
            raise ConfigError(f"{where}: no observable value (give one of {', '.join(SENSITIVE_OBSERVABLES)}, "
                              f"or an {OUTLINE})")
        weight = row.get("weight", 1.0)
        weights = {}
        for name in [*values, *([OUTLINE] if outline else [])]:
            w = weight.get(name, 1.0) if isinstance(weight, dict) else weight
            w = _number(f"{where}.weight", w, "a weight > 0 (a number, or a mapping by observable)")
            if w <= 0:
                raise ConfigError(f"{where}.weight: a weight > 0, got {w:g}")
            weights[name] = w
        if isinstance(weight, dict) and set(weight) - set(weights):
            raise ConfigError(f"{where}.weight: {sorted(set(weight) - set(weights))[0]}: no target value to weigh")
        outline_weight = weights.pop(OUTLINE, 1.0)
        out.append(Target(tau, values, weights, outline, surface, outline_weight, z))
    return out


def _outline(p: Path, where: str,
             row: dict[str, Any]) -> tuple[tuple[tuple[float, float], ...], str, float | None]:
    """A target row's measured outline: ``outline: FILE.csv`` (columns x and y in um, relative to the
    fit file) or a list of [x, y] points, its ``surface`` (apical by default) and a 3D body's
    section ``z`` (um from the posterior pole; default the scene's ``output.cross_section_z``)."""
    surface = row.get("surface", "apical")
    if OUTLINE not in row:
        for key in ("surface", "z"):
            if key in row:
                raise ConfigError(f"{where}.{key}: the {'surface' if key == 'surface' else 'section z'} of an "
                                  f"{OUTLINE}, and this row has none")
        return (), surface, None
    z = None
    if "z" in row:
        z = _number(f"{where}.z", row["z"], "a section's z (um from the posterior pole)")
        if z < 0:
            raise ConfigError(f"{where}.z: a section's z >= 0 (um from the posterior pole), got {z:g}")
    if surface not in OUTLINE_SURFACES:
        raise ConfigError(f"{where}.surface: one of {', '.join(OUTLINE_SURFACES)}, got {surface!r}")
    given = row[OUTLINE]
    if isinstance(given, str):
        path = p.parent / given
        try:
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            points = [(float(r["x"]), float(r["y"])) for r in rows]
        except OSError as err:
            raise ConfigError(f"{where}.{OUTLINE}: {given}: cannot be read ({err.strerror or err})") from None
        except (KeyError, TypeError, ValueError):
            raise ConfigError(f"{where}.{OUTLINE}: {given}: a CSV file with columns x and y (um), a number in "
                              "each") from None
    elif isinstance(given, list):
        try:
            points = [(float(x), float(y)) for x, y in given]
        except (TypeError, ValueError):
            raise ConfigError(f"{where}.{OUTLINE}: a CSV file name or a list of [x, y] points (um)") from None
    else:
        raise ConfigError(f"{where}.{OUTLINE}: a CSV file name or a list of [x, y] points (um), got {given!r}")
    if not points or not all(math.isfinite(c) for q in points for c in q):
        raise ConfigError(f"{where}.{OUTLINE}: at least one point, every coordinate a finite number")
    return tuple(points), surface, z


def _objective(p: Path, data: Any, targets: list[Target]) -> tuple[float, tuple[str, ...]] | None:
    """``minimise``: an observable's name or a list of them (their sum), at the last target tau, or
    {observable: NAME or [NAME, ...], tau: T}."""
    if data is None:
        return None
    where = f"{p}: minimise"
    spec = {"observable": data} if isinstance(data, (str, list)) else data
    if not isinstance(spec, dict) or set(spec) - {"observable", "tau"} or "observable" not in spec:
        raise ConfigError(f"{where}: an observable's name or a list of them (their sum), or {{observable: NAME, "
                          "tau: T}, e.g. omega_ac_total")
    names = spec["observable"] if isinstance(spec["observable"], list) else [spec["observable"]]
    if not names or len(set(map(str, names))) != len(names):
        raise ConfigError(f"{where}: each observable once, at least one, got {spec['observable']!r}")
    for name in names:
        if name not in SENSITIVE_OBSERVABLES:
            raise ConfigError(f"{where}: {name}: not an observable a fit can minimise; choose from "
                              f"{', '.join(SENSITIVE_OBSERVABLES)}")
    name = "+".join(names)
    taus = [t.tau for t in targets if t.tau is not None]
    if "tau" in spec:
        tau = _number(f"{where}.tau", spec["tau"], "a tau > 0")
        if tau <= 0:
            raise ConfigError(f"{where}.tau: a tau > 0, got {tau:g}")
    elif taus:
        tau = max(taus)
    else:
        raise ConfigError(f"{where}: the target has no tau to take {name} at; give one, {{observable: {name}, tau: T}}")
    if any(t.outline for t in targets):
        raise ConfigError(f"{where}: an outline is fitted by least squares (its points' distances cannot all be 0): "
                          "minimise with observable targets only")
    return tau, tuple(str(n) for n in names)


def checked_jacobian(p: Path, jacobian: Any, objective: tuple | None) -> str:
    """``jacobian`` if a fit (of file ``p``, with its ``minimise`` objective or None) can take it,
    else a :class:`ConfigError`: one of JACOBIANS, and the adjoint's alone with an objective."""
    if jacobian not in JACOBIANS:
        raise ConfigError(f"{p}: jacobian: {jacobian!r}: one of {', '.join(JACOBIANS)}")
    if objective and jacobian != "adjoint":
        raise ConfigError(f"{p}: jacobian: minimise takes its gradients from the adjoint (jacobian: adjoint)")
    return jacobian


def load_fit(path: str | Path | Mapping[str, Any]) -> Fit:
    """Read a fit file, or take a mapping of its keys (a ``base`` then relative to the working
    folder, its messages naming ``fit``), and validate it (the scene at the start values too);
    :class:`ConfigError` in one line naming the file and the key."""
    if isinstance(path, Mapping):
        p, data = Path("fit"), dict(path)
    else:
        p = Path(path)
        data = read_yaml(p, "a fit")
    unknown = [k for k in data if k not in FIT_KEYS]
    if unknown:
        raise ConfigError(f"{p}: {unknown[0]}: unknown key (a fit has {', '.join(FIT_KEYS)})")
    name = data.get("name", p.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9._+-]+", name):
        raise ConfigError(f"{p}: name: letters, digits and . _ + - only, got {name!r}")
    for key in ("parameters", "target"):
        if key not in data:
            raise ConfigError(f"{p}: {key}: missing (a fit has parameters with bounds and a target)")
    scene_data, common = base_and_set(p, data, "a fit")
    for a in common:
        if a.split("=", 1)[0].strip() in RESERVED:
            raise ConfigError(f"{p}: set: {a.split('=', 1)[0].strip()}: set by the fit for every forward run")
        apply_override(scene_data, a)
    scene_data["name"] = name
    try:
        scene = parse_scene(copy.deepcopy(scene_data))
    except ConfigError as err:
        raise err.within(str(p)) from None
    parameters = _parameters(p, data["parameters"], scene)
    targets = _targets(p, data["target"])
    max_runs = data.get("max_runs", DEFAULT_MAX_RUNS)
    if isinstance(max_runs, bool) or not isinstance(max_runs, int) or max_runs < 1:
        raise ConfigError(f"{p}: max_runs: a whole number of forward runs, at least 1, got {max_runs!r}")
    objective = _objective(p, data.get("minimise"), targets)
    jacobian = checked_jacobian(p, data.get("jacobian", "adjoint"), objective)
    if scene.geometry.dimension == 2:
        i = next((i for i, t in enumerate(targets) if t.outline_z is not None), None)
        if i is not None:
            raise ConfigError(f"{p}: target[{i}].z: a 3D body's section; a 2D ring has one section (no z)")
    fit = Fit(name, p, scene_data, parameters, targets, max_runs, float(scene.geometry.thickness), objective, jacobian)
    try:
        fit.scene_at({q.key: q.start for q in parameters})
        for q in parameters:  # each bound a scene the schema takes (a rate > 0, nu < 0.5, ...)
            for end in (q.lower, q.upper):
                fit.scene_at({**{r.key: r.start for r in parameters}, q.key: end})
    except ConfigError as err:
        raise err.within(f"{p}: parameters") from None
    return fit
