"""Solver: PETSc SNES for the equilibrium of one load step, and the load stepping.

Owns the Newton system. The unknowns are the displacement dofs followed by the global
unknowns of the constraints (the yolk pressure; none without yolk), owned by rank 0. The
Newton matrix is bordered,

    [ K    B ] [du]     K = dR/du (assembled by dolfinx), B = dR/dlambda (assembled vectors),
    [ B^T  D ] [dl]     D = dc/dlambda (the penalty's compliance, 0 for an exact constraint),

and is solved exactly by block elimination with one factorisation of K and one extra
back-solve per constraint (``BorderedSchurPC``). The user's ``ksp_*``/``pc_*``/``mat_*``
options configure the solve with K; ``snes_*`` options configure Newton. The SNES's own
KSP is a fixed ``preonly`` wrapper around that elimination (prefix ``<prefix>bordered_``).

The unknowns of the displacement block pass through a *reduction* (``IdentityReduction``
without contact; ``contact.ContactConstraints`` replaces held nodes' components by surface
parameters): K and R are reduced before the solve, and ``_update`` lets the reduction move
its frames to the current iterate before every Newton iteration.

Also owns the load stepping with step cutting (``LoadStepper``) and the per-step solver
state that can be saved and restored (``SolverState``).
"""

from __future__ import annotations

import functools
import itertools
import logging
import math
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

_ids = itertools.count()
logger = logging.getLogger(__name__)


ACTIVE_SET_UNSETTLED = -200  # StepRecord.reason of a step whose contact sweeps did not settle


class SolverOptionsError(ValueError):
    """PETSc refused the scene's solver options."""


class SolverDivergedError(RuntimeError):
    """A load step failed even at the smallest allowed step."""


class CallbackError(RuntimeError):
    """A Python exception inside a SNES callback that is not a numerical failure: a bug.

    PETSc turns any exception in a callback into a failed solve; this one must not be
    taken for a hard load step (cut and retried), so ``solve`` re-raises it and the run
    stops at once. The message names the callback and the innermost frame; the full
    traceback is kept in ``traceback``.
    """

    def __init__(self, where: str, exc: BaseException):
        super().__init__(f"{type(exc).__name__} in the {where} callback{_raised_at(exc)}: {exc}")
        self.traceback = "".join(traceback.format_exception(exc))


def _raised_at(exc: BaseException) -> str:
    """' at file:line (function)' of the innermost frame an exception came from ('' if none)."""
    frames = traceback.extract_tb(exc.__traceback__)
    return f" at {frames[-1].filename.rsplit('/', 1)[-1]}:{frames[-1].lineno} ({frames[-1].name})" if frames else ""


def internal_error_reason(err: BaseException) -> str:
    """The one-line reason of a run stopped by a bug: the exception and where it was raised."""
    if isinstance(err, CallbackError):
        return f"internal error: {err}"
    return f"internal error: {type(err).__name__}{_raised_at(err)}: {err}"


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
                raise
        return guarded
    return wrap


@dataclass
class StepRecord:
    """What one converged (or failed) SNES solve did."""

    converged: bool
    reason: int
    iterations: int
    residuals: list[float]
    linear_solves: int
    wall: float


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

    def add_residual(self, u, b: np.ndarray) -> None:
        pass

    def add_jacobian(self, u, K) -> None:
        pass


class BorderedOperator:
    """MATPYTHON context: y = [K x_u + B x_l ; B^T x_u + D x_l]."""

    def __init__(self, problem: EquilibriumProblem):
        self.p = problem

    @_callback("bordered operator")
    def mult(self, mat, x, y):
        p = self.p
        p._split(x, p._xu, p._xl)
        p.Kr.mult(p._xu, p._yu)
        yl = np.zeros(p.n_extra)
        for i, b in enumerate(p.borders_r):
            p._yu.axpy(p._xl[i], b)
            yl[i] = b.dot(p._xu) + p.diagonals[i] * p._xl[i]
        p._join(p._yu.getArray(readonly=True), yl, y)


