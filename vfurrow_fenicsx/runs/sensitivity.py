"""Sensitivities: the derivatives of a converged step's observables with respect to the scene's
continuous keys, by one adjoint solve per observable (issue 25, part 1; docs/sensitivities.md).

Owns the parameters a sensitivity can be taken with respect to (``PARAMETERS``: a scene key and
how it moves the assembled residual of a live model at a fixed state), the observables it can be
taken of (``SENSITIVE``: h, g, h_over_g, yolk_pressure and the active strains' totals, each with
its value and its gradient in the displacement and the multipliers; and a 3D body's section
depths ``h_<s>``, :func:`sensitive`), the adjoint computation at the model's current state
(:func:`sensitivities`), the differences of full runs of the keys that move the reference body
(:func:`differences_of_full_runs`), the differentiability checks, the closure tau's sensitivity by the
implicit function of the closure gap (:func:`closure_sensitivities`, at the open end of the
closure bracket: :class:`ClosureBracket`), and :func:`sensitivity`, which rebuilds a finished
run's model from its folder and writes ``sensitivities.csv``.

At a converged step F(x, p) = 0 (F the bordered Newton residual: the reduced displacement rows,
then the constraints' rows), so dJ/dp = dJ/dp|_x - a . dF/dp with J^T a = dJ/dx, J the bordered
Newton matrix at the converged state (``EquilibriumProblem.linearise``; symmetric, so the adjoint
solve is ``back_solve``, with the yolk's multiplier, the contact's reduction and the pins its own).
dF/dp is a central difference of the assembled residual at fixed x (assembly only, no solve):
the ``method`` column says so. The keys that move the reference body (``geometry.*``: thickness,
diameter, ...) would need a shape derivative, which is not built: asked for by name, they are the
central difference of two full runs of the scene to the step's tau instead, and their ``method``
says so (:func:`differences_of_full_runs`); the discretisation's keys (``mesh.*``) are refused.

Not differentiable, and said so in the ``differentiable`` and ``note`` columns rather than
trusted: a step where the contact's active set changes within the check's step (``CHECK_STEP``
of each key, to first order along the tangent dx/dp), where the observable's own definition
kinks within it (a lip moving to the next node: the linearised difference disagrees with the
adjoint), no furrow (h = 0 is a clamp), the closure step (the flanks first meet inside it) and
the last step before a located limit of the model (a stopped run).
"""

from __future__ import annotations

import csv
import logging
import math
import re
import time
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from mpi4py import MPI

from ..config import ConfigError, Scene, get_key, pair_key, parse_scene, schema_section, set_key
from ..model.active import Schedule
from ..model.contact import PenaltyContact
from ..model.furrow import closed_below, closure_gap, furrow_shape
from ..model.material import NeoHookean
from ..model.sections import NOT_TRUNK, Section, material_section
from ..model.simulation import Simulation
from ..solver.stepping import SolverState, StopStepping
from . import checkpoint as ckpt
from .collective import read_on_rank0
from .columns import (
    ACTIVATION_TOTALS,
    CLOSURE_TAU,
    DIRECT_METHOD,
    DIRECT_STEP,
    FULL_RUN_METHOD,
    FULL_RUN_STEP,
    SENSITIVE_OBSERVABLES,
    SENSITIVITY_COLUMNS,
    furrow_depth_column,
)
from .files import SENSITIVITIES_CSV, RecordError, read_record
from .observables import closure_reach, observed_section, section_depth
from .statuses import STOPPED

logger = logging.getLogger(__name__)

RESIDUAL_STEP = 1e-6
"""The relative step of the central difference of the residual in a parameter (absolute where the
parameter is 0): the residual is smooth in every parameter here, so the error is round-off."""

CHECK_STEP = 1e-3
"""The relative step (absolute at 0) of the differentiability checks: a contact status that flips,
or an observable whose definition kinks, within p (1 +- CHECK_STEP) makes the answer not
differentiable there (a finite difference of that size would straddle the kink)."""

KINK_FLOOR = 1e-8
"""The relative accuracy of an observable at a linearised state: a linearised difference within it
of the adjoint's (plus 1e-3 of it) shows no kink. Slopes below KINK_FLOOR / CHECK_STEP in the
normalised form are not checked."""

DISPLACEMENT_STEP = 1e-5
"""um: the central difference of the furrow's shape in one section point's position (the shape is a
cheap function of the gathered section; far below the membrane's detachment threshold)."""

METHOD = "adjoint; dR/dp: central difference of the residual at fixed u"

GEOMETRIC = ("geometry.", "mesh.")
"""Key prefixes without an adjoint: the body's geometry (a shape derivative, not built: the
difference of full runs instead, :func:`differences_of_full_runs`) and the discretisation (none)."""

RUN_NOISE = 1e-7
"""The relative accuracy of an observable of a full run converged to the Newton tolerance: one-sided
differences of full runs that differ by more than it over the step (plus 5 % of the slope) kink."""




class SensitivityError(ConfigError):
    """A folder, key or step a sensitivity cannot be taken of (bad input: exit status 2)."""


# ----------------------------------------------------------------------- parameters
@dataclass
class Parameter:
    """A scene key and how to move it in a live model at a fixed state.

    ``applies(sim)`` is None where the key enters this model's forms, else why it does not;
    ``move(sim, value)`` puts the model at ``value`` (the residual assembled next sees it);
    ``scale``: the size the relative steps are of where the value is 0; ``in_residual(sim)``: False
    where the key cannot move the residual (E without a force in Pa: the energy is over E), so
    that dF/dp = 0 needs no assembly.
    """

    key: str
    applies: Callable[[Simulation], str | None]
    move: Callable[[Simulation, float], None]
    scale: float = 1.0
    in_residual: Callable[[Simulation], bool] = lambda sim: True

    def step(self, p: float, relative: float) -> float:
        """The step of a difference in p: ``relative`` of |p|, or of ``scale`` at p = 0."""
        return relative * (abs(p) if p != 0 else self.scale)


def _scene_value(scene: Scene, key: str) -> Any:
    """The scene's value of ``key`` (``<field>.table.<i>``: the factor of the table's i-th pair)."""
    return get_key(scene.to_dict(), key)


def _rates_move(key: str):
    """The schedule of ``key`` at a value: the scene's ``active`` section validated again with the key
    moved and the rates it derives left out (alpha and rate_sum give rate_ac and rate_el, ...)."""
    field_name = key.split(".", 1)[1]

    def move(sim: Simulation, value: float) -> None:
        active = sim.scene.active
        data = active.model_dump()
        if data["rate_sum"] is not None or data["rate_norm"] is not None:
            data.pop("rate_ac")
            data.pop("rate_el")
        elif field_name == "alpha":
            data.pop("rate_el")  # alpha moves it: rate_el = rate_ac / alpha
        data[field_name] = value
        sim.schedule = Schedule(*type(active).model_validate(data).rates)
        sim.active.set_tau(sim.schedule, sim.tau)
        if sim.activation is not None:  # a field with an onset takes its strain's rate itself
            for name, rate in (("constriction", sim.schedule.rate_ac), ("elongation", sim.schedule.rate_el),
                               ("shortening", sim.schedule.rate_el)):
                sim.activation.set_rate(name, rate)
    return move


def _rates_apply(key: str):
    field_name = key.split(".", 1)[1]

    def applies(sim: Simulation) -> str | None:
        active = sim.scene.active
        split = active.rate_sum is not None or active.rate_norm is not None
        value = getattr(active, field_name)
        if value is None:
            return "null (it follows from the other rates)"
        if field_name == "alpha" and (value == 0 or math.isinf(float(value))):
            return f"alpha = {value}: an end of its range"
        if field_name == "rate_ac" and split:
            return "it follows from alpha and rate_sum or rate_norm"
        if field_name == "rate_el" and active.alpha != 0:
            return "it follows from rate_ac and alpha"
        return None
    return applies


