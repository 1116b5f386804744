"""The solver's extension points: a reduction of the displacement unknowns and a global constraint.

Owns the two Protocols the bordered Newton problem (``bordered.EquilibriumProblem``) is
written against, and the identity reduction used when nothing is reduced:

- :class:`Reduction`: maps the Newton unknowns q to the displacement field and back, and
  reduces the residual, the matrix and vectors of the displacement block (contact replaces
  a held node's components by its surface parameters: ``model.contact``). It may add its
  own nodal terms (a penalty) and has a state that a failed load step restores.
- :class:`Constraint`: one global unknown (a multiplier) with a scalar equation, bordering
  the displacement block (the yolk volume: ``model.yolk``).
- :class:`EnergyTerm`: nodal terms of an energy outside the UFL forms, added to the assembled
  residual and matrix before they are reduced (self-contact: ``model.self_contact``).
- :class:`NewtonState`: fields the Newton matrix is built from that Newton carries from iterate to
  iterate, not functions of the iterate (the reduced rule's pressure: ``model.pressure``).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from dolfinx import fem


class Reduction(Protocol):
    """What the bordered problem asks of a reduction of the displacement unknowns."""

    def to_u(self, q: np.ndarray, u: fem.Function, n_owned: int) -> None:
        """Write the displacement of the Newton unknowns q (owned dofs) into u, ghosts too."""

    def from_u(self, u: fem.Function, n_owned: int) -> np.ndarray:
        """The Newton unknowns of the displacement u (the reduction may rebase here)."""

    def rebase(self, u: fem.Function, q: np.ndarray) -> None:
        """Move the reduction's base to u and set q to its coordinates there (before an iteration)."""

    def reduce_residual(self, b: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The reduced residual of the assembled residual b at q."""

    def reduce_matrix(self, K: Any) -> Any:
        """The reduced matrix of K (K itself when nothing is reduced)."""

    def reduce_vector(self, vec: Any, out: Any) -> Any:
        """The reduced vector of ``vec`` (into ``out``, or ``vec`` itself when nothing is reduced)."""

    def add_residual(self, u: fem.Function, b: np.ndarray) -> None:
        """Add the reduction's own nodal residual terms to b (a penalty), in place."""

    def add_jacobian(self, u: fem.Function, K: Any) -> None:
        """Add the reduction's own nodal Jacobian terms to the assembled K."""

    def save_state(self) -> Any:
        """The state a load step changes (the contact active set), for :meth:`restore_state`."""

    def restore_state(self, state: Any) -> None:
        """Put back a state of :meth:`save_state` (a failed step is undone)."""

    def correct_step(self, problem: Any, step: Any) -> None:
        """Change the Newton step ``step`` (x - step is the next iterate; the fields at x) in place
        where the reduction's own terms are not smooth (one-sided springs): the step of the
        piecewise-linear model, found with ``problem.back_solve_columns`` (the factorisation of x). Nothing
        when the reduction has no such terms."""


class EnergyTerm(Protocol):
    """An energy's gradient and Hessian, added to the displacement block as assembled (before the
    reduction, so the null-space membrane reduces them with the rest)."""

    def add_residual(self, u: fem.Function, b: np.ndarray) -> None:
        """Add the term's gradient to the owned rows of b, in place (Dirichlet rows are reset after)."""

    def add_jacobian(self, u: fem.Function, K: Any) -> None:
        """Add the term's Hessian to the assembled K (owned rows; K assembled again on return)."""

    def step_fraction(self, start: np.ndarray, trial: np.ndarray) -> float:
        """The largest share in (0, 1] of a Newton step from ``start`` to ``trial`` (u's local
        values at the step's two ends) that the term allows, the same on every rank: a surface
        that would pass through itself is stopped in front of it, where the term can still see it."""

    def hold(self, on: bool) -> None:
        """``on``: make the energy a smooth function for one Newton solve (the choices it makes from
        the state, such as a contact pair's closest feature, kept from the state where each was first
        made); off: made afresh at every state. The solve ends when the energy of the choices made
        afresh at its end has a converged gradient too."""

    def admissible(self, u: fem.Function, start: np.ndarray) -> bool:
        """Whether the converged state is one the term allows, reached from ``start`` (a copy of
        u's local values when the solve began); the same answer on every rank. A residual of zero
        does not prove that no surface passed through itself."""

    def settled(self, before: np.ndarray, after: np.ndarray) -> bool:
        """Whether a held solve that moved u's local values from ``before`` to ``after`` (two held
        solves' ends) moved them by less than the term resolves, so that the choices made afresh
        at the end, which changed, are changes of a C1 energy's Hessian at a state that the next
        solve moves by less than that: the same answer on every rank. A term without choices
        (smooth) is settled whenever it is asked."""


class NewtonState(Protocol):
    """Fields that the Jacobian's forms read and that Newton updates itself: set at a solve's start
    from the state it starts at, moved to every iterate before its Jacobian is assembled."""

    def reset(self, u: fem.Function) -> None:
        """At the start of a solve, from the fields ``u`` it starts at."""

    def advance(self, u: fem.Function) -> None:
        """Before the Jacobian at the iterate ``u``."""


class Constraint(Protocol):
    """One global constraint c(u, lambda) = 0 with its multiplier, bordering the displacement block.

    The constraint's term in the residual is linear in ``multiplier``:
    R = R|_(lambda=0) + lambda B with B the assembled ``border_form``; its row dc/du is B
    transposed (the system is symmetric), dc/dlambda is :meth:`diagonal`.
    """

    multiplier: fem.Constant
    border_form: Any  # dR/dlambda as a compiled vector form

    def value(self, multiplier: float) -> float:
        """c(u, lambda) at the current fields."""

    def diagonal(self) -> float:
        """dc/dlambda (the penalty's compliance; 0 for an exact constraint)."""


class IdentityReduction:
    """No contact: the Newton unknowns are the displacement dofs themselves."""

    def to_u(self, q: np.ndarray, u: fem.Function, n_owned: int) -> None:
        u.x.array[:n_owned] = q
        u.x.scatter_forward()

    def from_u(self, u: fem.Function, n_owned: int) -> np.ndarray:
        return u.x.array[:n_owned].copy()

    def rebase(self, u, q) -> None:
        pass

    def reduce_residual(self, b: np.ndarray, q: np.ndarray) -> np.ndarray:
        return b

    def reduce_matrix(self, K):
        return K

    def reduce_vector(self, vec, out):
        return vec

    def save_state(self):
        return None

    def restore_state(self, state) -> None:
        pass

    def correct_step(self, problem, step) -> None:
        pass

    def add_residual(self, u, b: np.ndarray) -> None:
        pass

    def add_jacobian(self, u, K) -> None:
        pass
