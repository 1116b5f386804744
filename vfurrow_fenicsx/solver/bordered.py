"""The bordered Newton problem of one load step: PETSc SNES on [K B; B^T D].

Owns the Newton system. The unknowns are the displacement dofs followed by the global
unknowns of the constraints (the yolk pressure; none without yolk), owned by rank 0. The
Newton matrix is bordered,

    [ K    B ] [du]     K = dR/du (assembled by dolfinx), B = dR/dlambda (assembled vectors),
    [ B^T  D ] [dl]     D = dc/dlambda (the penalty's compliance, 0 for an exact constraint),

and is solved exactly by block elimination with one factorisation of K and one extra
back-solve per constraint (``BorderedSchurPC``). The user's ``ksp_*``/``pc_*``/``mat_*``
options configure the solve with K; ``snes_*`` options configure Newton. The SNES's own
KSP is a fixed ``preonly`` wrapper around that elimination (prefix ``<prefix>bordered_``).

The unknowns of the displacement block pass through a :class:`~.reduction.Reduction`
(``IdentityReduction`` without contact; ``model.contact.ContactConstraints`` replaces held
nodes' components by surface parameters): K and R are reduced before the solve, and
``snes_update`` lets the reduction move its frames to the current iterate before every
Newton iteration.

Energy terms (:class:`~.reduction.EnergyTerm`, self-contact) add their gradient and Hessian to
the displacement block, shorten each Newton step before it is taken (SNES's line-search pre-check)
and hold the choices they make from the state (a contact pair's feature) through a solve: one
load step is then up to ``HELD_SOLVES`` SNES solves, each on the choices held from its start,
until the choices made afresh at the converged state leave the residual converged too, or a solve
moves the state by less than every term resolves (``EnergyTerm.settled``). A solve
whose steps the limit shortens ``LIMITED_STALL`` times in a row without |R| halving fails
(``LIMIT_STALLED``): a far iterate the limit keeps inside the body, not a path to a solution.

The SNES callbacks are public (``snes_residual``, ``snes_jacobian``, ``snes_update``), as are
the moves between the fields and a Newton vector (``write_fields``, ``read_fields``,
``forget_point``): tests check the Jacobian against finite differences through them and
benchmarks time them.

PETSc options live in the global database only while PETSc reads them (``setFromOptions``
at construction, and every set-up of the linear solver, where MUMPS reads its ``mat_mumps_*``
controls), under a prefix of this problem's own, as dolfinx's ``NonlinearProblem`` keeps
them; :meth:`EquilibriumProblem.destroy` frees every PETSc object the problem made.
:func:`unread_options` sets the same solvers up on a tiny identity matrix to learn which
options PETSc does not read; :func:`rejected` is PETSc's refusal of options in one line.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import itertools
import logging
import re
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from .errors import ABORTED, CALLBACK_FAILED, INADMISSIBLE, LIMIT_STALLED, STOPPED, UNHELD, CallbackError, SolverOptionsError
from .nullspace import orthonormal_copies, rigid_body_modes
from .reduction import Constraint, EnergyTerm, IdentityReduction, NewtonState, Reduction

_ids = itertools.count()
logger = logging.getLogger(__name__)


@contextlib.contextmanager
def _in_database(prefix: str, petsc_options: dict[str, Any], read: set[str] | None = None):
    """``petsc_options`` in PETSc's global database under ``prefix`` while PETSc reads them; removed
    on the way out, whatever happens. The names PETSc read meanwhile are added to ``read``."""
    opts = PETSc.Options()
    for key, value in petsc_options.items():
        if isinstance(value, bool):  # a bare flag: PETSc reads viewers (monitors) from the value
            value = "" if value else "false"
        opts[prefix + key] = value
    try:
        yield
    finally:
        for key in petsc_options:
            if read is not None and opts.used(prefix + key):
                read.add(key)
            opts.delValue(prefix + key)


REFUSED_AT_SET_UP = (56, 62, 63, 86, 92)
"""PETSc's error codes of a set-up that refuses an option's value (not supported, a wrong or out-of-range
argument, an unknown type, no such factorisation package), unlike a solver that cannot set up on a 1 x 1
matrix (e.g. fieldsplit's wrong state, 77), which says nothing of the options."""

HELD_SOLVES = 8
"""Newton solves of one step at most, each with the energy terms' choices held (``EnergyTerm.hold``)
from its start: a solve that converges on them is taken when the choices made afresh at its end
leave the residual converged too, or when it moved the state by less than every term resolves
(``EnergyTerm.settled``: the choices then change where they meet, and the state no more than
that), else the next solve starts there on those."""

LIMITED_STALL = 5
"""Successive Newton steps the energy terms' limit shortened (``EnergyTerm.step_fraction``) over
which |R| must fall by half: else the solve has stalled against the limit and fails
(``LIMIT_STALLED``), so that the step is cut. Without the limit such a Newton step would leave the
body: the 2.25 um graded full 3D body's step to tau 0.76 goes NaN (an inverted element) at its
third iterate without self-contact, and with it crawled on at |R| 2.2e6, its steps shortened to
0.0001-0.19, until snes_max_it (bench/README.md section 13a)."""

BRANCH_PREFIX = "branch_"
"""The options prefix, within a problem's, of the eigensolver that finds a saddle's unstable mode
(``solver.branching``, ``load.branch: stable``): ``solver.petsc_options`` keys ``branch_eps_*``
(SLEPc's EPS options: ``branch_eps_tol``, ``branch_eps_max_it``, ``branch_eps_view``)."""

READ_AT_SOLVE = re.compile(r"(^|_)view(_|$)")
"""Options PETSc reads only at the end of a solve (``ksp_view``, ``snes_view_pre``, ...): taken as read."""


def unread_options(petsc_options: dict[str, Any], comm: MPI.Comm) -> list[str]:
    """The names of ``petsc_options`` that PETSc does not read when it sets up the Newton solver
    and the linear solver of :class:`EquilibriumProblem` (misspelt, or of no solver here), in
    their order. The solvers are set up on a one-row-per-rank identity matrix, so that the
    factorisation reads its options too (MUMPS's ``mat_mumps_*``); collective on ``comm``.
    Raises :class:`SolverOptionsError` (one line) for a value PETSc refuses."""
    prefix = f"vf{next(_ids)}_"
    identity = PETSc.Mat().createAIJ(((1, None), (1, None)), nnz=1, comm=comm)
    row = identity.getOwnershipRange()[0]
    identity.setValue(row, row, 1.0)
    identity.assemble()
    ksp, snes = PETSc.KSP().create(comm), PETSc.SNES().create(comm)
    read: set[str] = set()
    try:
        ksp.setOptionsPrefix(prefix)
        ksp.setOperators(identity)
        snes.setOptionsPrefix(prefix)
        snes.getKSP().setOptionsPrefix(prefix + "bordered_")
        with _in_database(prefix, petsc_options, read):
            for what, set_from_options in (("linear solver", ksp.setFromOptions), ("Newton", snes.setFromOptions)):
                try:
                    set_from_options()
                except PETSc.Error as err:
                    raise SolverOptionsError(rejected(what, err, petsc_options)) from None
            if any(k.startswith(BRANCH_PREFIX) for k in petsc_options):  # SLEPc only where it is asked for
                from slepc4py import SLEPc

                eps = SLEPc.EPS().create(comm)
                try:
                    eps.setOptionsPrefix(prefix + BRANCH_PREFIX)
                    eps.setFromOptions()
                except PETSc.Error as err:
                    raise SolverOptionsError(rejected("unstable mode's eigensolver", err, petsc_options)) from None
                finally:
                    eps.destroy()
            try:
                ksp.setUp()
            except PETSc.Error as err:
                if err.ierr in REFUSED_AT_SET_UP:  # else a solver that cannot set up on a 1 x 1 block: no word on it
                    raise SolverOptionsError(rejected("linear solver", err, petsc_options)) from None
                logger.debug("the linear solver does not set up on the identity; mat_* options taken as read")
                read.update(k for k in petsc_options if k.startswith("mat_"))
    finally:
        for obj in (ksp, snes, identity):
            obj.destroy()
    return [k for k in petsc_options if k not in read and not READ_AT_SOLVE.search(k)]


def rejected(what: str, err: PETSc.Error, petsc_options: dict[str, Any]) -> str:
    """One line for options PETSc refused: the options whose value PETSc names, and PETSc's reason
    (its last message line; the call stack before it is PETSc's internals)."""
    lines = [ln.split("]", 1)[-1].strip() for ln in str(err).splitlines()]
    lines = [ln for ln in lines if ln and "() at " not in ln and not ln.startswith("error code")]
    reason = re.sub(r":? *https?://\S+", "", lines[-1] if lines else str(err).splitlines()[0]).strip()
    # a value as a word of its own: not the 0 of "1.0", but the -5 of "tolerance -5. must be"
    named = [f"{k}={v}" for k, v in petsc_options.items()
             if str(v).strip() and re.search(rf"(?<![\w.+-]){re.escape(str(v).strip())}(?!\w|\.\d)", reason)]
    kinds = {"PC type": "pc_type", "KSP type": "ksp_type", "SNES type": "snes_type",
             "Line Search type": "snes_linesearch_type"}  # "Unable to find requested PC type hypre"
    typed = [f"{k}={petsc_options[k]}" for words, k in kinds.items() if f"requested {words}" in reason and k in petsc_options]
    named = typed or named
    which = f" ({', '.join(named)})" if named and len(named) < len(petsc_options) else ""
    return f"solver.petsc_options{which}: PETSc rejected the {what} options: {reason}"


def _callback(where: str):
    """Wrap a SNES/KSP callback: PETSc's own errors (a failed factorisation, ...) stay
    numerical failures that cut the step; any other exception is recorded as a bug."""

    def wrap(fn):
        @functools.wraps(fn)
        def guarded(self, *args):
            try:
                return fn(self, *args)
            except PETSc.Error:
                raise
            except Exception as exc:
                problem = getattr(self, "p", self)
                if problem.callback_error is None:
                    problem.callback_error = CallbackError(where, exc)
                if problem.comm.size > 1:
                    _abort(problem.comm, problem.callback_error)
                raise
        return guarded
    return wrap


def _abort(comm: MPI.Comm, error: CallbackError) -> None:
    """End every rank of a parallel run at a bug inside a callback. The other ranks are inside
    PETSc's solve, in a collective operation this rank will never join, and nothing can tell them
    (they would wait for ever): the job is aborted, the steps converged before it kept."""
    sys.stderr.write(f"rank {comm.rank}: {error}\n{error.traceback}"
                     f"rank {comm.rank}: the other ranks wait inside PETSc's solve for this one, so the job is "
                     f"aborted (exit status {ABORTED}); the run's folder keeps its steps converged before\n")
    sys.stderr.flush()
    comm.Abort(ABORTED)


@dataclass
class StepRecord:
    """What one converged (or failed) SNES solve did."""

    converged: bool
    reason: int
    iterations: int
    residuals: list[float]
    linear_solves: int
    wall: float
    # the energy's directions of negative curvature at the solve's last factorisation
    # (EquilibriumProblem.negative_directions); None where the linear solver does not tell
    negative_directions: int | None = None

    def then(self, later: StepRecord) -> StepRecord:
        """This solve followed by ``later`` (an active-set sweep's): the later outcome, the sums, the
        later factorisation's negative directions (this one's if the later made none)."""
        negative = self.negative_directions if later.negative_directions is None else later.negative_directions
        return StepRecord(later.converged, later.reason, self.iterations + later.iterations,
                          self.residuals + later.residuals, self.linear_solves + later.linear_solves,
                          self.wall + later.wall, negative)

    def unsettled(self, reason: int) -> StepRecord:
        """This record, failed with ``reason`` (its active set did not settle)."""
        return dataclasses.replace(self, converged=False, reason=reason)


class BorderedOperator:
    """MATPYTHON context: y = [K x_u + B x_l ; B^T x_u + D x_l]."""

    def __init__(self, problem: EquilibriumProblem):
        self.p = problem

    @_callback("bordered operator")
    def mult(self, mat, x, y):
        p = self.p
        p.split(x, p._xu, p._xl)
        p.Kr.mult(p._xu, p._yu)
        yl = np.zeros(p.n_extra)
        for i, b in enumerate(p.borders_r):
            p._yu.axpy(p._xl[i], b)
            yl[i] = b.dot(p._xu) + p.diagonals[i] * p._xl[i]
        p.join(p._yu.getArray(readonly=True), yl, y)

    # the bordered matrix is symmetric (K is a Hessian, its border B with B^T: tests/solver/test_symmetry.py),
    # and PETSc's trust region (snes_type: newtontr) takes its Cauchy point along J^T F
    multTranspose = mult


class BorderedSchurPC:
    """PCPYTHON context: exact block elimination of the bordered system."""

    def __init__(self, problem: EquilibriumProblem):
        self.p = problem

    def setUp(self, pc):
        pass

    @_callback("block elimination")
    def apply(self, pc, r, y):
        p = self.p
        p.split(r, p._xu, p._xl)
        p.ksp.solve(p._xu, p._yu)  # z0 = K^-1 r_u
        p.linear_solves += 1
        if p.n_extra == 0:
            p.join(p._yu.getArray(readonly=True), (), y)
            return
        p.prepare_schur()
        rhs = np.array([p._xl[i] - b.dot(p._yu) for i, b in enumerate(p.borders_r)])
        dl = np.linalg.solve(p._schur, rhs)
        for i, z in enumerate(p._kinv_b):
            p._yu.axpy(-dl[i], z)
        p.join(p._yu.getArray(readonly=True), dl, y)


class EquilibriumProblem:
    """Newton for R(u, lambda) = 0 with global constraints c_i(u, lambda_i) = 0.

    ``residual`` is the UFL residual of the displacement block (constraint terms included,
    each written with its constraint's ``multiplier`` Constant). Each constraint
    (:class:`~.reduction.Constraint`) gives ``border_form`` (dR/dlambda_i as a vector form),
    ``value(lambda_i)`` and ``diagonal()``; its row dc/du is the border transposed (the
    system is symmetric). A constraint's term must be linear in its multiplier,
    R = R|_(lambda=0) + sum_i lambda_i B_i: the residual is assembled that way, so the
    borders B_i come with it and the Jacobian at the same point reuses them (one pass over
    the yolk's facets per Newton point, not two).
    """

    def __init__(self, u: fem.Function, residual, jacobian, bcs: Sequence[fem.DirichletBC],
                 constraints: Sequence[Constraint], petsc_options: dict[str, Any], reduction: Reduction | None = None,
                 terms: Sequence[EnergyTerm] = (), states: Sequence[NewtonState] = ()):
        self.u, self.bcs, self.constraints = u, list(bcs), list(constraints)
        self.states = list(states)
        self.reduction: Reduction = reduction or IdentityReduction()
        self.terms = list(terms)
        V = u.function_space
        self.comm = V.mesh.comm
        # the constraint terms leave the residual form (replaced by their zero multipliers,
        # UFL drops the integrals) and come back as sum_i lambda_i B_i in assemble_residual
        self.F_form = fem.form(ufl.replace(residual, {c.multiplier: 0.0 for c in self.constraints}))
        # a Jacobian of several forms is their sum, assembled one after the other into K: the reduced
        # volumetric rule's matrix (model.pressure) compiled into one form with the rest came out
        # 1e-3 off the sum of the two assembled apart (ffcx 0.11, cause not found), apart it is exact
        parts = list(jacobian) if isinstance(jacobian, (list, tuple)) else [jacobian]
        self.J_forms = [fem.form(j) for j in parts]
        self.J_form = self.J_forms[0]  # its sparsity holds every part's (the same cells and dofs)
        self.border_forms = [c.border_form for c in self.constraints]
        self.n_extra = len(self.constraints)
        imap = V.dofmap.index_map
        self.n_owned = imap.size_local * V.dofmap.index_map_bs
        self.n_global = imap.size_global * V.dofmap.index_map_bs
        rank0 = self.comm.rank == 0
        n_local = self.n_owned + (self.n_extra if rank0 else 0)
        self.prefix = f"vf{next(_ids)}_"
        self.petsc_options = dict(petsc_options)
        self.x = PETSc.Vec().createMPI((n_local, self.n_global + self.n_extra), comm=self.comm)
        self.F = self.x.duplicate()
        self.K = fem_petsc.create_matrix(self.J_form)
        self.b_u = fem_petsc.create_vector(V)
        self.borders = [fem_petsc.create_vector(V) for _ in self.constraints]
        self.Kr, self.borders_r = self.K, self.borders  # the reduced system (the same without contact)
        self._borders_store = [b.duplicate() for b in self.borders]
        self._residual_state: np.ndarray | None = None
        self._fields_x: np.ndarray | None = None
        self.diagonals = np.zeros(self.n_extra)
        self._xu, self._yu = self.b_u.duplicate(), self.b_u.duplicate()
        self._xl = np.zeros(self.n_extra)
        self._kinv_b = [b.duplicate() for b in self.borders]  # K^-1 B, once per Jacobian
        self._kinv_b_ready, self._schur = False, None
        self._factorised = False  # a Jacobian set up in the linear solver (predict needs one)
        self.linear_solves = 0
        self.callback_error: CallbackError | None = None
        # polled collectively at every Newton iteration; True ends the solve there (reason STOPPED)
        self.stop_requested: Callable[[], bool] | None = None
        self._stopped = False
        self._history: list[float] = []
        # |R| whose rtol share the solves converge to while it is set (the load stepper's, for a
        # step from a predicted start: its unpredicted start's); None: each solve's first |R|, as SNES's test
        self.reference_norm: float | None = None
        # the Newton steps the terms' limit shortened in a row, and |R| where the first of them began
        self._limited: tuple[int, float] = (0, 0.0)
        self.pin_residual: np.ndarray | None = None
        self._pin_dofs = np.zeros(0, dtype=np.int32)
        self.rigid_modes: list[PETSc.Vec] = []
        self._reduced_modes: list[PETSc.Vec] = []
        self._near_nullspace = None
        try:
            self._create_solvers(n_local)
        except BaseException:
            self.destroy()  # no half-made problem leaves objects behind
            raise

    def options(self):
        """The scene's PETSc options in the global database, under this problem's prefix, while
        PETSc reads them; removed on the way out, whatever happens."""
        return _in_database(self.prefix, self.petsc_options)

    def _create_solvers(self, n_local: int) -> None:
        # the linear solve with K: the user's ksp_/pc_/mat_ options
        self.ksp = PETSc.KSP().create(self.comm)
        self.ksp.setOptionsPrefix(self.prefix)
        self.ksp.setOperators(self.K)
        with self.options():
            try:
                self.ksp.setFromOptions()
            except PETSc.Error as err:
                raise SolverOptionsError(rejected("linear solver", err, self.petsc_options)) from None
        # smoothed aggregation needs the rigid body modes to coarsen elasticity well
        if self.ksp.getPC().getType() == "gamg":
            self.rigid_modes = rigid_body_modes(self.u.function_space)
        self._reduced_modes = [z.duplicate() for z in self.rigid_modes]
        # Newton on the bordered system
        self.J = PETSc.Mat().createPython(((n_local, self.n_global + self.n_extra),) * 2,
                                          BorderedOperator(self), comm=self.comm)
        self.J.setUp()
        self.snes = PETSc.SNES().create(self.comm)
        self.snes.setOptionsPrefix(self.prefix)
        self.snes.setFunction(self.snes_residual, self.F)
        self.snes.setJacobian(self.snes_jacobian, self.J, self.J)
        self.snes.setUpdate(self.snes_update)
        self._trial_x = self.x.duplicate()
        self.snes.setLineSearchPreCheck(self.snes_precheck)
        outer = self.snes.getKSP()
        outer.setOptionsPrefix(self.prefix + "bordered_")
        outer.setType("preonly")
        outer.getPC().setType("python")
        outer.getPC().setPythonContext(BorderedSchurPC(self))
        with self.options():
            try:
                self.snes.setFromOptions()
            except PETSc.Error as err:
                raise SolverOptionsError(rejected("Newton", err, self.petsc_options)) from None
        self.snes.setMonitor(self._monitor)

    @_callback("monitor")
    def _monitor(self, snes, it, norm) -> None:
        self._history.append(float(norm))
        logger.debug("      newton %2d  |R| %.3e", it, norm)
        if it == 0:  # each of a step's held solves counts its own shortened steps
            self._limited = (0, 0.0)
        # the monitor runs after SNES's own test and before it checks the reason, on every rank:
        # a reason set here ends the solve at once, with PETSc's state intact (a converged one stays)
        if self.stop_requested is not None and self.stop_requested() and snes.getConvergedReason() == 0:
            self._stopped = True
            snes.setConvergedReason(STOPPED)
        shortened, since = self._limited
        if shortened >= LIMITED_STALL and norm > 0.5 * since and snes.getConvergedReason() == 0:
            logger.debug("      %d steps in a row shortened by the step limit, |R| from %.3e to %.3e: stalled",
                         shortened, since, norm)
            snes.setConvergedReason(LIMIT_STALLED)

    def set_pins(self, dofs: np.ndarray) -> None:
        """Displacement dofs (blocked, local) whose unconstrained residual is the pin reaction."""
        self._pin_dofs = np.asarray(dofs, dtype=np.int32)

    # ------------------------------------------------------------------ vector layout
    def split(self, x, xu, xl) -> None:
        """A Newton vector x into its displacement block xu and (on every rank) the global unknowns xl."""
        a = x.getArray(readonly=True)
        xu.getArray()[:] = a[: self.n_owned]
        extra = a[self.n_owned:] if self.comm.rank == 0 else None
        xl[:] = self.comm.bcast(extra, root=0) if self.n_extra else []

    def join(self, u_values, extra, y) -> None:
        """Write the displacement block and (on rank 0) the global unknowns into y."""
        a = y.getArray()
        a[: self.n_owned] = u_values
        if self.comm.rank == 0 and self.n_extra:
            a[self.n_owned:] = extra

    def write_fields(self, x) -> None:
        """The fields (u through the reduction, the multipliers) at the Newton vector x."""
        a = x.getArray(readonly=True)
        # SNES asks for the same point several times per iteration (residual, update,
        # Jacobian); the reduction's projections and frames are not free, so skip repeats
        same = self._fields_x is not None and np.array_equal(self._fields_x, a)
        if self.comm.allreduce(same, op=MPI.LAND):
            return
        self._fields_x = a.copy()
        self.reduction.to_u(a[: self.n_owned], self.u, self.n_owned)
        extra = self.comm.bcast(a[self.n_owned:] if self.comm.rank == 0 else None, root=0)
        for c, value in zip(self.constraints, extra):
            c.multiplier.value = value

    def read_fields(self, x) -> None:
        """The Newton vector x of the current fields (the reduction rebases there)."""
        lam = [float(c.multiplier.value) for c in self.constraints]
        self.join(self.reduction.from_u(self.u, self.n_owned), lam, x)
        self._fields_x = x.getArray(readonly=True).copy()

    def forget_point(self) -> None:
        """Make the next :meth:`write_fields` write the fields even at the same point (benchmarks)."""
        self._fields_x = None

    # ------------------------------------------------------------------ SNES callbacks
    def assemble_residual(self) -> None:
        """R(u) into b_u (bcs applied) and the borders B_i (bc rows zero), at the current fields."""
        b = self.b_u
        for vec, form in zip([b, *self.borders], [self.F_form, *self.border_forms]):
            with vec.localForm() as loc:
                loc.set(0.0)
            fem_petsc.assemble_vector(vec, form)
            vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        for vec, c in zip(self.borders, self.constraints):
            b.axpy(float(c.multiplier.value), vec)  # the constraint terms: R = R|_(lambda=0) + sum lambda_i B_i
            fem_petsc.set_bc(vec, self.bcs, alpha=0.0)
        self.reduction.add_residual(self.u, b.getArray())
        for term in self.terms:
            term.add_residual(self.u, b.getArray())
        if len(self._pin_dofs):
            self.pin_residual = b.getArray(readonly=True)[self._pin_dofs].copy()
        fem_petsc.set_bc(b, self.bcs, x0=self.u.x.petsc_vec, alpha=-1.0)
        self._residual_state = self.u.x.array.copy()

    @_callback("residual")
    def snes_residual(self, snes, x, F) -> None:
        """SNES function: the reduced residual and the constraint values at x into F."""
        self.write_fields(x)
        self.assemble_residual()
        q = x.getArray(readonly=True)[: self.n_owned]
        reduced = self.reduction.reduce_residual(self.b_u.getArray(readonly=True), q)
        self.join(reduced, [c.value(float(c.multiplier.value)) for c in self.constraints], F)

    @_callback("update")
    def snes_update(self, snes, step) -> None:
        """SNES update, before each Newton iteration: move the reduction's frames to the current iterate."""
        if isinstance(self.reduction, IdentityReduction) or step == 0:
            return  # step 0: solve() has just rebased at this very point
        x = snes.getSolution()
        self.write_fields(x)
        a = x.getArray()
        self.reduction.rebase(self.u, a[: self.n_owned])
        self._fields_x = a.copy()  # the same fields, now at q = 0 from the new base

    @_callback("step limit")
    def snes_precheck(self, x, y) -> None:
        """Before the line search: the reduction's correction of the Newton step y (x - y is the
        next iterate: the one-sided springs' contact set of the linearised step,
        ``Reduction.correct_step``), then y shortened to the share of it along which every energy
        term allows the state (no surface through itself)."""
        self.write_fields(x)  # where SNES is (a repeat: no work)
        if self._factorised:  # (SNES types that never ask for the matrix, e.g. nrichardson, have none to correct with)
            self.reduction.correct_step(self, y)
        if not self.terms:
            return
        start = self.u.x.array.copy()
        self._trial_x.waxpy(-1.0, y, x)
        # the fields stay at the trial: the line search's residual at x - t y writes them again
        # unless t = 1, when they are already there
        self.write_fields(self._trial_x)
        t = min(term.step_fraction(start, self.u.x.array) for term in self.terms)
        shortened, since = self._limited
        self._limited = (shortened + 1, since if shortened else self._history[-1]) if t < 1.0 else (0, 0.0)
        if t < 1.0:
            logger.debug("      step shortened to %.3g of Newton's", t)
            y.scale(t)

    @_callback("Jacobian")
    def snes_jacobian(self, snes, x, J, P) -> None:
        """SNES Jacobian: K assembled and reduced, the borders reduced, the linear solver set up."""
        self.write_fields(x)
        for state in self.states:
            state.advance(self.u)
        stale = self._residual_state is None or not np.array_equal(self._residual_state, self.u.x.array)
        if self.comm.allreduce(stale, op=MPI.LOR):  # the curvature term and the borders need R at this point
            self.assemble_residual()
            self.reduction.reduce_residual(self.b_u.getArray(readonly=True), x.getArray(readonly=True)[: self.n_owned])
        self.assemble_stiffness()
        self.reduction.add_jacobian(self.u, self.K)
        for term in self.terms:
            term.add_jacobian(self.u, self.K)
        self.diagonals[:] = [c.diagonal() for c in self.constraints]  # the borders came with R
        self.Kr = self.reduction.reduce_matrix(self.K)
        self.borders_r = [self.reduction.reduce_vector(b, out) for b, out in zip(self.borders, self._borders_store)]
        if self.rigid_modes:
            self._set_near_nullspace()
        self._kinv_b_ready = False
        self._factorised = True
        self.ksp.setOperators(self.Kr)
        with self.options():  # a new factorisation reads its solver's options (MUMPS's ICNTL)
            self.ksp.setUp()

    def assemble_stiffness(self) -> None:
        """K of the Jacobian's forms at the current fields, Dirichlet rows and columns the identity's."""
        self.K.zeroEntries()
        # dolfinx inserts (does not add) the Dirichlet diagonal after each form: the first form's 1 last,
        # and a flush between a form's insertion and the next one's additions, which PETSc requires
        for form in self.J_forms[1:]:
            fem_petsc.assemble_matrix(self.K, form, bcs=self.bcs, diag=0.0)
            self.K.assemble(PETSc.Mat.AssemblyType.FLUSH)
        fem_petsc.assemble_matrix(self.K, self.J_form, bcs=self.bcs, diag=1.0)
        self.K.assemble()

    def _set_near_nullspace(self) -> None:
        """The rigid body modes of the reduced system (the held nodes' frames) on Kr, for GAMG."""
        modes = [self.reduction.reduce_vector(z, out) for z, out in zip(self.rigid_modes, self._reduced_modes)]
        if self._near_nullspace is not None and modes[0] is self.rigid_modes[0]:
            return  # no reduction: the modes on K do not change
        modes = orthonormal_copies(modes, self.u.function_space)
        if self._near_nullspace is not None:
            self._near_nullspace.destroy()
        self._near_nullspace = PETSc.NullSpace().create(vectors=modes, comm=self.comm)
        for z in modes:
            z.destroy()
        self.Kr.setNearNullSpace(self._near_nullspace)

    def stiffness_scale(self) -> float:
        """The residual of a unit displacement of the stiffest dof at the current fields (collective):
        the largest K_ii, and for each constraint with a compliance D (a penalty) the largest
        B_i^2 / |D|, the diagonal of its rank-one stiffness B D^-1 B^T in the Schur complement.
        Dirichlet rows (K_ii = 1) do not matter against it. The reduction's terms are left out:
        the null-space method removes stiffness, and a penalty's springs are the model's to add."""
        self.assemble_stiffness()
        diagonal = self.K.getDiagonal()
        scale = diagonal.norm(PETSc.NormType.NORM_INFINITY)
        diagonal.destroy()
        for vec, form, c in zip(self._borders_store, self.border_forms, self.constraints):
            compliance = abs(c.diagonal())
            if compliance == 0:
                continue
            with vec.localForm() as loc:
                loc.set(0.0)
            fem_petsc.assemble_vector(vec, form)
            vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            fem_petsc.set_bc(vec, self.bcs, alpha=0.0)
            scale = max(scale, vec.norm(PETSc.NormType.NORM_INFINITY) ** 2 / compliance)
        return float(scale)

    def set_absolute_tolerance(self, atol: float) -> None:
        """SNES's absolute tolerance on |R| (the scene's ``snes_atol`` otherwise)."""
        self.snes.setTolerances(atol=atol)

    @property
    def absolute_tolerance(self) -> float:
        return float(self.snes.getTolerances()[1])

    # ------------------------------------------------------------------ one solve
    def predict(self) -> float:
        """Move the fields along the path's tangent to the load just set: from the converged state
        x of the last load, x - J^-1 F(x, new load), J the bordered matrix Newton factorised
        last (at its last iterate, next to x). As F(x, old load) = 0, F(x, new load) is the
        load's increment of the residual, so this is the tangent dx/dtau = -J^-1 dF/dtau times
        the step, the derivative taken over the step (a chord): one back-solve per
        constraint's border already made, no assembly of J and no factorisation. The reduction corrects it
        as it does a Newton step (the penalty springs' contact set predicted with it) and
        self-contact's step limit shortens it. Nothing happens before a first
        factorisation. Returns |F(x, new load)|, the unpredicted start's |R|."""
        unpredicted = self.residual_norm()
        if not self._factorised:
            return unpredicted
        step = self.F.duplicate()
        try:
            self.back_solve(self.F, step)
            self.snes_precheck(self.x, step)
            self.x.axpy(-1.0, step)
        finally:
            step.destroy()
        self.write_fields(self.x)
        return unpredicted

    def residual_norm(self) -> float:
        """|R| at the current fields (the Newton vector read from them): where SNES would start."""
        self.read_fields(self.x)
        self.snes_residual(None, self.x, self.F)
        return float(self.F.norm())

    def linearise(self) -> None:
        """Assemble and factorise the bordered matrix at the current fields, as a Newton iteration
        there would (the reduction rebased at them first). SNES's last factorisation is of the
        iterate before the converged one: an adjoint wants the matrix of the converged state."""
        self.read_fields(self.x)
        self.snes_residual(None, self.x, self.F)
        self.snes_jacobian(None, self.x, self.J, self.J)

    def newton_vector(self, du: np.ndarray, dl: Sequence[float]) -> PETSc.Vec:
        """A new Newton-layout vector of a gradient in the displacement dofs (owned, unreduced) and the
        constraints' unknowns: the Dirichlet rows zeroed, the displacement part reduced (T^T, the
        locked rows zero), as the borders are. The caller destroys it."""
        vec, out = self.b_u.duplicate(), self.b_u.duplicate()
        try:
            vec.getArray()[:] = du
            fem_petsc.set_bc(vec, self.bcs, alpha=0.0)
            reduced = self.reduction.reduce_vector(vec, out)
            x = self.x.duplicate()
            self.join(reduced.getArray(readonly=True), list(dl), x)
            return x
        finally:
            vec.destroy()
            out.destroy()

    def back_solve(self, rhs: PETSc.Vec, out: PETSc.Vec) -> None:
        """out = J^-1 rhs with the bordered matrix factorised last (a Newton vector's layout: the
        reduced displacement block, then the constraints' unknowns): the block elimination of a
        Newton step, so the yolk's multiplier, the contact's reduction and the pins are J's own. J
        is symmetric (a Hessian), so this is the adjoint solve J^T out = rhs too. One back-solve
        with K per call once the borders' K^-1 B are made (once per factorisation)."""
        self._ensure_factorised()
        BorderedSchurPC(self).apply(None, rhs, out)

    def prepare_schur(self) -> None:
        """K^-1 B of every border and the Schur complement S = D - B^T K^-1 B (m x m), once per
        factorisation (the block elimination's and :meth:`back_solve_columns`' shared part)."""
        if self._kinv_b_ready:
            return
        for b, z in zip(self.borders_r, self._kinv_b):
            self.ksp.solve(b, z)
            self.linear_solves += 1
        self._kinv_b_ready = True
        S = np.diag(self.diagonals).astype(float)
        for i, bi in enumerate(self.borders_r):
            for j, zj in enumerate(self._kinv_b):
                S[i, j] -= bi.dot(zj)
        self._schur = S

    def back_solve_columns(self, columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """J^-1 of m right-hand sides that have a displacement part only: ``columns`` (n_owned, m),
        each in the reduced displacement block's layout (Dirichlet rows zero). The displacement
        parts (n_owned, m) and the constraints' unknowns (n_extra, m, the same on every rank).
        With a direct solver all m go through the factorisation at once (MatMatSolve: about a
        seventh of the time of m back-solves at 10^4 dofs), else one back-solve each."""
        self._ensure_factorised()
        n, m = self.n_owned, columns.shape[1]
        zu = np.zeros((n, m))
        pc = self.ksp.getPC()
        if self.ksp.getType() == "preonly" and pc.getType() in ("cholesky", "lu"):
            rows = ((n, self.n_global), (PETSc.DECIDE, m))
            rhs = PETSc.Mat().createDense(rows, array=np.asfortranarray(columns, dtype=PETSc.ScalarType), comm=self.comm)
            out = PETSc.Mat().createDense(rows, comm=self.comm)
            try:
                out.setUp()
                pc.getFactorMatrix().matSolve(rhs, out)
                zu[:] = out.getDenseArray()
            finally:
                rhs.destroy()
                out.destroy()
        else:
            for j in range(m):
                self._xu.getArray()[:] = columns[:, j]
                self.ksp.solve(self._xu, self._yu)
                zu[:, j] = self._yu.getArray(readonly=True)
        self.linear_solves += m
        if self.n_extra == 0:
            return zu, np.zeros((0, m))
        self.prepare_schur()
        border = np.stack([b.getArray(readonly=True) for b in self.borders_r], axis=1)
        kinv_b = np.stack([z.getArray(readonly=True) for z in self._kinv_b], axis=1)
        dl = np.linalg.solve(self._schur, -self.comm.allreduce(border.T @ zu))
        return zu - kinv_b @ dl, dl

    def negative_directions(self) -> int | None:
        """How many independent directions the energy curves down in at the point of the last
        factorisation, within the constraints (collective): the negative eigenvalues of the Newton
        matrix on the tangent space of c(u) = 0, 0 at a stable equilibrium. By Haynsworth's inertia
        theorem inertia(J) = inertia(K) + inertia(S), S = D - B^T K^-1 B, and the m constraints
        (each D_i <= 0: exact or a penalty) add m negative eigenvalues to J's, so the count is
        neg(K) + neg(S) - m: K's from the LDL^T factorisation's negative pivots (MUMPS's INFOG(12)),
        S's from its m x m matrix. None where the factorisation does not count them: a linear solver
        other than MUMPS's Cholesky, a failed factorisation, or several ranks without
        ``mat_mumps_icntl_13: 1`` (MUMPS's parallel root node, ScaLAPACK's, keeps its pivots' signs
        to itself: PETSc's MatGetInertia refuses it too)."""
        if not self._factorised:
            return None
        pc = self.ksp.getPC()
        if pc.getType() != "cholesky" or pc.getFactorSolverType() != "mumps":
            return None
        factor = pc.getFactorMatrix()
        if factor.getMumpsInfog(1) < 0 or (self.comm.size > 1 and factor.getMumpsIcntl(13) != 1):
            return None
        negative = int(factor.getMumpsInfog(12))
        if self.n_extra:
            self.prepare_schur()
            negative += int(np.sum(np.linalg.eigvalsh(0.5 * (self._schur + self._schur.T)) < 0)) - self.n_extra
        return negative

    def _ensure_factorised(self) -> None:
        if not self._factorised:
            raise RuntimeError("back_solve before any factorisation (linearise first)")

    def solve(self) -> StepRecord:
        """Newton from the current fields; on return the fields hold the last iterate."""
        self._history = []
        self.linear_solves = 0
        self.callback_error = None
        self._stopped = False
        self.read_fields(self.x)
        for state in self.states:
            state.reset(self.u)
        start = self.u.x.array.copy() if self.terms else None
        t0 = time.perf_counter()
        iterations = 0
        rtol, atol, _, _ = self.snes.getTolerances()
        reference = self.reference_norm
        if reference is not None:  # SNES's test, |R| <= max(atol, rtol |R0|), with R0 the reference's
            self.snes.setTolerances(rtol=0.0, atol=max(atol, rtol * reference))
        try:
            end = None
            for held in range(HELD_SOLVES):
                reason = self._held_solve(first=held == 0)
                iterations += int(self.snes.getIterationNumber())
                if reason <= 0 or not self.terms or self._stopped:
                    break
                # the choices made afresh at the converged state (held from here on if it goes on)
                for term in self.terms:
                    term.hold(True)
                self.snes_residual(None, self.x, self.F)
                norm = self.F.norm()
                logger.debug("      the choices made afresh at the converged state: |R| %.3e", norm)
                first = self._history[0] if reference is None else reference
                if norm <= max(atol, rtol * first):  # SNES's own test
                    break
                # a solve that started from the last one's end and moved the state by less than every
                # term resolves: the choices change where they meet, and the state no more than that
                # (where they did not change, SNES's own test ended the solve short: the next goes on)
                changed = abs(norm - self.snes.getFunctionNorm()) > 1e-12 * norm
                previous, end = end, self.u.x.array.copy()
                if changed and previous is not None and all(term.settled(previous, end) for term in self.terms):
                    logger.debug("      settled: the last solve moved the state by less than the terms resolve")
                    break
                reason = UNHELD
        finally:
            for term in self.terms:
                term.hold(False)
            self.snes.setTolerances(rtol=rtol, atol=atol)
        # a bug on any rank stops every rank (each then raises the same way)
        bug = self.callback_error
        if self.comm.allreduce(bug is not None, op=MPI.LOR):
            raise bug or CallbackError("SNES", RuntimeError("a callback failed on another rank (see its log)"))
        wall = time.perf_counter() - t0
        self.write_fields(self.x)
        if self._stopped:
            reason = STOPPED
        elif reason > 0 and not all(term.admissible(self.u, start) for term in self.terms):
            reason = INADMISSIBLE  # the step is cut as a failed one is
        return StepRecord(reason > 0, int(reason), iterations, list(self._history), self.linear_solves, wall,
                          self.negative_directions() if iterations else None)

    def _held_solve(self, first: bool) -> int:
        """One SNES solve from x, the energy terms' choices held from its start (made afresh there
        on the first); its reason (CALLBACK_FAILED where PETSc stopped inside a callback)."""
        if first:
            for term in self.terms:
                term.hold(True)
        else:
            self.read_fields(self.x)  # the reduction rebased at the state the last solve ended in
        try:
            self.snes.solve(None, self.x)
            return int(self.snes.getConvergedReason())
        except PETSc.Error:
            return CALLBACK_FAILED  # PETSc failed inside a callback (e.g. the factorisation)

    def destroy(self) -> None:
        """Free the PETSc objects this problem made (safe to call twice, and on a problem whose
        construction failed half-way); the one place they are freed."""
        names = ("snes", "ksp", "J", "K", "x", "F", "b_u", "_xu", "_yu", "_trial_x", "_near_nullspace")
        lists = ("borders", "_borders_store", "_kinv_b", "rigid_modes", "_reduced_modes")
        for obj in [getattr(self, n, None) for n in names] + [o for n in lists for o in getattr(self, n, [])]:
            if obj is not None:
                obj.destroy()
        for n in names:
            if hasattr(self, n):
                setattr(self, n, None)
        for n in lists:
            if hasattr(self, n):
                setattr(self, n, [])

    def __del__(self):
        # as dolfinx's NonlinearProblem: objects created here are freed with the problem
        if getattr(self, "prefix", None) is not None:
            self.destroy()
