"""Contact: apical nodes held on rigid surfaces by the null-space (master-slave) method.

Owns the contact state of every apical displacement node (P2 midside nodes included):
free, or held on one obstacle (the vitelline membrane, or a mirror plane where the
furrow's flanks meet); the bilateral / unilateral split; the per-step active-set sweeps;
and the reduction of the Newton system that replaces a held node's three displacement
components by its two surface parameters.

The reduction works in rotated nodal frames. A held node has the frame
Q = [t_1, t_2, n] (tangents and normal of its obstacle at its current position); its
normal component is locked, so its position is x = S(q) = P(base + q_i t_i), the
closest-point projection onto the surface of a tangential move. Every other node keeps
Q = I. Then, with T = blockdiag(Q),

    R' = T^T R,    K' = T^T K T + sum_held (R_node . n) h_ij (the free-free block),

h_ij = n . d2S/dq_i dq_j being the obstacle's curvature in the frame: the term that
keeps Newton quadratic on a curved membrane. Locked rows and columns are identity rows.
The Newton unknowns are increments from a base that is moved to the current iterate at
every Jacobian, so T is always evaluated where it is exact.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import math
from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from ..solver.bordered import StepRecord
from ..solver.errors import ACTIVE_SET_UNSETTLED, STOPPED
from ..solver.stepping import SolverState
from .vitelline import Obstacle


def normal_reaction(R: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The obstacle's push on each held node along its inward normal: p = -R . n (R the node's
    displacement residual, n the obstacle's normal there); a unilateral node with p < 0 would be
    pulled, and is released."""
    return -np.einsum("ij,ij->i", R, normal)


@dataclass
class SweepReport:
    released: int
    caught: int

    @property
    def changes(self) -> int:
        return self.released + self.caught


