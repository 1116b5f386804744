"""The near null space of elasticity: the rigid body modes that smoothed aggregation coarsens with.

Owns the translations and rotations of a body as vectors of a displacement space's owned
dofs, orthonormalised by dolfinx (``dolfinx.la.orthonormalize``, as dolfinx's elasticity demo
builds them), and the orthonormal copies of reduced modes (the held nodes' frames, contact)
that a PETSc near null space takes.
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem, la
from petsc4py import PETSc


def _orthonormal_vecs(arrays: list[np.ndarray], V: fem.FunctionSpace) -> list[PETSc.Vec]:
    """PETSc vectors of V's owned dofs spanning the same space as ``arrays`` (owned values), orthonormal."""
    imap, bs = V.dofmap.index_map, V.dofmap.index_map_bs
    n = imap.size_local * bs
    basis = [la.vector(imap, bs=bs, dtype=PETSc.ScalarType) for _ in arrays]
    for b, a in zip(basis, arrays):
        b.array[:n] = a
        b.array[n:] = 0.0
        b.scatter_forward()
    la.orthonormalize(basis)
    # copies: a PETSc null space locks its vectors read-only, so they must not be the la vectors' buffers
    return [PETSc.Vec().createWithArray(b.array[:n].copy(), bsize=bs, comm=V.mesh.comm) for b in basis]


def rigid_body_modes(V: fem.FunctionSpace) -> list[PETSc.Vec]:
    """The translations and rotations of the body as orthonormal vectors of V's owned dofs (3 in 2D, 6 in 3D)."""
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
    return _orthonormal_vecs([f.reshape(-1) for f in fields], V)


def orthonormal_copies(vectors: list[PETSc.Vec], V: fem.FunctionSpace) -> list[PETSc.Vec]:
    """Orthonormal copies of vectors of V's owned dofs (the reduced modes of a near null space)."""
    return _orthonormal_vecs([v.getArray(readonly=True) for v in vectors], V)
