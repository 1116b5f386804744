"""Body: the reference body on a communicator, with the fields the model reads from it.

Owns :class:`Body` (the dolfinx mesh built by ``meshing`` with its region and surface tags,
the through-thickness coordinate ``xi`` (-1 apical, +1 basal), the outward shell normal
``e_n``, the region weights of the mesoderm and the ectoderm, and every node's structured
indices), :func:`load_body`, which builds or reuses the scene's mesh and these fields, and
:func:`geometry_nodes`, the geometry node of every node of a Lagrange space of the
geometry's degree (how such a space's values are put on the mesh's nodes).
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

from dataclasses import dataclass

import numpy as np
from dolfinx import fem

from ..config import Geometry as GeometryConfig
from ..config import Mesh as MeshConfig
from .geometry import ECTODERM, MESODERM, foot_points, smoothstep
from .meshing import VaryingFields, cached_msh, read_msh, read_structure


@dataclass
class Body:
    """The reference body on a communicator, with the fields the model reads from it."""

    mesh: object
    cell_tags: object
    facet_tags: object
    xi: object          # through-thickness coordinate, -1 apical .. +1 basal
    normal: object      # outward shell normal (apical foot point)
    chi_meso: object    # region weights: per-cell indicators or smooth fields
    chi_ecto: object
    structure: np.ndarray  # (geometry nodes, 3) meshing.STRUCTURE indices, owned and ghost

    def node_structure(self, V) -> np.ndarray:
        """``structure`` per node (block) of V, a Lagrange space of the geometry's degree."""
        return self.structure[geometry_nodes(V, "node structure")]

    def node_inputs(self, V) -> np.ndarray:
        """The mesh file's index of every node (block) of V (``input_global_indices``): the
        same node has the same index whatever the rank count (checkpoints key nodes by it)."""
        inputs = np.asarray(self.mesh.geometry.input_global_indices, dtype=np.int64)
        return inputs[geometry_nodes(V, "node inputs")]


def geometry_nodes(V, what: str = "geometry nodes") -> np.ndarray:
    """The local geometry node of every local node (block) of V, a Lagrange space of the
    geometry's degree: the two share their nodes cell by cell (``what`` names the caller in
    the error when they do not)."""
    geometry = V.mesh.geometry
    if V.element.basix_element.degree != geometry.cmaps[0].degree or V.dofmap.list.shape[1] != geometry.dofmaps[0].shape[1]:
        raise ValueError(f"{what}: the space's degree differs from the geometry's")
    imap = V.dofmap.index_map
    node = np.empty(imap.size_local + imap.num_ghosts, dtype=np.int64)
    node[V.dofmap.list.ravel()] = geometry.dofmaps[0].ravel()
    return node


def _last_foot_points(geo: GeometryConfig):
    """``foot_points`` that keeps its last answer: the projection onto the outline is the costliest
    part of building the body, and every field of it interpolates at the same points."""
    last: dict = {}

    def feet(x: np.ndarray):
        if "x" not in last or last["x"].shape != x.shape or not np.array_equal(last["x"], x):
            last.update(x=x.copy(), feet=foot_points(geo, x))
        return last["feet"]

    return feet


def load_body(geo: GeometryConfig, msh: MeshConfig, comm, activation: VaryingFields | None = None) -> Body:
    """Build (or reuse) the scene's mesh and the model's geometric fields on ``comm`` (a graded
    mesh keeps its fine zone where the fields of ``activation`` vary: the scene's ``varying_fields``)."""
    path = cached_msh(geo, msh, comm, activation)
    data = read_msh(path, comm, geo.dimension)
    mesh, cell_tags, facet_tags = data.mesh, data.cell_tags, data.facet_tags
    d = geo.dimension
    deg = mesh.geometry.cmaps[0].degree
    Q = fem.functionspace(mesh, ("Lagrange", deg))
    Qv = fem.functionspace(mesh, ("Lagrange", deg, (d,)))
    xi, normal = fem.Function(Q, name="xi"), fem.Function(Qv, name="e_n")
    feet = _last_foot_points(geo)  # Q and Qv interpolate at the same points: project them once
    xi.interpolate(lambda x: feet(x)[0])
    normal.interpolate(lambda x: feet(x)[1][:d])
    if geo.border_width == 0:
        D0 = fem.functionspace(mesh, ("DG", 0))
        chis = []
        for tag in (MESODERM, ECTODERM):
            chi = fem.Function(D0)
            cells = cell_tags.find(tag)
            chi.x.array[D0.dofmap.list[cells, 0]] = 1.0
            chi.x.scatter_forward()
            chis.append(chi)
    else:
        b = geo.border_width
        h = np.radians(geo.mesoderm_half_angle)
        z_cap = geo.length / 2 - geo.cap_length

        def weights(x):
            _, _, theta, r_foot, z_foot = feet(x)
            trunk = smoothstep(z_cap - np.abs(z_foot), b) if d == 3 else np.ones_like(theta)
            # h = 0: no mesoderm (the step would still give 1/2 on the midline)
            meso = smoothstep((h - np.abs(theta)) * r_foot, b) if h > 0 else np.zeros_like(theta)
            return trunk * meso, trunk * (1 - meso)

        chis = []
        for k in range(2):
            chi = fem.Function(Q)
            chi.interpolate(lambda x, k=k: weights(x)[k])
            chis.append(chi)
    return Body(mesh, cell_tags, facet_tags, xi, normal, chis[0], chis[1], read_structure(path, data.mesh))