class ContactConstraints:
    """The apical nodes, their obstacles and contact state, and the null-space reduction
    (a :class:`~vfurrow_fenicsx.solver.reduction.Reduction`)."""

    FREE = -1

    def __init__(self, V: fem.FunctionSpace, apical_nodes: np.ndarray, obstacles: list[Obstacle | None],
                 bilateral: np.ndarray, locked_axes: np.ndarray, tolerance: float, max_sweeps: int):
        self.comm = V.mesh.comm
        self.bs = V.dofmap.index_map_bs
        imap = V.dofmap.index_map
        self.n_owned = imap.size_local * self.bs
        self.nodes = apical_nodes                     # owned local node indices
        self.X = V.tabulate_dof_coordinates()[apical_nodes][:, : self.bs]
        self.obstacles = obstacles                    # [membrane or None, mirror planes ...]
        self.bilateral = bilateral                    # held on the membrane for good
        self.locked_axes = locked_axes                # (N, bs) Dirichlet components of each node
        self.tolerance, self.max_sweeps = tolerance, max_sweeps
        self.status = np.full(len(apical_nodes), self.FREE)
        self.reaction = np.zeros(len(apical_nodes))
        self.changes_in_step = 0
        self.active = False
        # the frames of the last rebase (``rebase``) and at the current point (``to_u``)
        self._base: np.ndarray | None = None
        self._frames: np.ndarray | None = None
        self._frames_now: np.ndarray | None = None
        # at the last rebase, per apical node: the rows held fixed (its obstacle normal and
        # Dirichlet axes; (N, bs)) and the obstacle's curvature in its kept tangents (N, bs, bs)
        self.locked: np.ndarray | None = None
        self.curvature: np.ndarray | None = None
        self._normal: np.ndarray | None = None
        self.lockeded_rows = np.zeros(0, dtype=PETSc.IntType)
        self.lockeded_local = np.zeros(0, dtype=np.int64)
        self.last_residual: np.ndarray | None = None
        self._K_pattern = None
        n_local = imap.size_local
        start = imap.local_range[0]
        self._rows = ((start + np.arange(n_local))[:, None] * self.bs + np.arange(self.bs)).astype(PETSc.IntType)
        self.T = PETSc.Mat().createAIJ(((self.n_owned, None), (self.n_owned, None)), bsize=self.bs,
                                       nnz=(self.bs, 0), comm=self.comm)
        self.T.setUp()
        self._Kp = None
        self._C = None

    # ---------------------------------------------------------------- contact state
    def hold_all_on(self, k: int, u: fem.Function) -> None:
        """Hold every apical node on obstacle k and move it onto the surface."""
        self.status[:] = k
        self._project_held(u)

    def _positions(self, u: fem.Function) -> np.ndarray:
        return self.X + u.x.array.reshape(-1, self.bs)[self.nodes]

    def _project_held(self, u: fem.Function) -> None:
        """Move every held node onto its obstacle (the closest point); scatter the ghosts."""
        x = self._positions(u)
        arr = u.x.array.reshape(-1, self.bs)
        for k, obstacle in enumerate(self.obstacles):
            sel = self.status == k
            if obstacle is None or not np.any(sel):
                continue
            # components held by a Dirichlet condition stay where they are
            foot = np.where(self.locked_axes[sel], x[sel], obstacle.project(x[sel]).foot)
            arr[self.nodes[sel]] = foot - self.X[sel]
        u.x.scatter_forward()

    def counts(self) -> tuple[int, int]:
        held = self.comm.allreduce(int(np.sum(self.status != self.FREE)))
        return held, self.comm.allreduce(len(self.status)) - held

    def gaps(self, u: fem.Function) -> np.ndarray:
        """Per apical node: the largest signed gap over the obstacles (> 0: crossed)."""
        x = self._positions(u)
        gap = np.full(len(x), -np.inf)
        for obstacle in self.obstacles:
            if obstacle is not None and len(x):
                gap = np.maximum(gap, obstacle.project(x).gap)
        return gap

    def max_penetration(self, u: fem.Function) -> float:
        gap = self.gaps(u)
        worst = float(np.max(gap)) if len(gap) else -np.inf
        worst = self.comm.allreduce(worst, op=MPI.MAX)
        return worst if np.isnan(worst) else max(0.0, worst)  # a NaN must reach the checks, not read 0

    def reaction_total(self, u: fem.Function, residual: np.ndarray) -> float:
        """The sum of the obstacles' normal reactions on the held nodes at ``u`` (energy / E per
        length), the active set as it is, from the displacement ``residual`` there (collective): a
        function of the state alone, which the sensitivities differentiate along its tangent."""
        x = self._positions(u)
        R = residual.reshape(-1, self.bs)[self.nodes]
        total = 0.0
        for k, obstacle in enumerate(self.obstacles):
            held = self.status == k
            if obstacle is not None and held.any():
                total += float(np.sum(normal_reaction(R[held], obstacle.project(x[held]).normal)))
        return self.comm.allreduce(total)

    def update_active_set(self, u: fem.Function, residual: np.ndarray) -> SweepReport:
        """Release unilateral nodes the membrane would have to pull; catch nodes that crossed."""
        x = self._positions(u)
        R = residual.reshape(-1, self.bs)[self.nodes]
        best = np.full(len(x), -np.inf)
        target = np.full(len(x), self.FREE)
        for k, obstacle in enumerate(self.obstacles):
            if obstacle is None or not len(x):
                continue
            proj = obstacle.project(x)
            held_here = self.status == k
            self.reaction[held_here] = normal_reaction(R[held_here], proj.normal[held_here])
            better = proj.gap > best
            best[better], target[better] = proj.gap[better], k
        # release: a held unilateral node whose reaction would pull (p = -R . n < 0)
        release = (self.status != self.FREE) & ~((self.status == 0) & self.bilateral) & (self.reaction < 0)
        # catch: a free node that crossed an obstacle by more than the tolerance
        catch = (self.status == self.FREE) & (best > self.tolerance)
        self.status[release] = self.FREE
        self.reaction[release] = 0.0
        self.status[catch] = target[catch]
        report = SweepReport(self.comm.allreduce(int(release.sum())), self.comm.allreduce(int(catch.sum())))
        if report.caught:  # a global decision: _project_held scatters the ghosts (collective)
            self._project_held(u)
        self.changes_in_step += report.changes
        return report

    def solve_step(self, problem) -> StepRecord:
        """One load step: Newton, then release/catch sweeps until the active set settles."""
        self.changes_in_step = 0
        total = None
        for _ in range(self.max_sweeps):
            rec = problem.solve()
            total = rec if total is None else total.then(rec)
            if not rec.converged:
                return total
            if self.update_active_set(problem.u, problem.b_u.getArray(readonly=True)).changes == 0:
                return total
        return total.unsettled(ACTIVE_SET_UNSETTLED)

    # ---------------------------------------------------------------- reduction
    def _frame_data(self, x: np.ndarray):
        """Per apical node: Q (columns: kept tangents, then constraint normals), lock mask,
        curvature of the kept tangents, obstacle normal; identity for free nodes."""
        N, d = len(x), self.bs
        Q = np.tile(np.eye(d), (N, 1, 1))
        lock = self.locked_axes.copy()
        curv = np.zeros((N, d, d))
        normal = np.zeros((N, d))
        for k, obstacle in enumerate(self.obstacles):
            sel = np.flatnonzero(self.status == k)
            if obstacle is None or not len(sel):
                continue
            proj = obstacle.project(x[sel])
            n, bc = proj.normal, self.locked_axes[sel]
            # candidate tangents: the obstacle's frame without the Dirichlet-held axes
            # (mirror planes and the surface of revolution meet at right angles)
            cand = np.where(bc[:, None, :], 0.0, proj.frame)
            cand -= np.einsum("nmi,ni->nm", cand, n)[:, :, None] * n[:, None, :]
            tangents, count = np.zeros((len(sel), d - 1, d)), np.zeros(len(sel), int)
            for m in range(cand.shape[1]):
                v = cand[:, m].copy()
                for j in range(m):
                    v -= np.einsum("ni,ni->n", v, tangents[:, j])[:, None] * tangents[:, j]
                norm = np.linalg.norm(v, axis=1)
                keep = norm > 1e-8
                slot = count[keep]
                tangents[np.flatnonzero(keep), slot] = v[keep] / norm[keep, None]
                count[keep] += 1
            # columns: tangents, then the held axes, then the normal
            pattern = np.concatenate([count[:, None], bc], axis=1)
            for key in np.unique(pattern, axis=0):
                g = np.flatnonzero(np.all(pattern == key, axis=1))
                group, axes = int(key[0]), np.flatnonzero(key[1:])
                cols = [tangents[g, a] for a in range(group)] + \
                    [np.broadcast_to(np.eye(d)[a], (len(g), d)) for a in axes] + [n[g]]
                Q[sel[g]] = np.stack(cols[:d], axis=-1)
                lock[sel[g]] = np.arange(d) >= group
            coords = np.einsum("nai,nbi->nab", tangents, proj.frame)  # kept tangents in the frame
            H = np.einsum("nab,nbc,ndc->nad", coords, proj.curvature, coords)
            curv[sel, : d - 1, : d - 1] = H
            normal[sel] = n
        return Q, lock, curv, normal

    def rebase(self, u: fem.Function, q: np.ndarray) -> None:
        self._base = u.x.array[: self.n_owned].copy()
        q[:] = 0.0
        # with no node held anywhere the reduction is the identity: skip T and PtAP
        self.active = self.comm.allreduce(bool(np.any(self.status != self.FREE)), op=MPI.LOR)
        x = self._positions(u)
        Q, lock, curv, normal = self._frame_data(x)
        self._frames, self._frames_now, self.locked, self.curvature, self._normal = Q, Q, lock, curv, normal
        # T: identity blocks except at the apical nodes
        n_nodes = self.n_owned // self.bs
        blocks = np.tile(np.eye(self.bs), (n_nodes, 1, 1))
        blocks[self.nodes] = Q
        self._set_block_diagonal(self.T, blocks)
        self.lockeded_local = (self.nodes[:, None] * self.bs + np.arange(self.bs))[lock]
        self.lockeded_rows = self._rows.reshape(-1)[self.lockeded_local]

    def _set_block_diagonal(self, mat, blocks: np.ndarray) -> None:
        """Fill a matrix of T's pattern with one (bs x bs) block per owned node, in CSR."""
        n_nodes, d = len(blocks), self.bs
        cols = np.repeat(self._rows, d, axis=0).reshape(n_nodes, d, d)
        indptr = np.arange(0, n_nodes * d * d + 1, d, dtype=PETSc.IntType)
        mat.zeroEntries()
        mat.setValuesCSR(indptr, cols.reshape(-1).astype(PETSc.IntType), blocks.reshape(-1))
        mat.assemble()

    def to_u(self, q: np.ndarray, u: fem.Function, n_owned: int) -> None:
        if not self.active:
            u.x.array[:n_owned] = self._base + q
            u.x.scatter_forward()
            return
        # a tangential move, projected back onto the obstacle: x = S(q) = P(base + q_i t_i)
        u.x.array[:n_owned] = self._base + self._apply_T(q)
        self._project_held(u)
        # the residual is reduced with the frames at the current point (see the module doc)
        self._frames_now = self._frame_data(self._positions(u))[0]

    def from_u(self, u: fem.Function, n_owned: int) -> np.ndarray:
        q = np.zeros(n_owned)
        self.rebase(u, q)  # the contact state may have changed since the last solve
        return q

    def _apply_T(self, q: np.ndarray) -> np.ndarray:
        out = q.copy().reshape(-1, self.bs)
        qa = out[self.nodes]
        out[self.nodes] = np.einsum("nij,nj->ni", self._frames, qa)
        return out.ravel()

    def reduce_residual(self, b: np.ndarray, q: np.ndarray) -> np.ndarray:
        self.last_residual = b  # the curvature term of the next Jacobian needs R at this point
        if not self.active:
            return b
        out = b.copy().reshape(-1, self.bs)
        x_res = np.einsum("nji,nj->ni", self._frames_now, out[self.nodes])
        qn = q.reshape(-1, self.bs)[self.nodes]
        x_res[self.locked] = qn[self.locked]
        out[self.nodes] = x_res
        return out.ravel()

    def reduce_matrix(self, K):
        if not self.active:
            return K
        # a product reused on a K whose pattern grew (self-contact couples new nodes) would be wrong
        pattern = K.getInfo()["nz_allocated"]
        if self._Kp is None or pattern != self._K_pattern:
            if self._Kp is not None:
                self._Kp.destroy()
            self._Kp, self._K_pattern = K.ptap(self.T), pattern
        else:
            K.ptap(self.T, result=self._Kp)
        Kp = self._Kp
        # curvature term on the free-free blocks of held nodes: (R . n) h_ij
        R = self.last_residual.reshape(-1, self.bs)[self.nodes]
        rn = np.einsum("ij,ij->i", R, self._normal)
        blocks = np.zeros((self.n_owned // self.bs, self.bs, self.bs))
        blocks[self.nodes] = rn[:, None, None] * self.curvature
        if self._C is None:
            self._C = self.T.duplicate()
        self._set_block_diagonal(self._C, blocks)
        Kp.axpy(1.0, self._C, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        Kp.zeroRowsColumns(self.lockeded_rows, diag=1.0)
        return Kp

    def reduce_vector(self, vec, out):
        if not self.active:
            return vec
        self.T.multTranspose(vec, out)
        out.getArray()[self.lockeded_local] = 0.0
        return out

    def add_residual(self, u, b: np.ndarray) -> None:
        pass

    def add_jacobian(self, u, K) -> None:
        pass

    def correct_step(self, problem, step) -> None:
        pass  # the null-space set changes between Newton solves (the sweeps of solve_step)

    def save_state(self):
        return self.status.copy(), self.reaction.copy()

    def restore_state(self, state) -> None:
        self.status[:], self.reaction[:] = state
        self._frames = None

    def destroy(self) -> None:
        for mat in (self.T, self._C, self._Kp):
            if mat is not None:
                mat.destroy()
        self._C = self._Kp = None


#: um: a node gets a one-sided spring once it is this far past a surface (past round-off, so that
#: the count does not depend on the rank count), and the spring's force starts there: a node the
#: spring holds rests past it and keeps its spring (a force starting at 0 let a node rest 4.8e-10 um
#: past, where it had none, then 7.5e-7 um past without it: Newton cycled between the two at one
#: load step, bench/README.md 13c addendum)
SPRING_ONSET = 1e-9


class PenaltyContact(ContactConstraints):
    """The penalty alternative: a contact pressure k_a g on the closest-point gap g, one-sided
    (only where a node has crossed, past SPRING_ONSET, from which it pulls: k_a (g - SPRING_ONSET))
    except on the bilateral membrane region. It acts on each
    apical node through the reference area that node carries (its lumped surface weight A_i,
    the integral of its shape function over the apical surface), so the node's spring is
    k_i = k_a A_i: a node on a mirror plane, which carries half the area, gets half the
    spring, and the same k_a means the same pressure law on every mesh. The Newton unknowns
    stay the displacements; the nodal terms are

        R_node += k_i g n,   K_node += k_i (n n^T - g sum_ab h_ab t_a t_b),

    the gradient and Hessian of k_i/2 g^2 (dn/dx = -h_ab t_a t_b on the surface)."""

    def __init__(self, *args, stiffness: np.ndarray, step_solves: int = 0, **kwargs):
        super().__init__(*args, **kwargs)
        self.stiffness = np.asarray(stiffness, dtype=float)  # k_i per apical node (energy units / E)
        if self.stiffness.shape != (len(self.nodes),):
            raise ValueError(f"one penalty spring per apical node: {self.stiffness.shape} for {len(self.nodes)} nodes")
        self.step_solves = step_solves  # back-solves a Newton step may spend on its springs' set (correct_step)
        self.corrected = 0  # the Newton steps of this load step's attempt that correct_step changed
        self._prev = self.status.copy()
        self._P = None
        self._closest_at = None  # (positions, _closest's answer) of the last u asked about

    def largest_spring(self) -> float:
        """The stiffest node's spring, over every rank (the scale of the residual's round-off)."""
        return self.comm.allreduce(float(self.stiffness.max(initial=0.0)), op=MPI.MAX)

    def _closest(self, u):
        """Per apical node at u, the one rule of which node has a spring: whether it has one (its
        gap past round-off, or on the membrane's bilateral region; a node within round-off of a
        surface has none, so the count does not depend on the rank count), and of the obstacle it
        has it on (else of the closest one: the gap a spring would start from) the gap, the normal
        (Dirichlet-held axes zeroed: they take no penalty force), the frame and the curvature, and
        that obstacle's index (FREE for a node without a spring). The residual, the Jacobian and
        the step's correction of one Newton iteration ask at the same u: projected once."""
        x = self._positions(u)
        if self._closest_at is not None and np.array_equal(x, self._closest_at[0]):
            return self._closest_at[1]
        N, d = len(x), self.bs
        gap, normal = np.full(N, -np.inf), np.zeros((N, d))
        frame, curv = np.zeros((N, d - 1, d)), np.zeros((N, d - 1, d - 1))
        on, status = np.zeros(N, bool), np.full(N, self.FREE)
        for k, obstacle in enumerate(self.obstacles):
            if obstacle is None or not N:
                continue
            p = obstacle.project(x)
            here = (p.gap > SPRING_ONSET) | ((k == 0) & self.bilateral)
            take = (here & ~on) | ((here == on) & (p.gap > gap))
            gap[take], normal[take], frame[take], curv[take] = p.gap[take], p.normal[take], p.frame[take], p.curvature[take]
            status[take] = np.where(here[take], k, self.FREE)
            on |= here
        result = gap, normal * ~self.locked_axes, frame, curv, on, status
        self._closest_at = (x.copy(), result)
        return result

    def _active_terms(self, u):
        """Per apical node: penalty gap, normal, frame, curvature of its obstacle (or g = 0)."""
        gap, normal, frame, curv, on, status = self._closest(u)
        self.status = status.copy()
        off = ~on
        gap, normal, frame, curv = gap.copy(), normal.copy(), frame.copy(), curv.copy()
        gap[off], normal[off], frame[off], curv[off] = 0.0, 0.0, 0.0, 0.0
        gap[on] = self._spring_gap(gap)[on]
        return gap, normal, frame, curv

    def _springs_at(self, u):
        """Per apical node at u: the gap and (Dirichlet axes zeroed) normal of the obstacle whose
        spring it has, or of the closest one if none (the gap a spring would start from), and
        whether it has one (:meth:`_closest`)."""
        gap, normal, _, _, on, _ = self._closest(u)
        return gap, normal, on

    def correct_step(self, problem, step) -> None:
        """The Newton step of the piecewise-linear springs. Newton's matrix J has a spring k_i n n^T
        on every node in contact at x and none elsewhere, so its step may carry a node through the
        membrane that it leaves without a spring, or keep a spring that the step pulls off (a node
        the linearised spring holds by tension): at the edge of the contact zone the set then
        changes by about one node a Newton iteration. Here the set is found on the linearised
        problem instead: the springs whose linearised gap g_i + n_i . d_i (d = -step) says they
        are on, in rounds until it settles. Each change is a rank-one term s_i u_i u_i^T of J
        (u_i = sqrt(k_i) n_i on node i's dofs, s_i = +1 on, -1 off) with its force s_i c_i u_i
        (c_i = sqrt(k_i) g_i), solved by the Woodbury identity with J's factorisation:
        step' = step + Z M^-1 (c - U^T step), Z = J^-1 U, M = S + U^T Z. Each changed node costs
        a right-hand side of the factorisation (all of a round's at once); past ``step_solves`` of
        them in a Newton iteration the last settled round's step is kept (the next iteration
        refactorises with the new set). A changed spring's curvature term is left out, so the
        corrected step is that of the linearised springs: Newton's iterates decide convergence,
        and the converged state is the same."""
        if self.step_solves <= 0:
            return
        comm, d, n = self.comm, self.bs, problem.n_owned
        gap, normal, on0 = self._springs_at(problem.u)
        dofs = self.nodes[:, None] * d + np.arange(d)
        root_k = np.sqrt(self.stiffness)
        plain = step.getArray(readonly=True).copy()
        plain_l = np.asarray(comm.bcast(plain[n:] if comm.rank == 0 else None, root=0))
        plain = plain[:n]
        keys: list[tuple[int, int]] = []  # the changed springs solved so far, (rank, node), every rank alike
        zu, zl = np.zeros((n, 0)), np.zeros((problem.n_extra, 0))
        on, best = on0, None
        for _ in range(self.MAX_ROUNDS):
            current = plain if best is None else best[0]
            linear_gap = gap - np.einsum("ij,ij->i", normal, current[dofs])
            want = (linear_gap > SPRING_ONSET) | (self.bilateral & on0)
            if not comm.allreduce(bool(np.any(want != on)), op=MPI.LOR):
                break
            changes = [(r, int(i)) for r, part in enumerate(comm.allgather(np.flatnonzero(want != on0))) for i in part]
            new = [key for key in changes if key not in set(keys)]
            if len(keys) + len(new) > self.step_solves:
                break
            if new:
                columns = np.zeros((n, len(new)))
                for j, (rank, i) in enumerate(new):
                    if rank == comm.rank:
                        columns[dofs[i], j] = root_k[i] * normal[i]
                more_u, more_l = problem.back_solve_columns(columns)
                keys, zu, zl = keys + new, np.hstack([zu, more_u]), np.hstack([zl, more_l])
            on = want
            best = self._woodbury(changes, keys, zu, zl, plain, plain_l, on0, self._spring_gap(gap), normal, root_k,
                                  dofs)
        if best is not None:  # decided alike on every rank (the rounds' test is collective)
            self.corrected += 1
            a = step.getArray()
            a[:n] = best[0]
            if comm.rank == 0:
                a[n:] = best[1]

    MAX_ROUNDS = 12

    def solve_step(self, problem) -> StepRecord:
        """One load step; an attempt that fails with the linearised springs' steps is made again
        without them before the stepper cuts it: near a fold their steps can carry a Newton
        iterate through an element that the plain ones keep (a force-driven ring at its node fold:
        NaN at the step where the plain iterates converge to the fold the check then locates).
        An attempt none of whose Newton steps the springs' set changed is not made again: without
        them it would take the same iterates (the 2.25 um graded full 3D body: each of its
        attempts that stalled against the self-contact's step limit ran twice, to the same
        residuals)."""
        if self.step_solves <= 0:
            return super().solve_step(problem)
        start = SolverState.save(problem, math.nan)
        self.corrected = 0
        rec = super().solve_step(problem)
        if rec.converged or rec.reason == STOPPED or not self.corrected:
            return rec
        start.restore(problem)
        budget, self.step_solves = self.step_solves, 0
        try:
            return rec.then(super().solve_step(problem))
        finally:
            self.step_solves = budget

    def _woodbury(self, changes, keys, zu, zl, plain, plain_l, on0, gap, normal, root_k, dofs):
        """Newton's step with the springs of ``changes`` switched (on where they were off at x, off
        where on), from its solved columns (``keys``: Z = J^-1 U, displacement ``zu`` and
        multipliers ``zl``): the displacement part and the multipliers, on every rank."""
        comm, m = self.comm, len(changes)
        cols = [keys.index(key) for key in changes]
        rows, rhs, sign = np.zeros((m, m)), np.zeros(m), np.zeros(m)  # each rank its own nodes' rows
        for a, (rank, i) in enumerate(changes):
            if rank == comm.rank:
                un = root_k[i] * normal[i]
                sign[a] = -1.0 if on0[i] else 1.0
                rows[a] = un @ zu[dofs[i]][:, cols]
                rhs[a] = root_k[i] * gap[i] - un @ plain[dofs[i]]
        rows, rhs, sign = (comm.allreduce(v) for v in (rows, rhs, sign))
        w = np.linalg.solve(np.diag(sign) + rows, rhs)
        return plain + zu[:, cols] @ w, plain_l + zl[:, cols] @ w

    def add_residual(self, u, b: np.ndarray) -> None:
        gap, normal, _, _ = self._active_terms(u)
        arr = b.reshape(-1, self.bs)
        arr[self.nodes] += (self.stiffness * gap)[:, None] * normal
        self.reaction[:] = self.stiffness * gap  # the obstacle's push on the node, along -n

    def add_jacobian(self, u, K) -> None:
        gap, normal, frame, curv = self._active_terms(u)
        free = (~self.locked_axes).astype(float)
        blocks = self.stiffness[:, None, None] * (np.einsum("ni,nj->nij", normal, normal)
                                                  - gap[:, None, None] * np.einsum("nai,nab,nbj->nij", frame, curv, frame))
        blocks *= np.einsum("ni,nj->nij", free, free)
        if self._P is None:
            self._P = self.T.duplicate()
        full = np.zeros((self.n_owned // self.bs, self.bs, self.bs))
        full[self.nodes] = blocks
        self._set_block_diagonal(self._P, full)
        K.axpy(1.0, self._P, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)

    def rebase(self, u, q) -> None:
        self.active = False

    def destroy(self) -> None:
        super().destroy()
        if self._P is not None:
            self._P.destroy()

    def from_u(self, u, n_owned: int) -> np.ndarray:
        self.active = False
        return u.x.array[:n_owned].copy()

    def to_u(self, q, u, n_owned: int) -> None:
        u.x.array[:n_owned] = q
        u.x.scatter_forward()

    def restore_state(self, state) -> None:
        super().restore_state(state)
        self._prev = self.status.copy()  # the changes of the next step count from the restored set

    def hold_all_on(self, k: int, u) -> None:
        self.status[:] = self.FREE

    def reaction_total(self, u, residual) -> float:
        """The sum of the springs' pushes k_i g_i at ``u``, the nodes that have a spring there
        (collective; ``residual`` unused: the penalty's reaction is its spring's)."""
        gap, _, on = self._springs_at(u)
        return self.comm.allreduce(float(np.sum(self.stiffness[on] * self._spring_gap(gap)[on])))

    def _spring_gap(self, gap: np.ndarray) -> np.ndarray:
        """The gap a node's spring pulls with: past SPRING_ONSET on a one-sided spring, the whole
        gap on the bilateral membrane region."""
        return np.where(self.bilateral, gap, gap - SPRING_ONSET)

    def update_active_set(self, u, residual) -> SweepReport:
        """The penalty's set follows the gaps inside Newton; count its changes over the step."""
        self._active_terms(u)
        changed = int(np.sum(self.status != self._prev))
        self._prev = self.status.copy()
        self.changes_in_step = self.comm.allreduce(changed)
        return SweepReport(0, 0)
