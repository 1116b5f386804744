"""Load stepping: tau from 0 to tau_end in steps that are cut and retried when they fail.

Owns the state a load step changes and a failed one restores (:class:`SolverState`: the displacement, the multipliers, the
reduction's state), the Protocol of a model the stepper drives (:class:`SteppedModel`) and
the stepper itself (:class:`LoadStepper`), with its stepping state (tau, the next step,
successive cuts) that a checkpoint keeps.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .bordered import EquilibriumProblem, StepRecord
from .branching import leave_saddle
from .errors import ACTIVE_SET_UNSETTLED, ModelLimit, SolverDivergedError, reason_text

logger = logging.getLogger(__name__)


class StopStepping(Exception):
    """Raised by ``on_step`` to end the stepping at the step just converged (not a failure)."""


class StepRejected(ModelLimit):
    """A converged step that ``LoadStepper.accept`` refused, cut until it could be cut no further:
    the model's limit, located between the last step kept and the smallest step refused (its
    ``what``: ``LoadStepper.refused_as``)."""


class SteppingInterrupted(Exception):
    """The stepping ended from outside (``LoadStepper.interrupted`` said so), the model at its
    last converged step ``tau``: no failure, and an attempt it cut short is not counted."""

    def __init__(self, cause: Any, tau: float):
        super().__init__(f"interrupted ({cause}) at tau = {tau:.6g}")
        self.cause, self.tau = cause, tau


@dataclass
class SolverState:
    """Everything a load step changes: restoring it undoes the step."""

    tau: float
    u: np.ndarray
    multipliers: list[float]
    reduction: Any = None  # e.g. the contact active set

    @classmethod
    def save(cls, problem: EquilibriumProblem, tau: float) -> SolverState:
        return cls(tau, problem.u.x.array.copy(), [float(c.multiplier.value) for c in problem.constraints],
                   problem.reduction.save_state())

    def restore(self, problem: EquilibriumProblem) -> None:
        problem.u.x.array[:] = self.u
        for c, value in zip(problem.constraints, self.multipliers):
            c.multiplier.value = value
        problem.reduction.restore_state(self.reduction)

    def extrapolate(self, earlier: SolverState, tau: float, problem: EquilibriumProblem) -> None:
        """Put the problem at the secant prediction at ``tau`` from ``earlier`` through this state:
        u + (tau - this tau) / (this tau - earlier tau) (u - earlier u), the multipliers alike;
        the reduction's state stays this one's."""
        r = (tau - self.tau) / (self.tau - earlier.tau)
        problem.u.x.array[:] = self.u + r * (self.u - earlier.u)
        for c, now, before in zip(problem.constraints, self.multipliers, earlier.multipliers):
            c.multiplier.value = now + r * (now - before)


class SteppedModel(Protocol):
    """What the load stepper drives: a model with a load, its limits and one load step.

    ``solve_step`` is the whole step (with contact: Newton and the active-set sweeps), so
    a stepper cannot run a model with the contact sweeps left out.
    """

    problem: EquilibriumProblem

    def apply_tau(self, tau: float) -> None: ...

    def check_active_limit(self, tau: float) -> None: ...

    def solve_step(self) -> StepRecord: ...


@dataclass
class LoadStepper:
    """Steps tau from 0 to tau_end; cuts a failing step in half and retries.

    The ``model`` sets the load (``apply_tau``), may refuse it before a solve (the model's
    limits, ``check_active_limit``) and solves one step (``solve_step``).
    ``on_step(tau, record)`` is called after each converged step (it may end the stepping
    there by raising :class:`StopStepping`), ``on_attempt`` after every solve. ``accept(tau,
    record)`` may refuse a converged step (its reason, or None to keep it): the step is then
    cut like a failed one, so the point where the model's validity ends is located to the
    smallest step, and :class:`StepRejected` ends the stepping there. After a cut the step
    grows back by 1.5 per success, up to the nominal size.

    ``interrupted()`` is asked collectively (every rank, at the same points): before every
    attempt, after a failed one and at every Newton iteration (the problem's
    ``stop_requested``). A truthy answer ends the stepping with :class:`SteppingInterrupted`,
    the model put back at its last converged step; the attempt it cut short is no failure.

    The stepping state is ``tau`` (reached), ``dtau`` (the size of the next step) and
    ``cuts`` (successive failed attempts); in ``on_step`` it is already the state the
    stepping goes on from, so a checkpoint written there resumes exactly (``run(tau, dtau,
    cuts)``). ``earlier_failures`` counts failed attempts of the run before a resume.
    """

    model: SteppedModel
    tau_end: float
    steps: int
    min_step: float
    max_cuts: int
    on_step: Callable[[float, StepRecord], None] = lambda tau, rec: None
    on_attempt: Callable[[float, StepRecord], None] = lambda tau, rec: None
    accept: Callable[[float, StepRecord], str | None] = lambda tau, rec: None
    locate_to: float = 0.01  # a refused step ends the stepping once it is bracketed this closely (in tau)
    refused_as: str = "a step the model refused"  # the limit ``accept`` tests for, in a few words
    interrupted: Callable[[], Any] = lambda: None
    # "secant": from the extrapolation of the last two converged states; "tangent": EquilibriumProblem.predict
    predictor: str = "none"
    stops: tuple[float, ...] = ()  # taus a step ends at besides the grid (load.stops): never stepped over
    # "found": the equilibrium Newton converges to, stable or not; "stable": from a saddle that the path
    # reaches from a stable state, the stable equilibrium beside it (branching.leave_saddle, these pushes)
    branch: str = "found"
    pushes: tuple[float, ...] = ()
    failures: list[tuple[float, StepRecord]] = field(default_factory=list)
    earlier_failures: int = 0
    tau: float = 0.0
    dtau: float = math.nan
    cuts: int = 0
    _was_stable: bool = True  # the last kept step's state had no negative direction (or none was counted)
    switches: list[dict] = field(default_factory=list)  # the saddles left (Switch.summary), for run.json

    @property
    def nominal(self) -> float:
        return self.tau_end / self.steps

    def run(self, tau0: float = 0.0, dtau: float | None = None, cuts: int = 0) -> float:
        """Step from ``tau0`` (with the next step ``dtau``, default nominal, after ``cuts``
        successive failed attempts) to tau_end; the tau reached."""
        nominal = self.nominal
        tau, dtau = tau0, nominal if dtau is None else min(dtau, nominal)
        self.tau, self.dtau, self.cuts = tau, dtau, cuts
        self.model.problem.stop_requested = lambda: bool(self.interrupted())
        refused = math.inf  # the least tau of a step ``accept`` refused: the model's validity ends before it
        earlier: SolverState | None = None
        while tau < self.tau_end - 1e-12 * self.tau_end:
            self._unless_interrupted(tau)
            # never step over a point of the nominal grid: after cuts the run still
            # records tau = k tau_end / steps, the values scenes are compared at
            next_grid = (math.floor(tau / nominal + 1e-9) + 1) * nominal
            target = min(tau + dtau, next_grid, self.tau_end,
                         *(s for s in self.stops if s > tau + 1e-9 * nominal))
            if abs(target - next_grid) < 1e-9 * nominal:
                target = next_grid
            if self.tau_end - target < 1e-9 * nominal:
                target = self.tau_end
            if target >= refused:  # bisect towards the refused step rather than step past it again
                target = 0.5 * (tau + refused)
            model = self.model
            model.check_active_limit(target)
            state = SolverState.save(model.problem, tau)
            model.apply_tau(target)
            secant = self.predictor == "secant" and earlier is not None
            # after a failed attempt the last factorisation is of its iterates, not of this state
            tangent = self.predictor == "tangent" and earlier is not None and cuts == 0
            if secant or tangent:
                # the step converges to the tolerance of its unpredicted start (rtol times its |R|),
                # not to SNES's rtol times the predicted start's: a prediction can raise |R| (the
                # 2.25 um graded full 3D body at tau 0.76: 8.4e5 against 1.2e3) and be the better
                # start all the same (the 3D reference's tangent: 31 iterations against 34 unpredicted,
                # 34 again with every prediction that raised |R| dropped; bench/README.md 15e)
                if secant:
                    unpredicted = model.problem.residual_norm()
                    state.extrapolate(earlier, target, model.problem)
                else:
                    unpredicted = model.problem.predict()
                model.problem.reference_norm = unpredicted
            try:
                record = model.solve_step()
            finally:
                model.problem.reference_norm = None
            rejection = self.accept(target, record) if record.converged else None
            if record.converged and not rejection:
                record = self._stable_branch(target, record)
            if not record.converged or rejection:
                state.restore(model.problem)
                model.apply_tau(tau)
                self._unless_interrupted(tau)
            self.on_attempt(target, record)
            if record.converged and not rejection:
                earlier = state  # the secant's other end (the state just left; none across a resume)
                tau, cuts, dtau = target, 0, min(nominal, 1.5 * dtau)
                self.tau, self.dtau, self.cuts = tau, dtau, cuts
                try:
                    self.on_step(tau, record)
                except StopStepping:
                    return tau
                continue
            self.failures.append((target, record))
            cuts += 1
            dtau = 0.5 * (target - tau)
            self.dtau, self.cuts = dtau, cuts
            if rejection:
                refused = target
                if refused - tau <= 2 * self.locate_to or dtau < self.min_step or cuts > self.max_cuts:
                    raise StepRejected(f"{rejection} Located between tau = {tau:.6g} (the last step kept) and "
                                       f"{refused:.6g}.", self.refused_as)
                continue
            if dtau < self.min_step or cuts > self.max_cuts:
                what = ("the contact active set did not settle" if record.reason == ACTIVE_SET_UNSETTLED
                        else f"Newton failed ({reason_text(record.reason)})")
                residual = record.residuals[-1] if record.residuals else float("nan")
                raise SolverDivergedError(
                    f"{what} at tau = {target:.6g} ({record.iterations} iterations, residual {residual:.3e}) "
                    f"after {cuts} successive failed attempts ({len(self.failures) + self.earlier_failures} in the "
                    f"run); the next step {dtau:.3g} would be below load.min_step = {self.min_step:g} or beyond "
                    f"load.max_cuts = {self.max_cuts}. Results up to tau = {tau:.6g} are kept.")
        return tau

    def _stable_branch(self, tau: float, record: StepRecord) -> StepRecord:
        """With ``branch`` "stable", a converged step whose state is a saddle reached from a stable
        one: the stable state beside it (``branching.leave_saddle``), the record of every solve made
        for it after the step's; else the step's. A saddle no push leaves is kept (as "found" would),
        and no other is tried until the path is stable again: past the crease or the closure the
        contact's own negative directions would make every step try every push."""
        negative = record.negative_directions
        if self.branch != "stable" or not negative or not self._was_stable:
            self._was_stable = not negative
            return record
        saddle = SolverState.save(self.model.problem, tau)
        left = leave_saddle(self.model.problem, self.model.solve_step, record, saddle, self.pushes,
                            lambda rec: self.accept(tau, rec) is None)
        if left is not None and left.switch is not None:
            self.switches.append(left.switch.summary(tau, negative))
            self._was_stable = not left.switch.record.negative_directions
        elif left is None or left.spent.converged:
            self._was_stable = False
            logger.warning("  the saddle at tau %.4f (%d negative directions) could not be left by the pushes "
                           "load.branch_pushes: the path goes on from it", tau, negative)
        # the step's record counts every solve the pushes made (its outcome the last one's: a lost
        # saddle fails the step)
        return record if left is None else record.then(left.spent)

    def _unless_interrupted(self, tau: float) -> None:
        cause = self.interrupted()
        if cause:
            raise SteppingInterrupted(cause, tau)
