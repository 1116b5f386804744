"""Checks: the per-step invariants that stop a run rather than let it end with a wrong answer.

Owns what every converged load step must satisfy before it is recorded, the bound of each
check for a scene, the step observer that applies them, and :class:`InvariantError`, which the run
(``runner.Runner``) treats as a clean failure
(status ``failed``, a one-line reason, exit status 1 on the command line, every earlier step
kept); a check that marks a located limit of the model (a cell folded at a node, the basal
surface through itself with no basal self-contact to hold it) raises :class:`InvariantLimit`
instead, a :class:`~vfurrow_fenicsx.solver.errors.ModelLimit`: status ``stopped``, exit status 3.
:func:`crease_limit` makes the same of a Newton failure right after a creasing step. A converged
Newton solve is not enough: a step may converge to a state that is not an answer of the model,
and nothing else would stop it. The checks, on the step's observables row (``observables.py``), are:

- ``min_det_F``: det F > 0 at every volume quadrature point (no inverted material where the
  energy is integrated).
- ``min_det_F_nodes``: det F > 0 at every element node of every cell (Q1: its corners), each cell
  evaluated on its own. The nodes are where the solution is written and drawn: a cell whose
  det F is negative at a corner is drawn folded, while its quadrature points, inside the cell,
  may all stay positive (the one-layer shell folds at its apical corners first: the paper's
  wedge with Q1 from tau 2.0, docs/stability.md). det F of a Q1 or Q2 displacement is a
  polynomial whose least value may fall between these points; the two sets together are the
  points where the run evaluates the solution at all. ``load.check_node_det_F: false`` leaves
  this check out (the column is still written).
- ``yolk_volume_error`` (with a yolk): |V - V_t| / V_t at most
  - ``lagrange``: :data:`LAGRANGE_VOLUME_ERROR` (1e-6). The multiplier makes the volume exact
    to the Newton tolerance (5e-11 or better in the stability matrix), so more means the constraint row
    was not solved: a solver defect, not a modelling choice.
  - ``penalty``: ``yolk.max_volume_error`` (default 1e-3). The penalty's error is by
    construction |p_y| / (penalty E), so a check against a multiple of it would hold for any
    factor, however weak; what makes the answer wrong is the error itself. 1e-3 is 1/25 of the
    smallest volume change the model is used to study (f = +-0.025) and holds the final h of
    the 2D reference within 0.2 % (docs/stability.md); the default factor 1e3 gives ~8e-5.
- ``basal_crossings`` = 0: the basal surface does not pass through itself (2D: its section; 3D:
  the whole surface, no edge through a triangle of it deeper than :func:`self_penetration_bound`,
  ``model.crossings``; ``apical_crossings`` likewise). With more than one element layer the
  basal surface creases at the lateral hinge of the furrow (on the ectoderm side of the mesoderm-ectoderm border) and, with no
  self-contact in the model, Newton then fails on the fold's inverted tip or, where it
  converges, gives a basal surface that crosses itself while det F stays positive at every
  quadrature point (bench/thickness/README.md). ``basal_kink`` (the sharpest turn of that
  section within ``sections.FOLD_ARC``, 2 um, of its reference arc; ``basal_kink_theta`` where)
  is recorded but not bounded: a coarse single layer turns by up to 130 deg there (2D, size 6,
  alpha 12) and is not creased. When a run with several layers fails in Newton after a step
  whose ``basal_kink`` exceeds :data:`CREASE_KINK`, its reason starts by naming the crease,
  where and at what tau (:func:`crease_hint`).
- ``max_penetration`` (with contact: the membrane or the mirror plane of closure) at most
  - ``nullspace``: ``vitelline.tolerance``. Held nodes are on their obstacle to round-off and
    a free node is caught as soon as it crosses by more than the tolerance.
  - ``penalty``: :data:`PENALTY_PENETRATION_FACTOR` (10) times ``vitelline.tolerance`` (0.1 um
    by default, 0.3 % of the thickness). The penalty has no tolerance of its own: its
    penetration is about reaction / stiffness (6e-4 um in 2D, 3e-2 um in 3D at the default
    factor 100); one beyond the bound means the factor is too weak for the load.

A failed check raises :class:`InvariantError` naming the check, the value and the bound. It is
raised by the step observer :class:`StepChecks`, which the run notifies right after the step's row is
computed (``observables.StepObservables``), before the row, the fields, the step's record and its
checkpoint are written: a results folder then holds only steps that pass
every check (the failed step's value is in the reason). A value that is NaN fails its check.
The row's values are reduced over the ranks, so every rank raises alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..model.sections import FOLD_ARC
from ..solver.errors import ModelLimit

#: largest relative yolk volume error of a converged step with the exact multiplier
LAGRANGE_VOLUME_ERROR = 1.0e-6
#: the penalty contact's bound on the penetration, in units of vitelline.tolerance
PENALTY_PENETRATION_FACTOR = 10.0
#: deg: a basal section folded this sharply, at the last converged step of a run with several
#: element layers that then fails, is named as the crease in the failure's reason
CREASE_KINK = 90.0
#: round-off allowed above a bound (relative): the catch rule compares the same gaps
_SLACK = 1.0e-9


class InvariantError(RuntimeError):
    """A converged step that breaks one of the run's invariants; the run stops (status failed)."""