def _move_nu(sim: Simulation, value: float) -> None:
    mu, lmbda = NeoHookean.lame(1.0, value)  # the energy is over E: mu/E and lambda/E depend on nu alone
    sim.material.mu.value, sim.material.lmbda.value = mu, lmbda


def _move_E(sim: Simulation, value: float) -> None:
    # the energy is over E: only what is given in Pa (the forces, the cortex) moves with E, and the
    # yolk pressure's unit
    forces = sim.forces
    for name, f in forces.acting.items():
        forces.magnitude_constant(name).value = f.magnitude / value
    forces.passive_constant.value = forces.passive_basal / value
    if sim.yolk is not None:
        sim.yolk.E = value


def _move_force(name: str):
    def move(sim: Simulation, value: float) -> None:
        sim.forces.magnitude_constant(name).value = value / sim.scene.material.E
    return move


def _force_applies(name: str):
    def applies(sim: Simulation) -> str | None:
        return None if name in sim.forces.acting else "the force does not act (magnitude 0: no term in the forms)"
    return applies


def _move_cortex(sim: Simulation, value: float) -> None:
    sim.forces.passive_constant.value = value / sim.scene.material.E


def _move_volume_fraction(sim: Simulation, value: float) -> None:
    sim.yolk.target = (1 + value) * sim.yolk.V0


def _move_yolk_penalty(sim: Simulation, value: float) -> None:
    sim.yolk.compliance = sim.yolk.V0 / value


_SPRING_PER_PENALTY: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _move_membrane_penalty(sim: Simulation, value: float) -> None:
    contact = sim.contact
    if contact not in _SPRING_PER_PENALTY:  # each node's spring per unit penalty, from the scene's own
        _SPRING_PER_PENALTY[contact] = contact.stiffness / sim.scene.vitelline.penalty
    contact.stiffness = _SPRING_PER_PENALTY[contact] * value


def _always(sim: Simulation) -> str | None:
    return None


def _with_yolk(sim: Simulation) -> str | None:
    return None if sim.yolk is not None else "the scene has no yolk"


def _with_yolk_penalty(sim: Simulation) -> str | None:
    if sim.yolk is None:
        return "the scene has no yolk"
    return None if sim.yolk.compliance > 0 else "yolk.method: lagrange (no penalty)"


def _with_membrane_penalty(sim: Simulation) -> str | None:
    return None if isinstance(sim.contact, PenaltyContact) and sim.membrane is not None else \
        "no penalty membrane (vitelline.method: nullspace, or no membrane)"


def _with_cortex(sim: Simulation) -> str | None:
    return None if sim.scene.material.basal_tension > 0 else "0: the cortex has no term in the forms"


PARAMETERS: dict[str, Parameter] = {}


def _parameter(key: str, applies, move, scale: float = 1.0, in_residual=lambda sim: True) -> None:
    PARAMETERS[key] = Parameter(key, applies, move, scale, in_residual)


for _key in ("active.alpha", "active.rate_ac", "active.rate_el", "active.rate_sum", "active.rate_norm"):
    _parameter(_key, _rates_apply(_key), _rates_move(_key))
_parameter("material.E", _always, _move_E,
           in_residual=lambda sim: bool(sim.forces.acting) or sim.scene.material.basal_tension > 0)
_parameter("material.nu", _always, _move_nu)
_parameter("material.basal_tension", _with_cortex, _move_cortex)
_parameter("yolk.volume_fraction", _with_yolk, _move_volume_fraction, 0.01)  # the paper's f reaches 0.025
_parameter("yolk.penalty", _with_yolk_penalty, _move_yolk_penalty)
_parameter("vitelline.penalty", _with_membrane_penalty, _move_membrane_penalty)
for _name in ("apical_tension", "basal_tension", "lateral_stress"):
    _parameter(f"forces.{_name}.magnitude", _force_applies(_name), _move_force(_name))


_SCENE_KEYS = tuple(PARAMETERS)  # the keys that are not a field's own

# the fields' own parameters: each field's factor and onset are interpolated again at the moved value
# (``ActivationFields.set_field``), the mesh held (a graded mesh is the scene's field's)
FIELD_PARAMETERS = {"half_width": ("sigmoid",), "steepness": ("sigmoid",), "width": ("gaussian",),
                    "axial_from": None, "axial_to": None, "axial_edge": None, "onset_position": None,
                    "onset_speed": None}
"""A field's continuous keys, with the profiles they shape (None: any profile; the axial and onset
keys in 3D only); a table's factors are ``<field>.table.<i>`` (the factor of its i-th pair)."""

FIELD_SECTIONS = {"activation": ("constriction", "elongation", "shortening"),
                  "forces": ("apical_tension", "basal_tension", "lateral_stress")}


def _fields_of(sim: Simulation, section: str):
    """The model's ActivationFields of a scene section (None: the scene has none)."""
    return sim.activation if section == "activation" else sim.forces.fields


def _field_applies(section: str, name: str, what: str, row: int | None = None):
    def applies(sim: Simulation) -> str | None:
        fields = _fields_of(sim, section)
        if fields is None or name not in fields.factor:
            return "the field is uniform (no field in the forms)"
        f = fields.fields[name]
        if row is not None:
            if f.profile != "table" or row >= len(f.table):
                return f"no table row {row}" if f.profile == "table" else f"profile {f.profile}: no table"
            return f"factor {f.table[row][1]:g}: the end of its range (factors >= 0)" if f.table[row][1] == 0 else None
        profiles = FIELD_PARAMETERS[what]
        if profiles is not None and f.profile not in profiles:
            return f"profile {f.profile}: {what} does not shape it"
        dim3 = sim.scene.geometry.dimension == 3
        if what.startswith("onset_") and (not dim3 or name not in fields.onset):
            return "no onset (onset_speed null, or 2D)"
        if what in ("axial_from", "axial_to", "onset_position") and sim.scene.geometry.symmetry == "quarter":
            return (f"the quarter body mirrors z = 0, which moving {what} alone would break (its full runs are of "
                    "the half body: geometry.symmetry half)")
        if what.startswith("axial_"):
            if not dim3 or not (f.axial_from > 0 or f.axial_to < 1):
                return "no axial extent (2D, or the whole trunk)"
            if (what == "axial_from" and f.axial_from == 0) or (what == "axial_to" and f.axial_to == 1):
                return f"{what} = {getattr(f, what):g}: an end of its range (no edge there)"
        return None
    return applies


def _field_move(section: str, name: str, what: str, row: int | None = None):
    def move(sim: Simulation, value: float) -> None:
        fields = _fields_of(sim, section)
        f = fields.fields[name]
        data = f.model_dump()
        if row is None:
            data[what] = value
        else:
            data["table"] = [list(pair) for pair in f.table]
            data["table"][row][1] = value
        fields.set_field(name, type(f).model_validate(data))
    return move


for _section, _names in FIELD_SECTIONS.items():
    for _name in _names:
        for _what in FIELD_PARAMETERS:
            _parameter(f"{_section}.{_name}.{_what}", _field_applies(_section, _name, _what),
                       _field_move(_section, _name, _what))

def parameter(key: str) -> Parameter | None:
    """The parameter of ``key``: a registered one, or a table's factor (``<section>.<field>.table.<i>``)."""
    if key in PARAMETERS:
        return PARAMETERS[key]
    pair = pair_key(key)
    where = pair[0].split(".") if pair else []
    if len(where) == 3 and where[0] in FIELD_SECTIONS and where[1] in FIELD_SECTIONS[where[0]]:
        section, name, row = where[0], where[1], pair[1]
        return Parameter(key, _field_applies(section, name, "table", row), _field_move(section, name, "table", row))
    return None


