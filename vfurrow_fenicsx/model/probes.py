"""Surface probes: one surface's nodes gathered on every rank, and its material sections.

Owns :class:`SurfaceProbe`: the owned apical (or basal) displacement nodes of a body, their
reference coordinates and structured indices gathered on all ranks, the current
displacement there, the material section at a reference distance from the posterior
pole (``sections.material_section``) and, in 3D, the surface's triangles
(:func:`surface_triangles`: what the self-contact presses on) and their crossing test
(``model.crossings``).
Every rank holds the same arrays, so whatever is computed from them (the observables, the
contact set-up) is the same on every rank.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

from functools import cached_property

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from .crossings import SurfaceCrossings
from .geometry import FACET_REGIONS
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
        self._facet_tags = body.facet_tags
        self.bs = V.dofmap.index_map_bs
        self.degree = V.element.basix_element.degree
        coords = V.tabulate_dof_coordinates()[self.nodes]
        self.X = np.concatenate(comm.allgather(coords))
        self.structure = np.concatenate(comm.allgather(structure[self.nodes]))

    @cached_property
    def global_node(self) -> np.ndarray:
        """The nodes' global (block) indices in V, gathered (N,). Collective the first time."""
        glob = self.u.function_space.dofmap.index_map.local_to_global(self.nodes).astype(np.int64)
        return np.concatenate(self.comm.allgather(glob))

    @cached_property
    def triangles(self) -> np.ndarray:
        """3D: the surface's triangles (F, 3) as positions in the gathered arrays (X, displacement),
        each turned out of its cell (:func:`surface_triangles`), the same on every rank. Collective
        the first time it is asked for."""
        V = self.u.function_space
        triangles = np.concatenate(self.comm.allgather(surface_triangles(V, self._facet_tags,
                                                                         FACET_REGIONS[self.surface])))
        by_global = np.argsort(self.global_node)
        return by_global[np.searchsorted(self.global_node[by_global], triangles)]

    @cached_property
    def crossings(self) -> SurfaceCrossings:
        """3D: the test of where the surface passes through itself (``model.crossings``), on its
        triangles. Collective the first time it is asked for."""
        return SurfaceCrossings(self.triangles, len(self.X))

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


def surface_triangles(V, facet_tags, tag: int) -> np.ndarray:
    """The triangles (F, 3) of the owned facets tagged ``tag`` of a 3D mesh, as global node
    (block) indices of V, each turned so that (c_1 - c_0) x (c_2 - c_0) points out of its cell:
    a Q1 quadrilateral is split into two, a Q2 one (nine nodes) fanned from its centre into eight.
    The corners are ordered round the facet by angle, not by the element's node numbering."""
    mesh = V.mesh
    mesh.topology.create_connectivity(2, 3)
    mesh.topology.create_connectivity(3, 2)
    f2c, c2f = mesh.topology.connectivity(2, 3), mesh.topology.connectivity(3, 2)
    facets = facet_tags.find(tag)
    facets = facets[facets < mesh.topology.index_map(2).size_local]
    layout = V.dofmap.dof_layout
    X = V.tabulate_dof_coordinates()
    glob = V.dofmap.index_map.local_to_global
    dofmap = V.dofmap.list
    cells = np.array([f2c.links(f)[0] for f in facets], dtype=np.int64).reshape(-1)
    local = np.array([int(np.flatnonzero(c2f.links(c) == f)[0]) for f, c in zip(facets, cells)], dtype=np.int64)
    triangles, order = [], []
    for side in np.unique(local):  # the facets that are the same local facet of their cell, at once
        order.append(np.flatnonzero(local == side))
        on = cells[order[-1]]
        dofs = dofmap[on][:, np.asarray(layout.entity_closure_dofs(2, int(side)))]
        pts = X[dofs]
        mean = pts.mean(axis=1)
        out = mean - X[dofmap[on]].mean(axis=1)
        t1 = pts[:, 0] - mean
        t1 -= (np.einsum("ij,ij->i", t1, out) / np.einsum("ij,ij->i", out, out))[:, None] * out
        t2 = np.cross(out, t1)
        rows = np.arange(len(on))[:, None]
        if dofs.shape[1] == 9:  # the centre node, then the ring round it
            centre = np.argmin(np.linalg.norm(pts - mean[:, None], axis=2), axis=1)
            ring = np.array([np.delete(np.arange(9), c) for c in centre])
        else:
            centre, ring = None, np.tile(np.arange(dofs.shape[1]), (len(on), 1))
        rel = pts[rows, ring] - mean[:, None]
        angle = np.arctan2(np.einsum("fkj,fj->fk", rel, t2), np.einsum("fkj,fj->fk", rel, t1))
        ring = dofs[rows, ring[rows, np.argsort(angle, axis=1)]]  # counterclockwise seen from outside
        m = ring.shape[1]
        if centre is None:
            fan = [np.stack([ring[:, 0], ring[:, k], ring[:, k + 1]], axis=1) for k in range(1, m - 1)]
        else:
            hub = dofs[np.arange(len(on)), centre]
            fan = [np.stack([hub, ring[:, k], ring[:, (k + 1) % m]], axis=1) for k in range(m)]
        triangles.append(np.stack(fan, axis=1))
    if not triangles:
        return np.zeros((0, 3), np.int64)
    local_tris = np.empty((len(facets),) + triangles[0].shape[1:], np.int32)  # in the facets' order
    for rows, fans in zip(order, triangles):
        local_tris[rows] = fans
    return glob(local_tris.ravel()).astype(np.int64).reshape(-1, 3)