class InvariantLimit(InvariantError, ModelLimit):
    """A converged step past a located limit of the model (:attr:`Check.limit`): status stopped."""


class BasalCrease(ModelLimit):
    """Newton failed right after a step whose basal surface was creasing (:func:`crease_limit`)."""

    what = "a crease of the basal surface"


#: the limits the checks name (run.json's ``limit``)
NODE_FOLD = "a node fold (det F <= 0 at an element node)"
BASAL_THROUGH_ITSELF = "a crease of the basal surface (it passes through itself)"


@dataclass(frozen=True)
class Check:
    """One invariant of one step: its column, value and bound (a lower bound for ``min_det_F``)."""

    name: str
    value: float
    bound: float
    lower: bool = False  # True: value must exceed bound; False: |value| must not exceed it
    why: str = ""
    limit: str = ""      # the model's limit a failure of this check marks ('' = a failure: an invariant broke)

    @property
    def ok(self) -> bool:
        if math.isnan(self.value):
            return False
        if self.lower:
            return self.value > self.bound
        return abs(self.value) <= self.bound * (1 + _SLACK)

    def message(self, row: dict[str, Any]) -> str:
        relation = f"must be > {self.bound:g}" if self.lower else f"bound {self.bound:.3g}"
        shown = self.value if self.lower else abs(self.value)
        what = f"|{self.name}|" if not self.lower and self.name == "yolk_volume_error" else self.name
        return (f"check {self.name} failed at tau = {float(row.get('tau', math.nan)):.6g} (step {row.get('step', '?')}): "
                f"{what} = {shown:.3g}, {relation}{' (' + self.why + ')' if self.why else ''}; the step is not "
                "recorded, the converged steps before it are kept.")


def volume_bound(scene) -> tuple[float, str]:
    """The yolk volume error bound of a scene and where it comes from."""
    y = scene.yolk
    if y.method == "lagrange":
        return LAGRANGE_VOLUME_ERROR, "the exact multiplier holds it to the Newton tolerance"
    return y.max_volume_error, f"yolk.max_volume_error; raise yolk.penalty (now {y.penalty:g}) or use yolk.method lagrange"


def penetration_bound(scene) -> tuple[float, str]:
    """The penetration bound of a scene (um) and where it comes from."""
    v = scene.vitelline
    if v.method == "penalty":
        return (PENALTY_PENETRATION_FACTOR * v.tolerance,
                f"{PENALTY_PENETRATION_FACTOR:g} x vitelline.tolerance; raise vitelline.penalty (now {v.penalty:g})")
    return v.tolerance, "vitelline.tolerance: a free node that crosses more is caught"


def self_penetration_bound(scene) -> float:
    """um: how far a surface may be let into itself by its self-contact (a pressed node past the
    surface, ``self_penetration``; an edge through a 3D surface's triangle, the crossings'
    depth, ``model.crossings``): the penalty's bound, PENALTY_PENETRATION_FACTOR x vitelline.tolerance."""
    return PENALTY_PENETRATION_FACTOR * scene.vitelline.tolerance


#: omega_ac from which a node inversion is put down to the paper's wedge (its apical det Fa =
#: 1 - omega_ac; the one-layer corners fold from about 1.2, docs/stability.md)
WEDGE_FOLD_OMEGA = 0.9


def node_inversion_reason(scene, row: dict[str, Any]) -> str:
    """Why det F turns negative at a node first, and what to do, for a scene at a step."""
    w_ac, w_el = float(row.get("omega_ac", math.nan)), float(row.get("omega_el", math.nan))
    # near omega_ac = 1 the paper's wedge is the cause; far below it (elongation-dominated rays) it is not
    wedge = ("; the paper's wedge asks for it: its apical det Fa = 1 - omega_ac is negative past omega_ac = 1"
             if scene.active.wedge == "paper" and w_ac >= WEDGE_FOLD_OMEGA else "")
    acting = scene.forces.acting()
    forces = "".join(f", {name} = {float(row.get(name, math.nan)):.4g} Pa{' um' if 'tension' in name else ''}"
                     for name in acting)
    what = "wedge, forces and mesh" if acting else "wedge and mesh"
    return (f"an element inverted at a node at omega_ac = {w_ac:.3g}, omega_el = {w_el:.3g}{forces}: its cell would "
            f"be drawn folded although its quadrature points are not{wedge}. This is the model's "
            f"limit for this {what} (docs/stability.md), not a solver failure: end the run earlier (load.tau_end)")


def node_check(scene, value: float, row: dict[str, Any]) -> Check:
    """The check of det F at the element nodes, for its least value at a step (its row: tau, step, omegas)."""
    return Check("min_det_F_nodes", value, 0.0, lower=True, why=node_inversion_reason(scene, row), limit=NODE_FOLD)


