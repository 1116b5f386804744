"""Surface probes: one surface's nodes gathered on every rank, and its material sections.

Owns :class:`SurfaceProbe`: the owned apical (or basal) displacement nodes of a body, their
reference coordinates and structured indices gathered on all ranks, the current
displacement there, and the material section at a reference distance from the posterior
pole (``sections.material_section``). Every rank holds the same arrays, so whatever is
computed from them (the observables, the contact set-up) is the same on every rank.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from .sections import Section, material_section, trunk_span


class SurfaceProbe:
    """One surface's owned nodes: reference coordinates, structured indices and current
    displacement, gathered on all ranks (so every rank computes the same numbers)."""

    def __init__(self, u: fem.Function, body, surface: str):
        V = u.function_space
        comm = V.mesh.comm
        structure = body.node_structure(V)
        n_owned = V.dofmap.index_map.size_local
        level = 0 if surface == "apical" else comm.allreduce(int(structure[:, 2].max(initial=0)), op=MPI.MAX)
        self.surface = surface
        self.u, self.comm = u, comm
        self.nodes = np.flatnonzero(structure[:n_owned, 2] == level).astype(np.int32)
        self.bs = V.dofmap.index_map_bs
        self.degree = V.element.basix_element.degree
        coords = V.tabulate_dof_coordinates()[self.nodes]
        self.X = np.concatenate(comm.allgather(coords))
        self.structure = np.concatenate(comm.allgather(structure[self.nodes]))

    def displacement(self, values: np.ndarray | None = None) -> np.ndarray:
        """The surface's displacement (N, 3), gathered: of u, or of ``values`` (a copy of u's
        local array at another state)."""
        local = (self.u.x.array if values is None else values).reshape(-1, self.bs)[self.nodes]
        u = np.concatenate(self.comm.allgather(local))
        if self.bs == 2:
            u = np.hstack([u, np.zeros((len(u), 1))])
        return u

    def section(self, s_ref: float, half_length: float, dimension: int) -> Section:
        """The material section at reference distance s_ref from the posterior pole (``sections``)."""
        return material_section(self.X, self.X + self.displacement(), self.structure, self.surface,
                                s_ref, half_length, dimension, self.degree)

    def trunk_span(self, half_length: float) -> tuple[float, float]:
        """From where to where (um from the posterior pole) this surface has material sections (3D)."""
        return trunk_span(self.X, self.structure, self.surface, half_length)
