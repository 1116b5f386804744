"""Solver errors: what a failed or refused solve raises, and the one-line reason of a bug.

Owns the solver's exceptions (the scene's PETSc options refused, a load step that failed
even at the smallest step, a bug inside a SNES callback), :class:`ModelLimit`, the base of
every located limit of the model (a run that reaches one ends ``stopped``, not ``failed``), the
reason codes of a step whose contact sweeps did not settle, of a solve stopped from outside and
of one that converged to a state the model refuses or stalled against the self-contact's step
limit, the exit status of a parallel job aborted at a bug inside a callback, and
:func:`internal_error_reason`, the one formatter of where an exception was raised that the run
and the study use for a run stopped by a bug.
"""

from __future__ import annotations

import traceback

ACTIVE_SET_UNSETTLED = -200
"""``StepRecord.reason`` of a step whose contact sweeps did not settle."""

CALLBACK_FAILED = -100
"""``StepRecord.reason`` of a solve that PETSc stopped inside a callback (e.g. the factorisation)."""

STOPPED = -300
"""``StepRecord.reason`` of a solve ended from outside (``EquilibriumProblem.stop_requested``): no failure."""

INADMISSIBLE = -400
"""``StepRecord.reason`` of a solve that converged to a state an energy term refuses
(``EnergyTerm.admissible``: a surface through itself): failed, so that the step is cut."""

UNHELD = -500
"""``StepRecord.reason`` of a solve whose energy terms' held choices did not settle
(``EnergyTerm.hold``): every held solve converged, and the choices made afresh at its end left
the residual unconverged, ``HELD_SOLVES`` times."""

LIMIT_STALLED = -600
"""``StepRecord.reason`` of a solve whose Newton steps the energy terms' limit shortened
``LIMITED_STALL`` times in a row while |R| fell by less than half (``solver.bordered``)."""

ABORTED = 70
"""The exit status of a parallel job aborted at a bug inside a SNES callback on one of its ranks
(the others wait inside PETSc's solve for it and cannot be told)."""


REASONS = {
    -1: "the residual left its domain", -2: "too many residual evaluations", -3: "the linear solve failed",
    -4: "a NaN or Inf in the residual (an inverted element, ln det F of a negative, or a Gent solid at its limit material.jm)",
    -5: "no convergence within snes_max_it iterations", -6: "the line search failed", -7: "an inner solve failed",
    -8: "a local minimum of |R| that is not a solution", -9: "|R| grew past snes_divergence_tolerance",
    -10: "the Jacobian left its domain", -11: "the trust region shrank to nothing",
    CALLBACK_FAILED: "PETSc stopped inside a callback (e.g. the factorisation failed)",
    ACTIVE_SET_UNSETTLED: "the contact active set did not settle",
    STOPPED: "the solve was stopped from outside (a signal)",
    UNHELD: "the self-contact's pairs did not settle (each solve on its pairs' features converged, the features "
            "picked again at its end did not)",
    LIMIT_STALLED: "Newton stalled against the self-contact's step limit (its steps shortened again and again, "
                   "|R| not falling)",
    INADMISSIBLE: "it converged with a surface through itself (a node behind a facing part of its surface, past "
                  "self_contact.depth)",
}
"""SNES's reasons for a failed solve (and the two of this package), in words."""


def reason_text(reason: int) -> str:
    """'SNES reason -4: a NaN or Inf in the residual ...': the number and what it means."""
    words = REASONS.get(int(reason))
    return f"SNES reason {reason}" + (f": {words}" if words else "")


class SolverOptionsError(ValueError):
    """PETSc refused the scene's solver options."""



class ModelLimit(RuntimeError):
    """The run reached a located limit of the model, not a failure of the solver or the code: a
    cell folded at a node (the stepper's located fold), det Fa <= 0 (the wedge), the paper's
    shortening at omega_el = 1, a crease of the basal surface. The message says which and where;
    ``what`` names the limit in a few words (run.json's ``limit``). A run that raises one ends
    with status ``stopped`` (``runs.runner``): the runner classifies by this type, never by the
    message's text. Going on needs another scene, not another solve."""

    what = "the model's limit"

    def __init__(self, message: str, what: str | None = None):
        super().__init__(message)
        if what is not None:
            self.what = what


class SolverDivergedError(RuntimeError):
    """A load step failed even at the smallest allowed step."""


class CallbackError(RuntimeError):
    """A Python exception inside a SNES callback that is not a numerical failure: a bug.

    PETSc turns any exception in a callback into a failed solve; this one must not be
    taken for a hard load step (cut and retried), so ``EquilibriumProblem.solve`` re-raises
    it and the run stops at once. The message names the callback and the innermost frame;
    the full traceback is kept in ``traceback``.
    """

    def __init__(self, where: str, exc: BaseException):
        super().__init__(f"{type(exc).__name__} in the {where} callback{raised_at(exc)}: {exc}")
        self.traceback = "".join(traceback.format_exception(exc))


def raised_at(exc: BaseException) -> str:
    """' at file:line (function)' of the innermost frame an exception came from ('' if none)."""
    frames = traceback.extract_tb(exc.__traceback__)
    return f" at {frames[-1].filename.rsplit('/', 1)[-1]}:{frames[-1].lineno} ({frames[-1].name})" if frames else ""


def internal_error_reason(err: BaseException) -> str:
    """The one-line reason of a run stopped by a bug: the exception and where it was raised."""
    if isinstance(err, CallbackError):
        return f"internal error: {err}"
    return f"internal error: {type(err).__name__}{raised_at(err)}: {err}"