def evaluate(scene, row: dict[str, Any]) -> list[Check]:
    """The checks that apply to a scene, on one step's observables row."""
    checks = [Check("min_det_F", float(row.get("min_det_F", math.nan)), 0.0, lower=True,
                    why="an element inverted")]
    if scene.load.check_node_det_F:
        checks.append(node_check(scene, float(row.get("min_det_F_nodes", math.nan)), row))
    if scene.yolk.enabled:
        bound, why = volume_bound(scene)
        checks.append(Check("yolk_volume_error", float(row.get("yolk_volume_error", math.nan)), bound, why=why))
    crease = (("the basal surface creases: its self-contact was overcome (a larger self_contact.penalty or smaller load "
               "steps)") if "basal" in scene.self_contact_surfaces else
              ("the basal surface creases: its layers resolve a fold that the model cannot follow without basal "
               "self-contact (self_contact.surfaces); this is the model's limit for mesh.layers > 1 "
               "(bench/thickness/README.md), not a solver failure") if scene.mesh.layers > 1 else
              # one layer creases too where forces pull a region border (docs/results.md, section 11)
              ("the basal surface creases: it folds where the model cannot follow without basal self-contact "
               "(self_contact.surfaces); this is the model's limit for this scene's strains or forces on this mesh, not a "
               "solver failure"))
    where = float(row.get("basal_kink_theta", math.nan))
    at = f" at theta = {where:.1f} deg from the ventral midline" if math.isfinite(where) else ""
    checks.append(Check("basal_crossings", float(row.get("basal_crossings", 0.0)), 0.0,
                        why=f"the basal surface passes through itself{at}: " + crease,
                        limit="" if "basal" in scene.self_contact_surfaces else BASAL_THROUGH_ITSELF))
    if "apical" in scene.self_contact_surfaces:
        apical = ("the self-contact let it through (a larger self_contact.penalty or smaller load steps; in 3D two "
                  "lips crossing edge across edge, which its node-to-facet pairs do not hold: docs/model.md section 9)")
    elif scene.geometry.symmetry == "full":
        apical = ("its flanks met where nothing keeps them apart (a full body without apical self-contact: "
                  "self_contact.surfaces)")
    else:  # the mirror plane holds the flanks: the surface folds onto itself on the body's own side
        apical = ("it folds onto itself on the body's own side (with mesh.layers > 1 the apical surface creases where "
                  "it is compressed, at the mesoderm's border, as the basal one does: bench/thickness/README.md)")
    checks.append(Check("apical_crossings", float(row.get("apical_crossings", 0.0)), 0.0,
                        why="the apical surface passes through itself: " + apical))
    if scene.has_contact:
        bound, why = penetration_bound(scene)
        checks.append(Check("max_penetration", float(row.get("max_penetration", math.nan)), bound, why=why))
    if scene.self_contact_surfaces:
        bound = self_penetration_bound(scene)
        pressed = float(row.get("self_penetration", math.nan))  # NaN: no node pressed on its surface
        checks.append(Check("self_penetration", pressed if pressed > 0 else 0.0, bound,
                            why=f"{PENALTY_PENETRATION_FACTOR:g} x vitelline.tolerance; raise self_contact.penalty "
                                f"(now {scene.self_contact.penalty:g})"))
    return checks


def after_step(scene, row: dict[str, Any]) -> None:
    """Raise :class:`InvariantError` for the first check the step's row fails
    (:class:`InvariantLimit` for a check that marks the model's limit)."""
    for check in evaluate(scene, row):
        if not check.ok:
            if check.limit:
                raise InvariantLimit(check.message(row), check.limit)
            raise InvariantError(check.message(row))


def crease_hint(scene, row: dict[str, Any] | None) -> str:
    """What a failed run's reason says first when its last converged step was creasing: where
    the basal surface folds, how sharply and at what tau ('' if it was not creasing)."""
    if scene.mesh.layers < 2 or not row or not float(row.get("basal_kink", 0.0)) > CREASE_KINK:
        return ""
    if "basal" in scene.self_contact_surfaces:
        why = ("its basal self-contact is on, but the elements at the fold's tip invert before (or while) its "
               "flanks press on each other (bench/thickness/README.md)")
    else:
        why = "for it has no basal self-contact (self_contact.surfaces)"
    return (f"the basal surface creases at theta = {float(row['basal_kink_theta']):.1f} deg from the ventral midline "
            f"(at tau = {row['tau']:.4g}, the last converged step, it turns by {row['basal_kink']:.0f} deg within "
            f"{FOLD_ARC:g} um): with mesh.layers > 1 the model has no solution past a crease: {why}. This is the "
            "model's limit, not a solver failure. ")


def crease_limit(scene, row: dict[str, Any] | None, err: Exception) -> BasalCrease | None:
    """A Newton failure ``err`` right after a creasing step (:func:`crease_hint`) as the model's
    limit, its reason the crease first, then how Newton met it; None if the step was not creasing."""
    hint = crease_hint(scene, row)
    return BasalCrease(hint + str(err)) if hint else None


class StepChecks:
    """The step observer of the invariants: after the observables, before anything is written."""

    def __init__(self, scene):
        self.scene = scene

    def on_step(self, step) -> None:
        after_step(self.scene, step.row)