def _table_keys(sim: Simulation) -> list[str]:
    """The table factors' keys of the model's table fields."""
    out = []
    for section in FIELD_SECTIONS:
        fields = _fields_of(sim, section)
        for name, f in (fields.fields.items() if fields is not None else ()):
            if f.profile == "table":
                out += [f"{section}.{name}.table.{i}" for i in range(len(f.table))]
    return out


def resolve_keys(sim: Simulation, keys: Sequence[str] | None) -> list[str]:
    """The keys to differentiate by: ``keys`` (each checked), or every key that enters this model's
    forms. :class:`SensitivityError` names a key that cannot be, and why."""
    if not keys:
        return [k for k in (*PARAMETERS, *_table_keys(sim)) if parameter(k).applies(sim) is None]
    out = []
    for key in keys:
        if key.startswith("mesh."):
            raise SensitivityError(f"--keys {key}: a key of the discretisation, not of the model: it has no "
                                   "derivative (its effect is the accuracy: docs/accuracy.md)")
        if key.startswith(GEOMETRIC):
            raise SensitivityError(f"--keys {key}: it moves the reference body, which needs a shape derivative "
                                   "(not computed here): differences_of_full_runs gives it (the sensitivity "
                                   "command and a fit take it that way)")
        if parameter(key) is None:
            raise SensitivityError(f"--keys {key}: no sensitivity with respect to it; choose from "
                                   f"{', '.join(_SCENE_KEYS)}, or a field's <activation|forces>.<field>."
                                   f"<{'|'.join(FIELD_PARAMETERS)}> or .table.<i>")
        why = parameter(key).applies(sim)
        if why is not None:
            raise SensitivityError(f"--keys {key}: it does not enter this scene's forms ({why})")
        out.append(key)
    return out


# ----------------------------------------------------------------------- observables
@dataclass
class Sensitive:
    """An observable a sensitivity can be taken of: its value (collective) and its gradient at the
    current state, (dJ/du on this rank's owned displacement dofs, dJ/dlambda per constraint)."""

    name: str
    value: Callable[[Simulation], float]
    gradient: Callable[[Simulation], tuple[np.ndarray, np.ndarray]] | None  # None: a direct one
    applies: Callable[[Simulation], str | None] = lambda sim: None
    default: bool = True  # among a run's sensitivities when none are named
    # no gradient in the state: differentiated along each key's tangent dx/dp instead (one
    # back-solve per key, DIRECT_METHOD), for an observable whose dJ/dx is not assembled
    direct: bool = False


class _GivenSection:
    """A probe whose section is the one given (the observed section's frame is taken from it)."""

    def __init__(self, section: Section):
        self.given = section

    def section(self, s_ref: float, half_length: float, dimension: int) -> Section:
        return self.given


def _shape_of(sim: Simulation, section: Section) -> dict[str, float]:
    """h, g, h/g of a raw apical section (the material line, before the furrow's frame), on this rank alone."""
    probe = _GivenSection(section)
    shim = SimpleNamespace(scene=sim.scene, apical=probe, membrane=sim.membrane)
    return furrow_shape(observed_section(shim, probe), sim.membrane, sim.scene.vitelline.tolerance)


def _section_z(sim: Simulation, z: float | None) -> float:
    """um: the section's plane, ``z`` where given, else the scene's ``output.cross_section_z``."""
    return sim.scene.output.cross_section_z if z is None else float(z)


def _raw_section(sim: Simulation, surface: str = "apical", z: float | None = None) -> Section:
    geo = sim.scene.geometry
    return sim.probe(surface).section(_section_z(sim, z), geo.length / 2, geo.dimension)  # collective


def _line_weights(sim: Simulation, surface: str = "apical", z: float | None = None) -> list[tuple[np.ndarray, float]]:
    """The section as a linear map of the apical positions: x_s(c) = sum over the trunk's axial
    node lines L of w_L x(the node of line L on circumferential line c). Each (nodes of L, w_L) with
    w_L != 0, found by the section of L's indicator (the map is linear, the weights a partition of
    unity); in 2D the section is the whole surface, one line of weight 1."""
    probe, geo = sim.probe(surface), sim.scene.geometry
    if geo.dimension == 2:
        return [(np.arange(len(probe.X)), 1.0)]
    axial = probe.structure[:, 1]
    out = []
    for line in np.unique(axial[axial != NOT_TRUNK]):
        on = axial == line
        indicator = np.zeros((len(probe.X), 3))
        indicator[on, 0] = 1.0
        w = material_section(probe.X, indicator, probe.structure, probe.surface, _section_z(sim, z),
                             geo.length / 2, geo.dimension, probe.degree).x[:, 0]
        if np.any(w != 0):
            out.append((np.flatnonzero(on), float(w[np.argmax(np.abs(w))])))  # one weight per line (Q2's may be < 0)
    return out


def _owned_slice(sim: Simulation, surface: str = "apical") -> tuple[int, int]:
    """Where this rank's owned apical nodes sit in the probe's gathered arrays."""
    sizes = sim.comm.allgather(len(sim.probe(surface).nodes))
    start = int(sum(sizes[: sim.comm.rank]))
    return start, start + sizes[sim.comm.rank]


