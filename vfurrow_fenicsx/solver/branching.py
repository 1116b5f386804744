"""Branch switching: from a saddle the load path reached to the stable equilibrium beside it.

Owns :func:`unstable_mode` (a direction of negative energy curvature within the constraints at
the current fields) and :func:`leave_saddle` (push the converged state along it and let the
model's step converge again, until a push lands on an equilibrium with fewer negative
directions). Newton converges to a saddle as readily as to a minimum, and from the saddle itself
it stays there: past a symmetry-breaking bifurcation (a full body's symmetric furrow at alpha 1,
docs/model.md section 9) the state it reports is one the body would leave.

The mode is an eigenvector of the constrained Hessian's inverse, v -> the displacement part of
J^-1 [v; 0] with J the bordered Newton matrix (one back-solve with the factorisation at the
state, the yolk's multiplier and the contact's reduction J's own), whose most negative
eigenvalue 1/mu belongs to the negative curvature mu nearest zero: SLEPc's Krylov-Schur on that
operator (``SMALLEST_REAL``), collective, on any number of ranks.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from petsc4py import PETSc
from slepc4py import SLEPc

from .bordered import BRANCH_PREFIX, EquilibriumProblem, StepRecord

logger = logging.getLogger(__name__)

MODE_TOLERANCE = 1e-6
"""SLEPc's relative tolerance on the mode (its eigenvalue) unless ``solver.petsc_options`` sets
``branch_eps_tol``; the push needs a direction, not digits."""


class Restorable(Protocol):
    """A saved state of the problem (``stepping.SolverState``)."""

    def restore(self, problem: EquilibriumProblem) -> None: ...


class _ConstrainedInverse:
    """MATPYTHON context: v -> the displacement part of J^-1 [v; 0] (the reduced Newton layout)."""

    def __init__(self, problem: EquilibriumProblem):
        self.p = problem
        self.full, self.out = problem.x.duplicate(), problem.x.duplicate()
        self.extra = [0.0] * problem.n_extra

    def mult(self, mat, x, y):
        p = self.p
        p.join(x.getArray(readonly=True), self.extra, self.full)
        p.back_solve(self.full, self.out)
        y.getArray()[:] = self.out.getArray(readonly=True)[: p.n_owned]

    def release(self) -> None:  # not ``destroy``: PETSc calls that one of a context, with the Mat
        self.full.destroy()
        self.out.destroy()


def unstable_mode(problem: EquilibriumProblem) -> tuple[float, PETSc.Vec] | None:
    """(mu, v): a direction v (the reduced displacement block's layout, its largest entry 1) in which
    the energy curves down within the constraints at the current fields, mu < 0 its curvature
    (v^T H v / v^T v); None where there is none. Factorises the Newton matrix at the fields first
    (``EquilibriumProblem.linearise``). Collective; the caller destroys v."""
    problem.linearise()
    context = _ConstrainedInverse(problem)
    n = problem.n_owned
    operator = PETSc.Mat().createPython(((n, problem.n_global), (n, problem.n_global)), context, comm=problem.comm)
    operator.setUp()
    eps = SLEPc.EPS().create(problem.comm)
    try:
        eps.setOperators(operator)
        eps.setProblemType(SLEPc.EPS.ProblemType.HEP)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.SMALLEST_REAL)
        eps.setDimensions(nev=1)
        eps.setTolerances(MODE_TOLERANCE, 300)
        eps.setOptionsPrefix(problem.prefix + BRANCH_PREFIX)  # the scene's branch_eps_* options
        with problem.options():  # the solve too: PETSc reads its viewers (branch_eps_view) at its end
            eps.setFromOptions()
            eps.solve()
        if eps.getConverged() < 1:
            return None
        mode = problem.b_u.duplicate()
        inverse = eps.getEigenpair(0, mode).real
        if inverse >= 0:  # J^-1 has no negative eigenvalue: no direction curves down
            mode.destroy()
            return None
        mode.scale(1.0 / mode.norm(PETSc.NormType.NORM_INFINITY))
        return 1.0 / inverse, mode
    finally:
        eps.destroy()
        operator.destroy()
        context.release()


@dataclass
class Switch:
    """A saddle left: the solve that converged to the stable state, the push (um, signed) and the
    unstable mode's curvature."""

    record: StepRecord
    push: float
    curvature: float

    def summary(self, tau: float, before: int) -> dict:
        """What run.json keeps of it (``branch_switches``)."""
        return {"tau": tau, "push": self.push, "curvature": self.curvature,
                "negative_directions": [before, self.record.negative_directions]}


@dataclass
class Left:
    """What :func:`leave_saddle` did: every solve it made, joined in order (``StepRecord.then``: its
    outcome is the last solve's), and the saddle left (None: the fields back at the saddle, the
    last solve made from it; its record not converged if the saddle was lost)."""

    spent: StepRecord
    switch: Switch | None


def leave_saddle(problem: EquilibriumProblem, solve_step: Callable[[], StepRecord], found: StepRecord,
                 saddle: Restorable, pushes: Sequence[float], accept: Callable[[StepRecord], bool]
                 ) -> Left | None:
    """From the converged saddle ``found`` (its ``negative_directions`` > 0), the first of the
    states Newton reaches from it pushed along :func:`unstable_mode` by each of ``pushes`` (um,
    the push's largest nodal move), one way and then the other, that converges with fewer negative
    directions and that ``accept`` keeps: a :class:`Switch`, the fields left there. Where no push
    lands on such a state the fields go back to the saddle (``saddle`` restored and solved from
    again, so that what a solve keeps beside them is the saddle's too). None where there is no
    mode (no solve made)."""
    found_mode = unstable_mode(problem)
    if found_mode is None:
        return None
    curvature, mode = found_mode
    step = problem.x.duplicate()
    spent: StepRecord | None = None
    try:
        problem.join(mode.getArray(readonly=True), [0.0] * problem.n_extra, step)
        for push in pushes:
            for sign in (1.0, -1.0):
                saddle.restore(problem)
                problem.read_fields(problem.x)
                problem.x.axpy(sign * push, step)
                problem.write_fields(problem.x)
                record = solve_step()
                spent = record if spent is None else spent.then(record)
                fewer = record.negative_directions is not None and record.negative_directions < found.negative_directions
                logger.debug("    pushed %+g um along the mode of curvature %.3e: %s, %s negative directions",
                             sign * push, curvature, "converged" if record.converged else "failed",
                             record.negative_directions)
                if record.converged and fewer and accept(record):
                    # a warning, so that run.log keeps it: the run's path changed branch here
                    logger.warning("  left the saddle: pushed %+g um along its unstable mode (curvature %.3e), "
                                   "%d -> %d negative directions", sign * push, curvature, found.negative_directions,
                                   record.negative_directions)
                    return Left(spent, Switch(record, sign * push, curvature))
        # back at the saddle, and every state a solve keeps beside the fields (the penalty membrane's
        # springs, self-contact's pairs) made there again by a solve from it
        saddle.restore(problem)
        problem.read_fields(problem.x)
        back = solve_step()
        return Left(back if spent is None else spent.then(back), None)
    finally:
        step.destroy()
        mode.destroy()