class BorderedSchurPC:
    """PCPYTHON context: exact block elimination of the bordered system."""

    def __init__(self, problem: EquilibriumProblem):
        self.p = problem

    def setUp(self, pc):
        pass

    @_callback("block elimination")
    def apply(self, pc, r, y):
        p = self.p
        p._split(r, p._xu, p._xl)
        p.ksp.solve(p._xu, p._yu)  # z0 = K^-1 r_u
        p.linear_solves += 1
        m = p.n_extra
        if m == 0:
            p._join(p._yu.getArray(readonly=True), (), y)
            return
        # Schur complement S = D - B^T K^-1 B (m x m), with K^-1 B cached per Jacobian
        if not p._kinv_b_ready:
            for b, z in zip(p.borders_r, p._kinv_b):
                p.ksp.solve(b, z)
                p.linear_solves += 1
            p._kinv_b_ready = True
            S = np.diag(p.diagonals).astype(float)
            for i, bi in enumerate(p.borders_r):
                for j, zj in enumerate(p._kinv_b):
                    S[i, j] -= bi.dot(zj)
            p._schur = S
        rhs = np.array([p._xl[i] - b.dot(p._yu) for i, b in enumerate(p.borders_r)])
        dl = np.linalg.solve(p._schur, rhs)
        for i, z in enumerate(p._kinv_b):
            p._yu.axpy(-dl[i], z)
        p._join(p._yu.getArray(readonly=True), dl, y)


def rigid_body_modes(V: fem.FunctionSpace) -> list[PETSc.Vec]:
    """The translations and rotations of the body as vectors of V's owned dofs (3 in 2D, 6 in 3D)."""
    bs = V.dofmap.index_map_bs
    n = V.dofmap.index_map.size_local
    x = V.tabulate_dof_coordinates()[:n, :bs]
    fields = [np.eye(bs)[c][None, :].repeat(n, axis=0) for c in range(bs)]
    if bs == 2:
        fields.append(np.stack([-x[:, 1], x[:, 0]], axis=1))
    else:
        zero = np.zeros(n)
        fields += [np.stack([-x[:, 1], x[:, 0], zero], axis=1), np.stack([x[:, 2], zero, -x[:, 0]], axis=1),
                   np.stack([zero, -x[:, 2], x[:, 1]], axis=1)]
    return orthonormalized([PETSc.Vec().createWithArray(np.ascontiguousarray(f.reshape(-1)), bsize=bs, comm=V.mesh.comm)
                            for f in fields])


def orthonormalized(vectors: list[PETSc.Vec]) -> list[PETSc.Vec]:
    """Modified Gram-Schmidt in place (PETSc's null spaces want orthonormal vectors)."""
    for i, v in enumerate(vectors):
        for w in vectors[:i]:
            v.axpy(-w.dot(v), w)
        v.normalize()
    return vectors


