"""Observables: the numbers recorded per converged load step, and the observer that records them.

Owns the registry of observables (``OBSERVABLES``: column name -> :class:`Observable`, a
function of the observed step, in column order) and :class:`StepObservables`, the step
observer that owns what the observables keep: the tau of the step, the per-step cache (the
section, the yolk volume, the contact counts are computed once for all the columns that use
them) and the run state that lasts across steps (the closure tau; a checkpoint keeps it).
Every value is computed collectively, so all ranks hold the same numbers; adding one is one
function and one ``@observable`` line.

The names of the section columns and the rule of ``closure_tau`` are ``columns``' (standard
library only, so that a finished run's readers share them without the solver). The
definitions of h, g, closure and the cavity are ``model.furrow``'s; the sections are
``model.sections``' (built from the mesh's structured node indices, the one definition the
figures use too). ``closure_tau`` is the tau of the first converged step with
``furrow_closed`` = 1 (NaN before), which ``closure.ClosureLocator`` then locates inside that
step; ``cavity_area`` the area the closed flanks enclose (with the mirror plane in a half body).
What this module gives ``model.furrow`` from the model: the observed section in the furrow's frame
(:func:`observed_section`, :func:`furrow_frame`), how close a full body's flanks count as closed
(:func:`closure_reach`, the apical self-contact's reach) and a 3D full body's apical surface in
that frame (:func:`flank_surface`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from mpi4py import MPI

from ..model.furrow import FlankSurface, furrow_shape
from ..model.geometry import turned, ventral_angle
from ..model.sections import Folds, Section, closed_order, enclosed_area, folds, segment_crossings
from ..model.simulation import Simulation
from ..solver.bordered import StepRecord
from .checks import self_penetration_bound
from .columns import CLOSURE_TAU, NEGATIVE_DIRECTIONS, first_closure, furrow_depth_column, section_z_column, yolk_area_column
from .columns import yolk_section_labels as yolk_section_labels  # re-exported: its home before ``columns``


@dataclass
class ObservedStep:
    """What an observable sees of one converged step: the model, tau, the solve, a cache and
    the run state (what lasts across steps; the observer's, see :class:`StepObservables`)."""

    sim: Simulation
    tau: float
    record: StepRecord
    state: dict[str, float] = field(default_factory=dict)
    _cache: dict[str, Any] = field(default_factory=dict)

    def cached(self, key: str, fn: Callable[[Simulation], Any]) -> Any:
        """``fn(sim)``, computed once per step for every column that asks for ``key``."""
        if key not in self._cache:
            self._cache[key] = fn(self.sim)
        return self._cache[key]


class Observable(Protocol):
    """One column of observables.csv: a number of the observed step (collective: the same on every rank)."""

    def __call__(self, step: ObservedStep) -> float: ...


OBSERVABLES: dict[str, Observable] = {}


def observable(name: str):
    """Register an observable under its column name (registration order is column order)."""
    def register(fn):
        OBSERVABLES[name] = fn
        return fn
    return register


# --------------------------------------------------------------------- the registry
@observable("omega_ac")
def _omega_ac(step):
    return float(step.sim.active.omega_ac.value)


@observable("omega_el")
def _omega_el(step):
    return float(step.sim.active.omega_el.value)


def _force(name: str) -> Observable:
    """The force ``name`` at the step where its factor is 1 (``ActiveForces.nominal``): Pa um or Pa."""
    def value(step):
        return step.sim.forces.nominal(name, step.tau)
    return value


for _name in ("apical_tension", "basal_tension", "lateral_stress"):
    observable(_name)(_force(_name))


def _volume(step) -> float:
    """The yolk volume at this step, assembled once for all the columns that use it."""
    return step.cached("yolk_volume", lambda sim: sim.yolk.volume())


def _contact_counts(step) -> tuple[int, int]:
    return step.cached("contact_counts", lambda sim: sim.contact.counts())


@observable("yolk_volume")
def _yolk_volume(step):
    return _volume(step) if step.sim.yolk else float("nan")


@observable("yolk_volume_target")
def _yolk_target(step):
    return step.sim.yolk.target if step.sim.yolk else float("nan")


@observable("yolk_volume_error")
def _yolk_error(step):
    yolk = step.sim.yolk
    return (_volume(step) - yolk.target) / yolk.target if yolk else float("nan")


@observable("yolk_pressure")
def _yolk_pressure(step):
    yolk = step.sim.yolk
    return yolk.pressure(float(yolk.multiplier.value)) if yolk else float("nan")


@observable("newton_iterations")
def _iterations(step):
    return step.record.iterations


@observable("residual")
def _residual(step):
    return step.record.residuals[-1] if step.record.residuals else float("nan")


@observable(NEGATIVE_DIRECTIONS)
def _negative_directions(step):
    count = step.record.negative_directions
    return float("nan") if count is None else float(count)


@observable("min_det_F")
def _min_det_f(step):
    return step.sim.quadrature_min(step.sim.det_F)


@observable("min_det_F_nodes")
def _min_det_f_nodes(step):
    return step.sim.node_min(step.sim.det_F)


@observable("min_det_Fe")
def _min_det_fe(step):
    return step.sim.quadrature_min(step.sim.det_Fe)


@observable("pin_reaction")
def _pin_reaction(step):
    sim = step.sim
    r = sim.problem.pin_residual
    local = float(np.max(np.abs(r))) if r is not None and len(r) else 0.0
    held = sim.rotation_hold.reaction(sim.u) if sim.rotation_hold else 0.0
    return max(sim.comm.allreduce(local, op=MPI.MAX), held) * sim.scene.material.E


@observable("ap_length")
def _ap_length(step):
    sim = step.sim
    if sim.scene.geometry.dimension == 2:
        return float("nan")
    z = sim.apical.X[:, 2] + sim.apical.displacement()[:, 2]
    return 2 * z.max() if sim.scene.geometry.symmetry == "quarter" else z.max() - z.min()


@observable("contact_held")
def _held(step):
    return _contact_counts(step)[0] if step.sim.contact else 0


@observable("contact_free")
def _free(step):
    return _contact_counts(step)[1] if step.sim.contact else 0


@observable("active_set_changes")
def _changes(step):
    return step.sim.contact.changes_in_step if step.sim.contact else 0


@observable("contact_reaction_total")
def _reaction_total(step):
    """Sum of the obstacles' normal reactions on the held apical nodes (pN)."""
    sim = step.sim
    if not sim.contact:
        return 0.0
    # the converged step's residual, which the contact's last sweep read its reactions from
    return sim.contact.reaction_total(sim.u, sim.problem.b_u.getArray(readonly=True)) * sim.scene.material.E


@observable("max_penetration")
def _penetration(step):
    sim = step.sim
    return sim.contact.max_penetration(sim.u) if sim.contact else float("nan")


def observed_section(sim, probe) -> Section:
    """The section of ``probe``'s surface at the observed cross-section, in the furrow's frame
    (collective): with a mesoderm off the ventral midline (``geometry.mesoderm_center``) turned
    so that its centre line is the midline, where h, g and the folds' angles are defined. The
    body's pin and rotation hold (``geometry.rigid_pins``, ``geometry.rotation_hold_point``) take
    the rigid motions alone, where the centred body's tissue does not slide, so its state is the
    centred one's turned, and a ring without the membrane (held opposite the furrow) shifted too.
    Where the body is held on its axis (the membrane, or a 3D body's poles) the current positions
    are turned by the current angle of the centre line's point about it, which leaves every
    distance to the membrane as it is; a free ring's by the angle of its current furrow axis and
    shifted onto it. The reference positions are turned by the centre's angle."""
    geo = sim.scene.geometry
    section = probe.section(sim.scene.output.cross_section_z, geo.length / 2, geo.dimension)
    if geo.mesoderm_center == 0:
        return section
    apical = section if probe is sim.apical else sim.apical.section(sim.scene.output.cross_section_z,
                                                                      geo.length / 2, geo.dimension)
    return in_frame(sim, section, furrow_frame(sim, apical))


def in_frame(sim, section: Section, to_frame: Callable[[np.ndarray], np.ndarray]) -> Section:
    """A raw section in the furrow's frame (:func:`furrow_frame`); its reference positions turned
    by the mesoderm centre's angle."""
    angle = np.radians(sim.scene.geometry.mesoderm_center)
    return Section(section.circ, to_frame(section.x), turned(section.X, angle) if angle else section.X,
                   section.mirrored)


def furrow_frame(sim, apical: Section) -> Callable[[np.ndarray], np.ndarray]:
    """The map of current positions (N, 3) into the furrow's frame of :func:`observed_section`,
    from the apical section (the identity for a mesoderm on the midline)."""
    if sim.scene.geometry.mesoderm_center == 0:
        return lambda x: x
    centre = apical.x[np.argmin(np.abs(apical.circ))]
    if sim.membrane is not None or sim.scene.geometry.dimension == 3:
        # a shift would move the points off the membrane's circle (an offset of 0.3 um took a coarse
        # body's flank off it and g from 116 to 175 um)
        angle = float(ventral_angle(centre[0], centre[1]))
        return lambda x: turned(x, angle)
    # the furrow's axis: from the dorsal point of the centre line to its ventral point (both on
    # the axis of the scene's mirror symmetry about it), however the pin let the ring move
    angle = float(ventral_angle(*(centre - apical.x[np.argmax(apical.circ)])[:2]))
    shift = turned(centre[None, :], angle)[0, 0]

    def to_frame(x: np.ndarray) -> np.ndarray:
        out = turned(x, angle)
        out[:, 0] -= shift
        return out
    return to_frame


def flank_surface(sim, to_frame: Callable[[np.ndarray], np.ndarray]) -> FlankSurface | None:
    """A 3D full body's apical surface in the furrow's frame (``to_frame``, :func:`furrow_frame`),
    whose other flank a section's point may meet off the section's curve (a tilted furrow:
    ``model.furrow``); None otherwise (collective)."""
    geo = sim.scene.geometry
    if geo.dimension != 3 or geo.symmetry != "full":
        return None
    probe = sim.apical
    return FlankSurface(to_frame(probe.X + probe.displacement()), probe.triangles, probe.structure[:, :2])


def furrow_at_section(sim) -> dict[str, float]:
    """h, g, h/g, closure and the cavity at the observed cross-section, for the current fields (collective)."""
    geo = sim.scene.geometry
    raw = sim.apical.section(sim.scene.output.cross_section_z, geo.length / 2, geo.dimension)
    to_frame = furrow_frame(sim, raw)  # the section and the surface turned alike, from one section
    return furrow_shape(in_frame(sim, raw, to_frame), sim.membrane, sim.scene.vitelline.tolerance,
                        closure_reach(sim), flank_surface(sim, to_frame))


def closure_reach(sim) -> float:
    """um: how close a full body's flanks count as closed: its apical self-contact's reach (the
    contact keeps them its clearance apart and presses within the reach); 0 (where they meet)
    without it, and on a mirror plane."""
    geo = sim.scene.geometry
    apical = geo.symmetry == "full" and "apical" in sim.scene.self_contact_surfaces
    return sim.self_contact.reach if apical else 0.0


def _furrow(step) -> dict[str, float]:
    return step.cached("section", furrow_at_section)


for _name in ("h", "g", "h_over_g", "furrow_closed"):
    observable(_name)(lambda step, _name=_name: _furrow(step)[_name])


@observable(CLOSURE_TAU)
def _closure_tau(step):
    """The tau of the first converged step with furrow_closed = 1 (NaN before), kept in the run state."""
    if CLOSURE_TAU not in step.state:
        tau = first_closure([step.tau], [_furrow(step)["furrow_closed"]])
        if not math.isnan(tau):
            step.state[CLOSURE_TAU] = tau
    return step.state.get(CLOSURE_TAU, float("nan"))


observable("cavity_area")(lambda step: _furrow(step)["cavity_area"])


def _basal_folds(sim) -> Folds:
    """The basal section at the observed cross-section: its sharpest fold, where, and self-crossings."""
    return folds(observed_section(sim, sim.basal), sim.scene.geometry.symmetry != "full")


@observable("basal_kink")
def _basal_kink(step):
    """deg: the sharpest turn of the basal section within sections.FOLD_ARC of it (a crease nears 180)."""
    return step.cached("basal_folds", _basal_folds).kink


@observable("basal_kink_theta")
def _basal_kink_theta(step):
    """deg: where that turn is, as the reference angle from the ventral midline."""
    return step.cached("basal_folds", _basal_folds).theta


def _surface_crossings(sim, probe) -> int:
    """3D: pairs of an edge and a triangle of the probe's surface that cross deeper than the
    self-contact's penetration bound (``model.crossings``: the whole surface, not a section)."""
    return probe.crossings.count(probe.X + probe.displacement(), self_penetration_bound(sim.scene), sim.comm)


@observable("basal_crossings")
def _basal_crossings(step):
    """The basal surface passing through itself: 2D, pairs of segments of its section that cross;
    3D, pairs of an edge and a triangle of it that cross (deeper than the penetration bound)."""
    if step.sim.scene.geometry.dimension == 3:
        return _surface_crossings(step.sim, step.sim.basal)
    return step.cached("basal_folds", _basal_folds).crossings


@observable("apical_crossings")
def _apical_crossings(step):
    """The apical surface passing through itself (a full body's flanks through each other): 2D,
    pairs of segments of its section that cross; 3D, pairs of an edge and a triangle of it that
    cross (deeper than the penetration bound: a 3D section's flanks touching obliquely are at
    different z, ``model.crossings``). A half body's own side only: with the penalty its
    flanks reach a little past the mirror plane, so its mirror image would cross it."""
    sim = step.sim
    geo = sim.scene.geometry
    if geo.dimension == 3:
        return _surface_crossings(sim, sim.apical)
    section = closed_order(sim.apical.section(sim.scene.output.cross_section_z, geo.length / 2, geo.dimension), False)
    x = section.x[:, :2]
    if geo.symmetry == "full":
        x = np.vstack([x, x[:1]])
    return segment_crossings(x[:-1], x[1:])


@observable("self_contact_pairs")
def _self_contact_pairs(step):
    """Nodes pressed against another part of their own surface (model.self_contact; 0 without it)."""
    return step.sim.self_contact.counts() if step.sim.self_contact else 0


@observable("self_penetration")
def _self_penetration(step):
    """um: the deepest of those nodes' penetrations (NaN without self-contact)."""
    return step.sim.self_contact.max_penetration() if step.sim.self_contact else float("nan")


def yolk_sections(step: ObservedStep) -> dict[str, float]:
    """Yolk areas, axial positions and (3D) furrow depths at the material sections of
    ``output.yolk_sections``."""
    sim = step.sim
    geo = sim.scene.geometry
    out: dict[str, float] = {}
    half = geo.symmetry != "full"
    if geo.dimension == 2:
        out["yolk_area"] = enclosed_area(sim.basal.section(0.0, 0.0, 2), half)
        return out
    for s in sim.scene.output.yolk_sections:
        section = sim.basal.section(s, geo.length / 2, 3)
        out[yolk_area_column(s)] = enclosed_area(section, half)
        out[section_z_column(s)] = float(np.mean(section.x[:, 2]) + geo.length / 2)
    for s in sim.scene.output.yolk_sections:
        out[furrow_depth_column(s)] = section_depth(sim, sim.apical.section(s, geo.length / 2, 3))
    return out


def section_depth(sim: Simulation, apical: Section) -> float:
    """um: the furrow depth h of a raw apical section at a material section (``h_<s>``; the
    sensitivities differentiate it in the section's points)."""
    return furrow_shape(apical, sim.membrane, sim.scene.vitelline.tolerance)["h"]


# --------------------------------------------------------------------- the observer
class StepObservables:
    """The step observer that computes a converged step's row of observables.

    Owns the tau of the observed step, the step's cache and the run state that lasts
    across steps (``state``: the closure tau, which a checkpoint saves and a resumed run
    gives back with :meth:`restore`).
    """

    def __init__(self, sim: Simulation):
        self.sim = sim
        self.state: dict[str, float] = {}

    def restore(self, state: dict[str, float]) -> None:
        self.state = dict(state)

    def on_step(self, step) -> None:
        """A converged step (``runner.ConvergedStep``): its row of observables, into ``step.row``."""
        step.row.update(self.evaluate(step.index, step.tau, step.record))

    def evaluate(self, step: int, tau: float, record: StepRecord) -> dict[str, float]:
        """All registered observables, then the yolk sections, in a stable column order."""
        observed = ObservedStep(self.sim, tau, record, self.state)
        row: dict[str, float] = {"step": step, "tau": tau}
        row.update({name: fn(observed) for name, fn in OBSERVABLES.items()})
        row.update(yolk_sections(observed))
        return row