def _points_that_move(sim: Simulation, raw: Section, of: Callable[[Simulation, Section], float], bs: int) -> list[int]:
    """The section points whose move changes the observable: h and g depend on a few only (the
    midline's, the lips' neighbours). Points are moved in groups, halved where J changes: a group
    whose move leaves J bitwise the same holds none of them (a change that cancels exactly over a
    group is not met with floats), so O(k log n) evaluations find the k of n."""
    x = raw.x
    J0 = of(sim, raw)
    found: list[int] = []
    todo = [np.arange(len(x))]
    while todo:
        group = todo.pop()
        keep = x[group, :bs].copy()
        x[group, :bs] += DISPLACEMENT_STEP * (1.0 + np.arange(len(group)))[:, None] / len(group)
        moved = of(sim, raw) != J0
        x[group, :bs] = keep
        if not moved:
            continue
        if len(group) == 1:
            found.append(int(group[0]))
        else:
            todo.extend([group[: len(group) // 2], group[len(group) // 2:]])
    return sorted(found)


def _furrow_gradient(name: str):
    return _section_gradient(lambda sim, raw: _shape_of(sim, raw)[name])


def _section_gradient(of: Callable[[Simulation, Section], float], surface: str = "apical", z: float | None = None):
    """The gradient of ``of(sim, raw section)``, a function of the deformed ``surface`` section alone
    (at ``z``, default the scene's ``output.cross_section_z``)."""
    def gradient(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
        """dJ/du: a central difference of J in each section point's position (numpy only, the
        same on every rank), then through the section's linear map to the apical nodes."""
        bs = sim.V.dofmap.index_map_bs
        raw = _raw_section(sim, surface, z)
        x = raw.x
        G = np.zeros_like(x)
        for i in _points_that_move(sim, raw, of, bs):
            for c in range(bs):
                keep = x[i, c]
                x[i, c] = keep + DISPLACEMENT_STEP
                plus = of(sim, raw)
                x[i, c] = keep - DISPLACEMENT_STEP
                minus = of(sim, raw)
                x[i, c] = keep
                G[i, c] = (plus - minus) / (2 * DISPLACEMENT_STEP)
        if raw.mirrored:  # a quarter body's section is the mirror image of its own nodes' line
            G[:, 2] *= -1
        point_of = {int(c): i for i, c in enumerate(raw.circ)}
        probe = sim.probe(surface)
        circ = probe.structure[:, 0]
        dU = np.zeros((len(probe.X), 3))
        for nodes, w in _line_weights(sim, surface, z):
            rows = [point_of.get(int(c), -1) for c in circ[nodes]]
            keep = np.array([r >= 0 for r in rows], dtype=bool)
            dU[nodes[keep]] += w * G[np.array(rows)[keep]]
        du = np.zeros(sim.V.dofmap.index_map.size_local * bs)
        start, end = _owned_slice(sim, surface)
        du.reshape(-1, bs)[probe.nodes] = dU[start:end, :bs]
        return du, np.zeros(sim.problem.n_extra)
    return gradient


def _furrow_value(name: str):
    def value(sim: Simulation) -> float:
        return float(_shape_of(sim, _raw_section(sim))[name])
    return value


def _yolk_index(sim: Simulation) -> int:
    return sim.problem.constraints.index(sim.yolk)


def _pressure_value(sim: Simulation) -> float:
    return sim.yolk.pressure(float(sim.yolk.multiplier.value))


def _pressure_gradient(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
    dl = np.zeros(sim.problem.n_extra)
    dl[_yolk_index(sim)] = sim.yolk.pressure(1.0)  # linear in the scaled unknown
    return np.zeros(sim.V.dofmap.index_map.size_local * sim.V.dofmap.index_map_bs), dl


def _total_value(name: str):
    def value(sim: Simulation) -> float:
        return sim.activation_total(name)
    return value


def _reaction_value(sim: Simulation) -> float:
    """pN (2D: per unit depth): the obstacles' reactions on the held apical nodes at the current
    fields, the active set as it is (observables.csv's ``contact_reaction_total``, from the
    residual assembled here: the state is moved along the tangents)."""
    sim.problem.assemble_residual()
    return sim.contact.reaction_total(sim.u, sim.problem.b_u.getArray(readonly=True)) * sim.scene.material.E


def _with_contact(sim: Simulation) -> str | None:
    return None if sim.contact is not None else "no contact (no membrane and no mirror plane's closure)"


def _no_state_gradient(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
    """A function of the parameters alone: dJ/du = 0, dJ/dlambda = 0 (its adjoint is 0, dJ/dp explicit)."""
    return np.zeros(sim.V.dofmap.index_map.size_local * sim.V.dofmap.index_map_bs), np.zeros(sim.problem.n_extra)


SENSITIVE: dict[str, Sensitive] = {
    name: Sensitive(name, _furrow_value(name), _furrow_gradient(name)) for name in ("h", "g", "h_over_g")}
SENSITIVE["yolk_pressure"] = Sensitive("yolk_pressure", _pressure_value, _pressure_gradient, _with_yolk)
SENSITIVE.update({name: Sensitive(name, _total_value(name), _no_state_gradient, default=False)
                  for name in ACTIVATION_TOTALS})
SENSITIVE["contact_reaction_total"] = Sensitive("contact_reaction_total", _reaction_value, None, _with_contact,
                                                default=False, direct=True)
DEFAULT_OBSERVABLES = tuple(name for name, o in SENSITIVE.items() if o.default)
"""What a run's sensitivities take when no observable is named (those of them its model has)."""


_SECTION_DEPTH = re.compile(r"h_(.+)")


def _section_depth(s: float) -> Sensitive:
    """h_<s>: the furrow depth at the material section s of ``output.yolk_sections`` (3D), the
    column observables.csv has, differentiated in its section's points as h is in the scene's."""
    def of(sim: Simulation, raw: Section) -> float:
        return section_depth(sim, raw)

    def value(sim: Simulation) -> float:
        return float(of(sim, _raw_section(sim, "apical", s)))

    return Sensitive(furrow_depth_column(s), value, _section_gradient(of, "apical", s), default=False)


def sensitive(sim: Simulation, name: str) -> Sensitive | None:
    """The observable ``name``: one of ``SENSITIVE``, or a section depth ``h_<s>`` of the scene's
    ``output.yolk_sections`` (3D); None if the model has no such observable."""
    if name in SENSITIVE:
        return SENSITIVE[name]
    m = _SECTION_DEPTH.fullmatch(name)
    if m and sim.scene.geometry.dimension == 3:
        s = next((s for s in sim.scene.output.yolk_sections if furrow_depth_column(s) == name), None)
        if s is not None:
            return _section_depth(s)
    return None


def observable_value(sim: Simulation, name: str) -> float:
    """The observable ``name`` (:func:`sensitive`) at the model's current state (collective)."""
    return sensitive(sim, name).value(sim)
assert tuple(SENSITIVE) == SENSITIVE_OBSERVABLES  # the names a fit file is checked against without the solver


def resolve_observables(sim: Simulation, names: Sequence[str] | None) -> list[str]:
    """The observables to differentiate: ``names`` (each checked; closure_tau, the run's, among
    them), or every step's observable this model has."""
    if not names:
        return [n for n, o in SENSITIVE.items() if o.default and o.applies(sim) is None]
    for name in names:
        if name == CLOSURE_TAU:
            why = _closure_refused(sim)
            if why is not None:
                raise SensitivityError(f"observable {name}: {why}")
            continue
        if sensitive(sim, name) is None:
            depths = ([furrow_depth_column(s) for s in sim.scene.output.yolk_sections]
                      if sim.scene.geometry.dimension == 3 else [])
            raise SensitivityError(f"observable {name}: no sensitivity of it; choose from "
                                   f"{', '.join([*SENSITIVE, *depths, CLOSURE_TAU])}"
                                   + ("" if depths or sim.scene.geometry.dimension == 2 else
                                      " (h_<s>: the depth at a section of output.yolk_sections, none here)"))
        why = sensitive(sim, name).applies(sim)
        if why is not None:
            raise SensitivityError(f"observable {name}: {why}")
    return list(names)


# ----------------------------------------------------------------------- the adjoint
@dataclass
class Timings:
    """s: the parts of one sensitivity computation (for bench/sensitivity.py)."""

    linearise: float = 0.0       # the bordered matrix assembled and factorised at the state
    residual_steps: float = 0.0  # dF/dp of every key (central differences of the residual)
    # per observable: dJ/dx and its back-solve (a direct one: every key's tangent and its two values)
    adjoint: dict[str, float] = field(default_factory=dict)
    checks: float = 0.0          # the differentiability checks (tangents and perturbed residuals)


def _residual_at(sim: Simulation) -> np.ndarray:
    """F at the problem's Newton vector x and the model's current parameters (local array copy)."""
    problem = sim.problem
    problem.snes_residual(None, problem.x, problem.F)
    return problem.F.getArray(readonly=True).copy()


def residual_derivative(sim: Simulation, key: str) -> np.ndarray:
    """dF/dp of ``key`` at the problem's x: a central difference of the assembled residual (local array)."""
    if not parameter(key).in_residual(sim):
        return np.zeros(sim.problem.F.getLocalSize())
    p0 = float(_scene_value(sim.scene, key))
    h = parameter(key).step(p0, RESIDUAL_STEP)
    move = parameter(key).move
    try:
        move(sim, p0 + h)
        plus = _residual_at(sim)
        move(sim, p0 - h)
        minus = _residual_at(sim)
    finally:
        move(sim, p0)
    return (plus - minus) / (2 * h)


def _linearised(sim: Simulation, keys: Sequence[str], timings: Timings | None = None) -> dict[str, np.ndarray]:
    """The adjoint's two ingredients at the model's converged state (collective): the bordered
    matrix assembled and factorised there (Newton's last factorisation is of the iterate before
    it), and dF/dp of every key; the reduction's last residual then put back at the scene's
    parameters. ``timings`` gets the two parts' times."""
    t0 = time.perf_counter()
    sim.problem.linearise()
    t1 = time.perf_counter()
    dF = {key: residual_derivative(sim, key) for key in keys}
    _residual_at(sim)
    if timings is not None:
        timings.linearise, timings.residual_steps = t1 - t0, time.perf_counter() - t1
    return dF


def _explicit(sim: Simulation, key: str, observable: Sensitive) -> float:
    """dJ/dp at fixed state (the yolk pressure's unit E; 0 for the furrow's shape)."""
    p0 = float(_scene_value(sim.scene, key))
    h = parameter(key).step(p0, RESIDUAL_STEP)
    move = parameter(key).move
    try:
        move(sim, p0 + h)
        plus = observable.value(sim)
        move(sim, p0 - h)
        minus = observable.value(sim)
    finally:
        move(sim, p0)
    return (plus - minus) / (2 * h)


def _dot(sim: Simulation, a: np.ndarray, b: np.ndarray) -> float:
    return sim.comm.allreduce(float(np.dot(a, b)))


def sensitivities(sim: Simulation, keys: Sequence[str] | None = None, observables: Sequence[str] | None = None,
                  step_notes: Sequence[str] = (), check: bool = True) -> tuple[list[dict[str, Any]], Timings]:
    """The rows of ``sensitivities.csv`` at the model's current state, which must be converged
    (collective): every observable of ``observables`` (default: all the model has) by every key of
    ``keys`` (default: every key that enters its forms). ``step_notes`` (why the step itself is not
    differentiable: the closure step, a located limit) mark every row; ``check`` runs the per-key
    differentiability checks (the contact's active set and the observable's kinks, CHECK_STEP)."""
    keys = resolve_keys(sim, keys)
    names = resolve_observables(sim, observables)
    if CLOSURE_TAU in names:
        raise SensitivityError(f"{CLOSURE_TAU} is the run's, not a step's: closure_sensitivities at the open end of "
                               "its bracket, or sensitivity() of the run's folder")
    problem = sim.problem
    timings = Timings()
    dF = _linearised(sim, keys, timings)
    values = {name: sensitive(sim, name).value(sim) for name in names}
    derivatives: dict[str, dict[str, float]] = {}
    direct = [name for name in names if sensitive(sim, name).direct]
    adjoint = problem.x.duplicate()
    try:
        for name in names:
            if name in direct:
                continue
            t0 = time.perf_counter()
            obs = sensitive(sim, name)
            rhs = problem.newton_vector(*obs.gradient(sim))
            try:
                problem.back_solve(rhs, adjoint)
            finally:
                rhs.destroy()
            a = adjoint.getArray(readonly=True).copy()
            timings.adjoint[name] = time.perf_counter() - t0
            derivatives[name] = {key: _explicit(sim, key, obs) - _dot(sim, a, dF[key]) for key in keys}
    finally:
        adjoint.destroy()
    # after the adjoints, which use the state's own factorised operator as linearise left it
    if direct:
        t0 = time.perf_counter()
        for key in keys:
            _, along = _check_key(sim, key, dF[key], direct, DIRECT_STEP)
            for name, (plus, minus, step) in along.items():
                derivatives.setdefault(name, {})[key] = (plus - minus) / (2 * step)
            if not along:  # p +- the step leaves the key's range
                for name in direct:
                    derivatives.setdefault(name, {})[key] = math.nan
        _residual_at(sim)
        timings.adjoint.update(dict.fromkeys(direct, time.perf_counter() - t0))
    t0 = time.perf_counter()
    notes = {key: [] for key in keys}
    kinked: dict[tuple[str, str], str] = {}
    if check:
        for key in keys:
            flips, moved = _check_key(sim, key, dF[key], names)
            if flips:
                notes[key].append(flips)
            for name, (plus, minus, step) in moved.items():
                linear = (plus - minus) / (2 * step)
                exact = derivatives[name][key]
                # a kink changes the slope by O(1) within the step; the floor is J's own round-off
                # over the step (the membrane's projection, a back-solve through penalty springs)
                if abs(linear - exact) > 1e-3 * abs(exact) + KINK_FLOOR * abs(values[name]) / step + 1e-12:
                    kinked[(name, key)] = (f"{name} kinks within p (1 +- {CHECK_STEP:g}): the linearised difference "
                                           f"{linear:.6g} against {exact:.6g}")
    timings.checks = time.perf_counter() - t0
    shape = _shape_of(sim, _raw_section(sim)) if set(names) & {"h", "g", "h_over_g"} else {}
    no_furrow = bool(shape) and (shape["h"] <= 0 or shape["g"] <= 0)
    rows = []
    for name in names:
        J = values[name]
        for key in keys:
            p = float(_scene_value(sim.scene, key))
            d = derivatives[name][key]
            why = list(step_notes) + notes[key] + ([kinked[(name, key)]] if (name, key) in kinked else [])
            if no_furrow and name in ("h", "g", "h_over_g"):
                why.append("no furrow at this step (h = 0 or g = 0 is a clamp)")
            elif name not in SENSITIVE and J <= 0:  # a section's depth
                why.append(f"no furrow at this section ({name} = 0 is a clamp)")
            if not math.isfinite(d) and not why:
                why.append(f"p +- {DIRECT_STEP:g} |p| leaves the key's range")
            rows.append({"observable": name, "key": key, "value": p, "dJ_dp": d,
                         "normalised": p / J * d + 0.0 if J != 0 else math.nan,
                         "method": DIRECT_METHOD if name in direct else METHOD,
                         "differentiable": not why, "observable_value": J, "note": "; ".join(why)})
    return rows, timings


def _check_key(sim: Simulation, key: str, dF: np.ndarray, names: Sequence[str],
               relative: float | None = None) -> tuple[str, dict]:
    """The state moved along its tangent dx/dp = -J^-1 dF/dp by +- ``relative`` (CHECK_STEP) of p
    (and p with it): whether the contact's active set would change there (a note, '' if not), and
    each observable's values at both ends with the step (the caller compares their difference with
    the adjoint's)."""
    problem = sim.problem
    p0 = float(_scene_value(sim.scene, key))
    relative = CHECK_STEP if relative is None else relative
    h = parameter(key).step(p0, relative)
    move = parameter(key).move
    try:
        for end in (p0 + h, p0 - h):
            move(sim, end)
    except ValueError as err:  # a material's or the scene's range (nu < 0.5, a positive rate)
        move(sim, p0)
        return f"p +- {relative:.3g} |p| leaves the key's range ({err})", {}
    finally:
        move(sim, p0)
    rhs, tangent = problem.x.duplicate(), problem.x.duplicate()
    problem.read_fields(problem.x)
    x0 = problem.x.getArray(readonly=True).copy()
    state = SolverState.save(problem, sim.tau)
    changes = sim.contact.changes_in_step if sim.contact is not None else 0  # the step's own count, kept
    flips, values = [], {name: [] for name in names}
    try:
        rhs.getArray()[:] = dF
        problem.back_solve(rhs, tangent)  # -dx/dp
        t = tangent.getArray(readonly=True).copy()
        for sign in (1.0, -1.0):
            problem.x.getArray()[:] = x0 - sign * h * t
            problem.write_fields(problem.x)
            move(sim, p0 + sign * h)
            for name in names:
                values[name].append(sensitive(sim, name).value(sim))
            if sim.contact is not None:
                problem.assemble_residual()
                sim.contact.changes_in_step = 0
                report = sim.contact.update_active_set(sim.u, problem.b_u.getArray(readonly=True))
                changed = report.changes if not isinstance(sim.contact, PenaltyContact) else sim.contact.changes_in_step
                if changed:
                    flips.append(f"{changed} contact status{'es' if changed > 1 else ''} flip at p {'+' if sign > 0 else '-'}"
                                 f" {relative:.3g} |p|")
            state.restore(problem)
            problem.read_fields(problem.x)  # the contact's frames at the state again (the same T)
            move(sim, p0)
    finally:
        move(sim, p0)
        state.restore(problem)
        problem.read_fields(problem.x)
        if sim.contact is not None:
            sim.contact.changes_in_step = changes
        rhs.destroy()
        tangent.destroy()
    return "; ".join(flips), {name: (v[0], v[1], h) for name, v in values.items()}


# ----------------------------------------------------------------------- the closure tau
CLOSURE_METHOD = ("adjoint of the closure gap c (the flanks' least distance from the plane midway between them, "
                  "less where they count as closed) at the open end "
                  "of the closure bracket, dtau*/dp = -(dc/dp) / (dc/dtau); dR/dp, dR/dtau: central differences of "
                  "the residual at fixed u")
"""The ``method`` of a closure_tau row; its ``note`` says where the state is (:func:`closure_sensitivities`)."""

OBSERVABLES = (*SENSITIVE, CLOSURE_TAU)
"""The observables ``sensitivity`` takes by these names: the step's (``SENSITIVE``) and the run's
closure tau; a 3D body's section depths ``h_<s>`` besides, which are the scene's (:func:`sensitive`)."""


@dataclass(frozen=True)
class ClosureBracket:
    """Where a run's flanks first met: the located closure tau, the bracket [open, closed] it was
    located in (the bisection's, or the closure step's own without one) and the closure step."""

    located: float
    open: float
    closed: float
    step: int

    @property
    def bound(self) -> float:
        """The most the located closure tau is off the flanks' meeting, which is inside the bracket:
        half of it for a bisection's middle, all of it for the closure step's own tau."""
        return max(self.located - self.open, self.closed - self.located)


def closure_bracket(record: dict[str, Any], rows: Sequence[dict[str, Any]]) -> ClosureBracket | None:
    """The run's closure bracket from its record and observables' rows (None: the run did not close)."""
    step = next((i + 1 for i, r in enumerate(rows) if float(r.get("furrow_closed", 0.0)) == 1.0), None)
    if step is None:
        return None
    closed = float(rows[step - 1]["tau"])
    bisection = record.get("closure_bisection")
    if bisection:
        lo, hi = (float(t) for t in bisection["bracket"])
        return ClosureBracket(float(bisection["closure_tau"]), lo, hi, step)
    opened = float(rows[step - 2]["tau"]) if step > 1 else 0.0
    return ClosureBracket(closed, opened, closed, step)


def _closure_gap(sim: Simulation, raw: Section) -> float:
    """um: the closure gap less the gap at which the flanks count as closed (``closed_below``):
    the function whose zero is the closure, on a mirror plane as between a full body's flanks."""
    probe = _GivenSection(raw)
    shim = SimpleNamespace(scene=sim.scene, apical=probe, membrane=sim.membrane)
    gap = closure_gap(observed_section(shim, probe), sim.membrane, sim.scene.vitelline.tolerance)[0]
    return gap - closed_below(closure_reach(sim))


def _closure_refused(sim: Simulation) -> str | None:
    geo = sim.scene.geometry
    if geo.dimension == 3 and geo.symmetry == "full":
        return ("a full 3D body's flanks close on each other's surface (model.furrow), whose nodes the "
                "section's gradient does not follow (not differentiated)")
    return None


def _residual_tau_derivative(sim: Simulation) -> np.ndarray:
    """dF/dtau at the problem's x: a central difference of the assembled residual in the load."""
    tau = sim.tau
    h = RESIDUAL_STEP * max(abs(tau), 1.0)
    try:
        sim.apply_tau(tau + h)
        plus = _residual_at(sim)
        sim.apply_tau(tau - h)
        minus = _residual_at(sim)
    finally:
        sim.apply_tau(tau)
    return (plus - minus) / (2 * h)


def not_closed_rows(keys: Sequence[str], values: dict[str, float], tau_end: float) -> list[dict[str, Any]]:
    """closure_tau's rows of a run whose flanks never met: no number, and why."""
    return [{"observable": CLOSURE_TAU, "key": key, "value": values[key], "dJ_dp": math.nan, "normalised": math.nan,
             "method": CLOSURE_METHOD, "differentiable": False, "observable_value": math.nan,
             "note": f"not closed (the flanks never met up to tau = {tau_end:.6g})"} for key in keys]


def closure_sensitivities(sim: Simulation, keys: Sequence[str], bracket: ClosureBracket,
                          check: bool = True) -> tuple[list[dict[str, Any]], float]:
    """closure_tau's rows (collective) at the model's current state, which must be the converged
    state at ``bracket.open``, where the flanks are still apart and the map is smooth, and the tau
    where the gap's linearisation there meets 0 (NaN without one): a smooth estimate of the
    meeting, where the located closure_tau moves in steps of the locator's resolution.

    The closure tau solves c(x(tau, p), p) = 0, c the flanks' least distance from the plane midway
    between them (a half body's mirror plane) less where they count as closed
    (``model.furrow.closure_gap``), so dtau*/dp = -(dc/dp) / (dc/dtau), each the total derivative
    at fixed tau: dc/dp = -a . dF/dp and dc/dtau = -a . dF/dtau with K a = dc/dx (c has no explicit
    p or tau), one back-solve for every key. Evaluated a bracket's width at most below the located
    tau, so the answer is the slope there, not at the meeting: the note says how far, and where c's
    linear extrapolation meets 0. ``check``: the contact statuses along each key's tangent, as for
    the step's observables (c's own kinks, the nearest flank point changing, are not checked)."""
    keys = resolve_keys(sim, keys)
    problem = sim.problem
    dF = _linearised(sim, keys)
    dF_tau = _residual_tau_derivative(sim)
    _residual_at(sim)
    raw = _raw_section(sim)
    c = _closure_gap(sim, raw)
    why = [w for w in (_closure_refused(sim),) if w]
    if not math.isfinite(c) or c <= 0:
        why.append(f"the state at tau = {bracket.open:.6g} has no open flanks (gap {c:.3g} um)")
    derivatives, dc_dtau = {key: math.nan for key in keys}, math.nan
    if not why:
        rhs = problem.newton_vector(*_section_gradient(_closure_gap)(sim))
        adjoint = problem.x.duplicate()
        try:
            problem.back_solve(rhs, adjoint)
            a = adjoint.getArray(readonly=True).copy()
        finally:
            rhs.destroy()
            adjoint.destroy()
        dc_dtau = -_dot(sim, a, dF_tau)
        if dc_dtau >= 0:
            why.append(f"the gap does not close along the load path here (dc/dtau = {dc_dtau:.3g} um)")
        else:
            derivatives = {key: _dot(sim, a, dF[key]) / dc_dtau for key in keys}  # -(dc/dp) / (dc/dtau)
    where = (f"at tau = {bracket.open:.8g}, the open end of the closure bracket, {bracket.located - bracket.open:.3g} "
             f"below the located closure_tau {bracket.located:.8g} (itself within +- {bracket.bound:.3g} of the "
             f"flanks' meeting); gap {c:.4g} um")
    meeting = bracket.open - c / dc_dtau if math.isfinite(dc_dtau) and dc_dtau < 0 else math.nan
    if math.isfinite(meeting):
        where += f", its linear extrapolation 0 at tau = {meeting:.8g}"
    rows = []
    for key in keys:
        notes = list(why)
        if check and not why and derivatives[key] != 0:
            # a step that moves the closure tau by at most half the state's distance from it: the
            # flanks' own catch on the plane is the closure, not a flip of the open-side map
            p = float(_scene_value(sim.scene, key))
            scale = abs(p) if p != 0 else parameter(key).scale
            tau_room = 0.5 * (-c / dc_dtau)
            relative = min(CHECK_STEP, tau_room / (abs(derivatives[key]) * scale))
            flips, _ = _check_key(sim, key, dF[key], [], relative)
            if flips:
                notes.append(flips)
        p, d = float(_scene_value(sim.scene, key)), derivatives[key]
        rows.append({"observable": CLOSURE_TAU, "key": key, "value": p, "dJ_dp": d,
                     "normalised": p / bracket.located * d + 0.0, "method": CLOSURE_METHOD,
                     "differentiable": not notes, "observable_value": bracket.located,
                     "note": "; ".join([*notes, where])})
    return rows, meeting


# ----------------------------------------------------------------------- a measured outline
def outline_distances(points: np.ndarray, section: Section, mirrored_body: bool) -> np.ndarray:
    """Each point's distance (um) from the polyline of the section (its x, y in the section's
    plane, in the section's order). A half or quarter body's section is its own side of the
    ventral midline x = 0: a point on the other side is compared by its mirror image."""
    q = np.asarray(points, dtype=float)[:, :2].copy()
    if mirrored_body:
        q[:, 0] = np.abs(q[:, 0])
    c = section.x[:, :2]
    a, b = c[:-1], c[1:]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("kij,ij->ki", q[:, None, :] - a[None], ab) / length2, 0.0, 1.0)
    foot = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(q[:, None, :] - foot, axis=-1), axis=1)


def outline_section(sim: Simulation, surface: str = "apical", z: float | None = None) -> np.ndarray:
    """The deformed ``surface`` section's points (n, 2: x, y in um, in its order; collective), as
    :func:`outline_distances` measures a target against; a 3D body's at ``z`` (um from the
    posterior pole; default the scene's ``output.cross_section_z``)."""
    return _raw_section(sim, surface, z).x[:, :2].copy()


def outline_sensitivities(sim: Simulation, points: np.ndarray, surface: str = "apical",
                          keys: Sequence[str] | None = None,
                          z: float | None = None) -> tuple[np.ndarray, list[dict[str, float]] | None]:
    """At the model's current (converged) state, collective: each target point's distance from the
    deformed ``surface`` section (:func:`outline_distances`) and, with ``keys``, its derivative in
    each key by the adjoint: one right-hand side per point, all through the factorisation at once
    (``EquilibriumProblem.back_solve_columns``). A distance's gradient in the section's points is
    the central difference of the distance (it moves with the foot's segment's two ends), taken
    through the section's linear map to the nodes, as h's is. Where a point's foot is a vertex of
    the polyline the distance kinks (not checked). ``z``: a 3D body's section there (um from the
    posterior pole; default the scene's ``output.cross_section_z``)."""
    mirrored = sim.scene.geometry.symmetry != "full"
    values = outline_distances(points, _raw_section(sim, surface, z), mirrored)
    if keys is None:
        return values, None
    keys = resolve_keys(sim, keys)
    problem = sim.problem
    dF = _linearised(sim, keys)
    n = problem.n_owned
    columns = np.zeros((n, len(values)))
    for k in range(len(values)):
        of = _section_gradient(lambda _, raw, k=k: float(outline_distances(points[k:k + 1], raw, mirrored)[0]),
                               surface, z)
        vec = problem.newton_vector(*of(sim))
        try:
            columns[:, k] = vec.getArray(readonly=True)[:n]
        finally:
            vec.destroy()
    zu, zl = problem.back_solve_columns(columns)
    rank0 = sim.comm.rank == 0
    derivatives = []
    for k in range(len(values)):
        a = np.concatenate([zu[:, k], zl[:, k] if rank0 else []])
        derivatives.append({key: -_dot(sim, a, dF[key]) for key in keys})
    return values, derivatives


# ----------------------------------------------------------------------- a run's folder
@dataclass
class SensitivityResult:
    """What :func:`sensitivity` returns: the rows written, the step and its tau, the file, the timings."""

    rows: list[dict[str, Any]]
    step: int
    tau: float
    path: Path
    timings: Timings
    newton: float  # s: the re-converging solve at the state (its iterations are ``iterations``)
    iterations: int


def _step_notes(record: dict[str, Any], rows: list[dict[str, Any]], step: int) -> list[str]:
    """Why the step itself is not differentiable: the closure step, the last step before a located limit."""
    notes = []
    closed = [float(r.get("furrow_closed", 0.0)) == 1.0 for r in rows[:step]]
    if closed and closed[-1] and (len(closed) == 1 or not closed[-2]):
        notes.append("the closure step (the flanks first meet within it: closure_tau is a located switch)")
    if record.get("status") == STOPPED and step == len(record.get("steps", rows)):
        notes.append(f"the last step before a located limit of the model ({record.get('limit', 'stopped')})")
    return notes


def _read_folder(folder: Path, comm) -> tuple[dict[str, Any], ckpt.Checkpoint]:
    record = read_on_rank0(comm, lambda: read_record(folder), RecordError, SensitivityError)
    try:
        point = ckpt.load(folder, comm)
    except ckpt.CheckpointError as err:
        raise SensitivityError(f"{folder}: no state to take sensitivities at: {err}") from None
    return record, point


def _to_step(sim: Simulation, step: int) -> float:
    """Step the scene from tau = 0 to its ``step``-th converged step (the checkpoint keeps the last
    one only): the same load steps and cuts as the run, on this machine. Its tau."""
    reached = []

    def on_step(tau, rec):
        reached.append(tau)
        if len(reached) == step:
            raise StopStepping

    sim.stepper(on_step=on_step).run()
    if len(reached) != step:
        raise SensitivityError(f"step {step}: the scene converged {len(reached)} steps when stepped again")
    return reached[-1]


def geometric_keys(scene: Scene, keys: Sequence[str] | None) -> list[str]:
    """The keys of ``keys`` that move the reference body (``geometry.*``), each checked: a number of
    the scene's (:class:`SensitivityError` for a discretisation key, ``mesh.*``, or one that is not)."""
    out = []
    for key in keys or ():
        if not key.startswith(GEOMETRIC):
            continue
        if key.startswith("mesh."):
            raise SensitivityError(f"--keys {key}: a key of the discretisation, not of the model: it has no "
                                   "derivative (its effect is the accuracy: docs/accuracy.md)")
        section = schema_section(key.split(".")[:-1])
        spec = section.model_fields.get(key.split(".")[-1]) if section is not None else None
        if spec is None:
            raise SensitivityError(f"--keys {key}: unknown key")
        value = get_key(scene.to_dict(), key)
        if spec.annotation is not float or not math.isfinite(value):
            raise SensitivityError(f"--keys {key}: {value!r} is no continuous value (a real number): no derivative")
        out.append(key)
    return out


def _observed_at(scene: Scene, wanted: dict[float, Sequence[str]], comm) -> tuple[dict[float, dict[str, float]], str]:
    """The observables ``wanted`` (tau -> names) of one full run of ``scene``, at its converged steps
    at those taus (a step ends at each: ``load.stops``; the run stops after the last), and why not
    all of them ("" when it got there)."""
    taus = sorted(wanted)
    data = scene.to_dict()
    data["load"]["stops"] = sorted({*scene.load.stops, *(t for t in taus if t < scene.load.tau_end * (1 - 1e-12))})
    sim = Simulation(parse_scene(data), comm)
    reached: list[float] = []
    out: dict[float, dict[str, float]] = {}

    def on_step(t, rec):
        reached.append(t)
        at = next((w for w in taus if abs(t - w) <= 1e-9 * max(w, 1.0)), None)
        if at is not None:
            out[at] = {name: observable_value(sim, name) for name in wanted[at]}
        if t >= taus[-1] * (1 - 1e-12):
            raise StopStepping

    try:
        sim.stepper(on_step=on_step).run()
        if len(out) < len(taus):
            return out, f"ended at tau {reached[-1] if reached else 0.0:.6g}, before the step's {taus[-1]:.6g}"
        return out, ""
    finally:
        sim.destroy()


def differences_of_full_runs(scene: Scene, keys: Sequence[str], wanted: dict[float, Sequence[str]],
                             values: dict[tuple[float, str], float], step_notes: Sequence[str] = (),
                             comm: MPI.Comm = MPI.COMM_WORLD) -> list[dict[str, Any]]:
    """The rows of geometric ``keys`` (:func:`geometric_keys`) of the observables ``wanted`` (tau ->
    names) at the steps at those taus, whose values are ``values`` ((tau, name) -> J): the central
    difference of two full runs of ``scene`` per key (every tau in each), with the key at
    p (1 +- ``FULL_RUN_STEP``), stepped from tau = 0 as the run was (collective). Not differentiable
    where the two one-sided differences disagree (a kink: the mesh changing its cells, a contact
    status) or a run does not reach the tau. Each row has its ``tau``."""
    rows = []
    for key in keys:
        p = float(get_key(scene.to_dict(), key))
        h = FULL_RUN_STEP * (abs(p) or 1.0)
        ends, why = [], list(step_notes)
        for v in (p + h, p - h):
            data = scene.to_dict()
            set_key(data, key, v)
            try:
                moved = parse_scene(data)
            except ConfigError as err:  # the schema's range (an angle >= 0, ...): no run there
                why.append(f"p +- {FULL_RUN_STEP:g} |p| leaves the key's range ({str(err).splitlines()[0]})")
                break
            logger.info("sensitivity: %s = %.9g, a full run to tau %.6g (no shape derivative)", key, v, max(wanted))
            got, short = _observed_at(moved, wanted, comm)
            ends.append(got)
            if short:
                why.append(f"the run at {key} = {v:.9g} {short}")
        for tau, names in wanted.items():
            for name in names:
                J = values[(tau, name)]
                note = list(why)
                if len(ends) == 2 and all(tau in e for e in ends):
                    plus, minus = ends[0][tau][name], ends[1][tau][name]
                    d = (plus - minus) / (2 * h)
                    ahead, behind = (plus - J) / h, (J - minus) / h
                    if abs(ahead - behind) > 0.05 * max(abs(ahead), abs(behind)) + 2 * RUN_NOISE * abs(J) / h:
                        note.append(f"{name} kinks within p (1 +- {FULL_RUN_STEP:g}): the one-sided differences "
                                    f"{ahead:.6g} and {behind:.6g}")
                else:
                    d = math.nan
                rows.append({"observable": name, "key": key, "value": p, "dJ_dp": d, "tau": tau,
                             "normalised": p / J * d + 0.0 if J != 0 and math.isfinite(d) else math.nan,
                             "method": FULL_RUN_METHOD, "differentiable": not note, "observable_value": J,
                             "note": "; ".join(note)})
    return rows


def sensitivity(folder: str | Path, keys: Sequence[str] | None = None, step: int | None = None,
                observables: Sequence[str] | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
                write: bool = True) -> SensitivityResult:
    """The sensitivities of the run in ``folder`` at its last converged step (``step``: any earlier
    one, 1-based as observables.csv's ``step``), written to ``folder/sensitivities.csv`` (collective).

    The model is rebuilt from run.json's scene and put at the checkpoint's state (an earlier step is
    stepped to again from tau = 0), then converged once more at it (no Newton iteration where the
    state is converged), so that the adjoint is of the state's own matrix. ``closure_tau`` (by
    default where the run closed) is taken at the open end of its closure bracket instead, the
    scene stepped again to it (:func:`closure_sensitivities`); asked for in a run that did not close,
    its rows say so. Raises
    :class:`SensitivityError` (bad input) for a folder without a record or a checkpoint, a step it
    has not, or a key or observable that cannot be differentiated."""
    folder = Path(folder)
    record, point = _read_folder(folder, comm)
    scene = parse_scene(record["scene"])
    last = point.step
    step = last if step is None else int(step)
    if not 1 <= step <= last:
        raise SensitivityError(f"--step {step}: the run's checkpoint is at step {last} (steps 1 to {last} may be asked for)")
    geometric = geometric_keys(scene, keys)
    sim = Simulation(scene, comm)
    try:
        rest = [k for k in keys or () if k not in geometric]
        keys = resolve_keys(sim, rest) if rest or not keys else []
        closed = closure_bracket(record, point.rows) is not None  # by default closure_tau where the run closed
        names = resolve_observables(sim, observables) + ([CLOSURE_TAU] if not observables and closed and
                                                         _closure_refused(sim) is None else [])
        on_step = [n for n in names if n != CLOSURE_TAU]
        rows, timings, newton, iterations, tau = [], Timings(), 0.0, 0, point.tau
        if on_step:
            if step == last:
                ckpt.restore(point, sim)
            else:
                tau = _to_step(sim, step)
            t0 = time.perf_counter()
            rec = sim.solve_step()
            newton, iterations = time.perf_counter() - t0, rec.iterations
            if not rec.converged:
                raise SensitivityError(f"{folder}: the state at step {step} (tau = {tau:.6g}) does not converge again")
            if keys:
                rows, timings = sensitivities(sim, keys, on_step, _step_notes(record, point.rows, step))
            observed = {name: observable_value(sim, name) for name in on_step}
        values = {key: float(_scene_value(scene, key)) for key in keys}
    finally:
        sim.destroy()
    if on_step and geometric:
        rows += differences_of_full_runs(scene, geometric, {tau: on_step}, {(tau, n): v for n, v in observed.items()},
                                         _step_notes(record, point.rows, step), comm)
    for row in rows:
        row["step"], row["tau"] = step, tau
    if CLOSURE_TAU in names:
        if keys:
            rows += _closure_of_folder(folder, scene, record, point, keys, values, comm)
        rows += [{"observable": CLOSURE_TAU, "key": key, "value": float(get_key(scene.to_dict(), key)),
                  "dJ_dp": math.nan, "normalised": math.nan, "method": FULL_RUN_METHOD, "differentiable": False,
                  "observable_value": math.nan, "step": point.step, "tau": point.tau,
                  "note": "not computed: a difference of full runs would difference the closure's location "
                          "(load.closure_tolerance), not its derivative"} for key in geometric]
    path = folder / SENSITIVITIES_CSV
    if write and comm.rank == 0:
        write_csv(path, rows)
    comm.barrier()
    logger.debug("sensitivities of %d observables by %d keys at step %d (tau = %.6g) -> %s",
                len({r["observable"] for r in rows}), len({r["key"] for r in rows}), step, tau, path)
    return SensitivityResult(rows, step, tau, path, timings, newton, iterations)


def _closure_of_folder(folder: Path, scene: Scene, record: dict[str, Any], point: ckpt.Checkpoint,
                       keys: list[str], values: dict[str, float], comm) -> list[dict[str, Any]]:
    """closure_tau's rows of a finished run: the scene stepped again to the step before the flanks
    met, then solved at the open end of the closure bracket (the checkpoint keeps the last state
    only); "not closed" rows where they never met."""
    bracket = closure_bracket(record, point.rows)
    if bracket is None:
        rows = not_closed_rows(keys, values, point.tau)
        for row in rows:
            row["step"], row["tau"] = point.step, point.tau
        return rows
    sim = Simulation(scene, comm)
    try:
        if bracket.step > 1:
            _to_step(sim, bracket.step - 1)
        sim.apply_tau(bracket.open)
        rec = sim.solve_step()
        if not rec.converged:
            raise SensitivityError(f"{folder}: the state at the open end of the closure bracket (tau = "
                                   f"{bracket.open:.6g}) does not converge")
        rows, _ = closure_sensitivities(sim, keys, bracket)
    finally:
        sim.destroy()
    for row in rows:
        row["step"], row["tau"] = bracket.step, bracket.open
    return rows


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """``sensitivities.csv``: one row per observable and key, in ``SENSITIVITY_COLUMNS``' order."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(SENSITIVITY_COLUMNS))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