class EquilibriumProblem:
    """Newton for R(u, lambda) = 0 with global constraints c_i(u, lambda_i) = 0.

    ``residual`` is the UFL residual of the displacement block (constraint terms included,
    each written with its constraint's ``multiplier`` Constant). Each constraint gives
    ``border_form`` (dR/dlambda_i as a vector form), ``value(lambda_i)`` and ``diagonal()``;
    its row dc/du is the border transposed (the system is symmetric). A constraint's term
    must be linear in its multiplier, R = R|_(lambda=0) + sum_i lambda_i B_i: the residual
    is assembled that way, so the borders B_i come with it and the Jacobian at the same
    point reuses them (one pass over the yolk's facets per Newton point, not two).
    """

    def __init__(self, u: fem.Function, residual, jacobian, bcs: Sequence[fem.DirichletBC],
                 constraints: Sequence[Any], petsc_options: dict[str, Any], reduction: Any = None):
        self.u, self.bcs, self.constraints = u, list(bcs), list(constraints)
        self.reduction = reduction or IdentityReduction()
        V = u.function_space
        self.comm = V.mesh.comm
        # the constraint terms leave the residual form (replaced by their zero multipliers,
        # UFL drops the integrals) and come back as sum_i lambda_i B_i in _assemble_residual
        self.F_form = fem.form(ufl.replace(residual, {c.multiplier: 0.0 for c in self.constraints}))
        self.J_form = fem.form(jacobian)
        self.border_forms = [c.border_form for c in self.constraints]
        self.n_extra = len(self.constraints)
        imap = V.dofmap.index_map
        self.n_owned = imap.size_local * V.dofmap.index_map_bs
        self.n_global = imap.size_global * V.dofmap.index_map_bs
        rank0 = self.comm.rank == 0
        n_local = self.n_owned + (self.n_extra if rank0 else 0)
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
        self.linear_solves = 0
        self.callback_error: CallbackError | None = None
        self._history: list[float] = []
        self.pin_residual: np.ndarray | None = None
        self._pin_dofs = np.zeros(0, dtype=np.int32)

        self.prefix = f"vf{next(_ids)}_"
        self._set_options(petsc_options)
        try:
            self._create_solvers(n_local)
        except BaseException:
            self.destroy()  # no half-made problem leaves objects or options behind
            raise

    def _create_solvers(self, n_local: int) -> None:
        # the linear solve with K: the user's ksp_/pc_/mat_ options
        self.ksp = PETSc.KSP().create(self.comm)
        self.ksp.setOptionsPrefix(self.prefix)
        self.ksp.setOperators(self.K)
        try:
            self.ksp.setFromOptions()
        except PETSc.Error as err:
            raise SolverOptionsError(f"solver.petsc_options: PETSc rejected the linear solver options ({err})") from None
        # smoothed aggregation needs the rigid body modes to coarsen elasticity well
        self._rigid_modes = rigid_body_modes(self.u.function_space) if self.ksp.getPC().getType() == "gamg" else []
        self._reduced_modes = [z.duplicate() for z in self._rigid_modes]
        self._near_nullspace = None
        # Newton on the bordered system
        self.J = PETSc.Mat().createPython(((n_local, self.n_global + self.n_extra),) * 2,
                                          BorderedOperator(self), comm=self.comm)
        self.J.setUp()
        self.snes = PETSc.SNES().create(self.comm)
        self.snes.setOptionsPrefix(self.prefix)
        self.snes.setFunction(self._residual, self.F)
        self.snes.setJacobian(self._jacobian, self.J, self.J)
        self.snes.setUpdate(self._update)
        outer = self.snes.getKSP()
        outer.setOptionsPrefix(self.prefix + "bordered_")
        outer.setType("preonly")
        outer.getPC().setType("python")
        outer.getPC().setPythonContext(BorderedSchurPC(self))
        try:
            self.snes.setFromOptions()
        except PETSc.Error as err:
            raise SolverOptionsError(f"solver.petsc_options: PETSc rejected the Newton options ({err})") from None
        self.snes.setMonitor(self._monitor)

    @_callback("monitor")
    def _monitor(self, snes, it, norm) -> None:
        self._history.append(float(norm))
        logger.debug("      newton %2d  |R| %.3e", it, norm)

    def _set_options(self, petsc_options: dict[str, Any]) -> None:
        opts = PETSc.Options()
        for key, value in petsc_options.items():
            if isinstance(value, bool):  # a bare flag: PETSc reads viewers (monitors) from the value
                value = "" if value else "false"
            opts[self.prefix + key] = value

    def set_pins(self, dofs: np.ndarray) -> None:
        """Displacement dofs (blocked, local) whose unconstrained residual is the pin reaction."""
        self._pin_dofs = np.asarray(dofs, dtype=np.int32)

    # ------------------------------------------------------------------ vector layout
    def _split(self, x, xu, xl) -> None:
        a = x.getArray(readonly=True)
        xu.getArray()[:] = a[: self.n_owned]
        extra = a[self.n_owned:] if self.comm.rank == 0 else None
        xl[:] = self.comm.bcast(extra, root=0) if self.n_extra else []

    def _join(self, u_values, extra, y) -> None:
        """Write the displacement block and (on rank 0) the global unknowns into y."""
        a = y.getArray()
        a[: self.n_owned] = u_values
        if self.comm.rank == 0 and self.n_extra:
            a[self.n_owned:] = extra

    def _to_fields(self, x) -> None:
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

    def _from_fields(self, x) -> None:
        lam = [float(c.multiplier.value) for c in self.constraints]
        self._join(self.reduction.from_u(self.u, self.n_owned), lam, x)
        self._fields_x = x.getArray(readonly=True).copy()

    # ------------------------------------------------------------------ SNES callbacks
    def _assemble_residual(self) -> None:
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
        if len(self._pin_dofs):
            self.pin_residual = b.getArray(readonly=True)[self._pin_dofs].copy()
        fem_petsc.set_bc(b, self.bcs, x0=self.u.x.petsc_vec, alpha=-1.0)
        self._residual_state = self.u.x.array.copy()

    @_callback("residual")
    def _residual(self, snes, x, F) -> None:
        self._to_fields(x)
        self._assemble_residual()
        q = x.getArray(readonly=True)[: self.n_owned]
        reduced = self.reduction.reduce_residual(self.b_u.getArray(readonly=True), q)
        self._join(reduced, [c.value(float(c.multiplier.value)) for c in self.constraints], F)

    @_callback("update")
    def _update(self, snes, step) -> None:
        """Before each Newton iteration: move the reduction's frames to the current iterate."""
        if isinstance(self.reduction, IdentityReduction) or step == 0:
            return  # step 0: solve() has just rebased at this very point
        x = snes.getSolution()
        self._to_fields(x)
        a = x.getArray()
        self.reduction.rebase(self.u, a[: self.n_owned])
        self._fields_x = a.copy()  # the same fields, now at q = 0 from the new base

    @_callback("Jacobian")
    def _jacobian(self, snes, x, J, P) -> None:
        self._to_fields(x)
        stale = self._residual_state is None or not np.array_equal(self._residual_state, self.u.x.array)
        if self.comm.allreduce(stale, op=MPI.LOR):  # the curvature term and the borders need R at this point
            self._assemble_residual()
            self.reduction.reduce_residual(self.b_u.getArray(readonly=True), x.getArray(readonly=True)[: self.n_owned])
        self.K.zeroEntries()
        fem_petsc.assemble_matrix(self.K, self.J_form, bcs=self.bcs)
        self.K.assemble()
        self.reduction.add_jacobian(self.u, self.K)
        self.diagonals[:] = [c.diagonal() for c in self.constraints]  # the borders came with R
        self.Kr = self.reduction.reduce_matrix(self.K)
        self.borders_r = [self.reduction.reduce_vector(b, out) for b, out in zip(self.borders, self._borders_store)]
        if self._rigid_modes:
            self._set_near_nullspace()
        self._kinv_b_ready = False
        self.ksp.setOperators(self.Kr)
        self.ksp.setUp()

    def _set_near_nullspace(self) -> None:
        """The rigid body modes of the reduced system (the held nodes' frames) on Kr, for GAMG."""
        modes = [self.reduction.reduce_vector(z, out) for z, out in zip(self._rigid_modes, self._reduced_modes)]
        if self._near_nullspace is not None and modes[0] is self._rigid_modes[0]:
            return  # no reduction: the modes on K do not change
        modes = orthonormalized([z.copy() for z in modes])  # copies: a null space locks its vectors read-only
        if self._near_nullspace is not None:
            self._near_nullspace.destroy()
        self._near_nullspace = PETSc.NullSpace().create(vectors=modes, comm=self.comm)
        for z in modes:
            z.destroy()
        self.Kr.setNearNullSpace(self._near_nullspace)

    # ------------------------------------------------------------------ one solve
    def solve(self) -> StepRecord:
        """Newton from the current fields; on return the fields hold the last iterate."""
        self._history = []
        self.linear_solves = 0
        self.callback_error = None
        self._from_fields(self.x)
        t0 = time.perf_counter()
        try:
            self.snes.solve(None, self.x)
            reason = self.snes.getConvergedReason()
        except PETSc.Error:
            reason = -100  # PETSc failed inside a callback (e.g. the factorisation)
        # a bug on any rank stops every rank (each then raises the same way)
        bug = self.callback_error
        if self.comm.allreduce(bug is not None, op=MPI.LOR):
            raise bug or CallbackError("SNES", RuntimeError("a callback failed on another rank (see its log)"))
        wall = time.perf_counter() - t0
        self._to_fields(self.x)
        return StepRecord(reason > 0, int(reason), int(self.snes.getIterationNumber()),
                          list(self._history), self.linear_solves, wall)

    def destroy(self) -> None:
        """Free the PETSc objects and remove this problem's options (safe to call twice,
        and on a problem whose construction failed half-way)."""
        names = ("snes", "ksp", "J", "K", "x", "F", "b_u", "_xu", "_yu", "_near_nullspace")
        lists = ("borders", "_borders_store", "_kinv_b", "_rigid_modes", "_reduced_modes")
        for obj in [getattr(self, n, None) for n in names] + [o for n in lists for o in getattr(self, n, [])]:
            if obj is not None:
                obj.destroy()
        opts = PETSc.Options()
        for key in list(opts.getAll()):
            if key.startswith(self.prefix):
                opts.delValue(key)

    def __del__(self):
        # as dolfinx's NonlinearProblem: objects created here are freed with the problem
        if getattr(self, "prefix", None) is not None:
            self.destroy()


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
    ``on_step(tau, record)`` is called after each converged step, ``on_attempt`` after
    every solve. After a cut the step grows back by 1.5 per success, up to the nominal size.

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
    failures: list[tuple[float, StepRecord]] = field(default_factory=list)
    earlier_failures: int = 0
    tau: float = 0.0
    dtau: float = math.nan
    cuts: int = 0

    @property
    def nominal(self) -> float:
        return self.tau_end / self.steps

    def run(self, tau0: float = 0.0, dtau: float | None = None, cuts: int = 0) -> float:
        """Step from ``tau0`` (with the next step ``dtau``, default nominal, after ``cuts``
        successive failed attempts) to tau_end; the tau reached."""
        nominal = self.nominal
        tau, dtau = tau0, nominal if dtau is None else min(dtau, nominal)
        self.tau, self.dtau, self.cuts = tau, dtau, cuts
        while tau < self.tau_end - 1e-12 * self.tau_end:
            # never step over a point of the nominal grid: after cuts the run still
            # records tau = k tau_end / steps, the values scenes are compared at
            next_grid = (math.floor(tau / nominal + 1e-9) + 1) * nominal
            target = min(tau + dtau, next_grid, self.tau_end)
            if abs(target - next_grid) < 1e-9 * nominal:
                target = next_grid
            if self.tau_end - target < 1e-9 * nominal:
                target = self.tau_end
            model = self.model
            model.check_active_limit(target)
            state = SolverState.save(model.problem, tau)
            model.apply_tau(target)
            record = model.solve_step()
            self.on_attempt(target, record)
            if record.converged:
                tau, cuts, dtau = target, 0, min(nominal, 1.5 * dtau)
                self.tau, self.dtau, self.cuts = tau, dtau, cuts
                self.on_step(tau, record)
                continue
            self.failures.append((target, record))
            state.restore(model.problem)
            model.apply_tau(tau)
            cuts += 1
            dtau = 0.5 * (target - tau)
            self.dtau, self.cuts = dtau, cuts
            if dtau < self.min_step or cuts > self.max_cuts:
                what = ("the contact active set did not settle" if record.reason == ACTIVE_SET_UNSETTLED
                        else f"Newton failed (SNES reason {record.reason})")
                residual = record.residuals[-1] if record.residuals else float("nan")
                raise SolverDivergedError(
                    f"{what} at tau = {target:.6g} ({record.iterations} iterations, residual {residual:.3e}) "
                    f"after {cuts} successive failed attempts ({len(self.failures) + self.earlier_failures} in the "
                    f"run); the next step {dtau:.3g} would be below load.min_step = {self.min_step:g} or beyond "
                    f"load.max_cuts = {self.max_cuts}. Results up to tau = {tau:.6g} are kept.")
        return tau
