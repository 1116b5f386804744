"""The hold on the rotation about the axis of the full ring or body of a mesoderm off the
midline: a spring on one apical node's displacement along its tangent round the axis, an energy
term of the bordered problem (:class:`~vfurrow_fenicsx.solver.reduction.EnergyTerm`).

The rigid pins (``geometry.rigid_pins``) hold coordinate components. The rotation is held alone
only where the centred body's tissue does not slide (``geometry.rotation_hold_point``: opposite
the furrow, or at its centre); elsewhere the tissue slides towards the furrow, and a pin there
turns the whole body back by that slide (4 to 13 deg on the coarse 3D body: a rigid motion that
the self-contact's first contact did not survive, docs/model.md section 9). There the tangent is
a coordinate direction only at centres that are multiples of 90 deg, so the hold is the energy
k (u . t)^2 / 2 of that node's displacement u along the tangent t: it vanishes on the centred
body's state turned, so that state is the answer whatever k; k only makes the rotation's mode
stiff, E T (the forms are per E: k = T), about an element's own stiffness.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import numpy as np
from dolfinx import fem
from dolfinx import mesh as dmesh
from mpi4py import MPI
from petsc4py import PETSc

from .geometry import MeshGenerationError


class RotationHold:
    """The spring on the tangential displacement of the apical node at ``point`` (the owning
    rank adds its gradient and Hessian; every rank answers the collective queries)."""

    def __init__(self, V: fem.FunctionSpace, point, tangent, stiffness: float, size: float):
        mesh = V.mesh
        self.comm = mesh.comm
        gdim = mesh.geometry.dim
        p = np.asarray(point[:gdim], dtype=float)
        vertices = dmesh.locate_entities(mesh, 0, lambda x: np.linalg.norm(x[:gdim].T - p, axis=1) < 1e-6 * size)
        if self.comm.allreduce(len(vertices)) == 0:
            raise MeshGenerationError(f"the rotation's hold point {tuple(point)} is not a mesh vertex")
        bs = V.dofmap.index_map_bs
        n_owned = V.dofmap.index_map.size_local * bs
        # the node's x and y dofs (unrolled), where this rank owns them
        dofs = [fem.locate_dofs_topological(V.sub(c), 0, vertices) for c in (0, 1)]
        dofs = [d[d < n_owned] for d in dofs]
        self.local = np.array([d[0] for d in dofs], dtype=np.int32) if len(dofs[0]) else np.zeros(0, np.int32)
        if len(self.local):
            node = self.local[0] // bs
            first = int(V.dofmap.index_map.local_to_global(np.array([node], dtype=np.int32))[0]) * bs
            self.rows = np.array([first, first + 1], dtype=PETSc.IntType)
        self.tangent = np.asarray(tangent[:2], dtype=float)
        self.stiffness = float(stiffness)

    def _slide(self, u: fem.Function) -> float:
        """The held node's displacement along the tangent (0 where this rank does not own it)."""
        return float(u.x.array[self.local] @ self.tangent) if len(self.local) else 0.0

    def add_residual(self, u: fem.Function, b: np.ndarray) -> None:
        if len(self.local):
            b[self.local] += self.stiffness * self._slide(u) * self.tangent

    def add_jacobian(self, u: fem.Function, K) -> None:
        if len(self.local):
            block = self.stiffness * np.outer(self.tangent, self.tangent)
            K.setValues(self.rows, self.rows, block.ravel(), addv=PETSc.InsertMode.ADD_VALUES)
        K.assemble()

    def step_fraction(self, start: np.ndarray, trial: np.ndarray) -> float:
        return 1.0  # a spring allows every state

    def hold(self, on: bool) -> None:
        """No choices to hold: the energy is smooth."""

    def admissible(self, u: fem.Function, start: np.ndarray) -> bool:
        return True

    def settled(self, before: np.ndarray, after: np.ndarray) -> bool:
        return True  # no choices: the energy is smooth

    def reaction(self, u: fem.Function) -> float:
        """|k (u . t)|, per E: the hold's force, 0 on the centred body's state turned (collective)."""
        return self.comm.allreduce(abs(self.stiffness * self._slide(u)), op=MPI.MAX)
