"""Series: a run's fields as one XDMF time series, all of them on one grid per written step.

Owns the layout of ``solution.xdmf`` + ``.h5`` (``output`` names the files): the domain's only
grid is a temporal collection; its grid at each written tau holds the mesh and every field as
an attribute of it, the displacement and the contact fields at the nodes (``Center="Node"``,
vectors with three components, also in 2D), the DG0 fields (region, stresses, det Fe,
omega_ac, omega_el) at the cells (``Center="Cell"``). ParaView's XDMF readers then show one
block, and Warp By Vector carries all its arrays to the warped body.

Why written here (ElementTree and h5py) and not by a library: dolfinx's ``XDMFFile`` writes
every function as a grid of its own (ParaView shows a block per field, and warping the
displacement's block leaves the others behind); its ``VTXWriter`` needs ADIOS2, which the
dolfinx wheel lacks; meshio's ``TimeSeriesWriter`` keeps the XML in memory until it is
closed (a killed run would leave none) and cannot append (a resumed run goes on in the file).

The .h5 holds ``/Mesh/geometry`` (nodes, 3), ``/Mesh/topology`` (cells, nodes per cell, in
XDMF's node order, which is VTK's) and ``/Step/<k>/<field>`` for the k-th written step, a
scalar as (n, 1). Nodes are in the mesh file's order (``input_global_indices``) and cells in
its order (``original_cell_index``): the file is the same whatever the rank count, so a run
resumed on another rank count goes on in the same series, and the nodes' structured indices
(``solution_structure.npy``) are written in the same order (:meth:`FieldSeries.gather_nodes`).
Every rank sends its owned nodes and cells to rank 0, which alone writes (no parallel HDF5
needed): every method is collective. After each written step the .h5 is flushed and the XML
rewritten whole (atomically), so a killed run leaves a readable series up to its last
written step.

:func:`truncate_series` cuts a series back to a tau for a resumed run; :func:`same_mesh`
tells whether a series' mesh is this run's.
"""

from __future__ import annotations

from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

# isort: split

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from dolfinx.cpp.io import perm_vtk

from ..model.body import geometry_nodes

GEOMETRY, TOPOLOGY, STEPS = "Mesh/geometry", "Mesh/topology", "Step"
SERIES_NAME = "solution"
# XDMF's names of the cells (topological dimension, nodes per cell)
_TOPOLOGY_TYPE = {(2, 4): "Quadrilateral", (2, 9): "Quadrilateral_9", (3, 8): "Hexahedron", (3, 27): "Hexahedron_27"}


class MeshOrder:
    """The file's order of this mesh's nodes and cells, and the gathering into it (collective).

    Rank 0 holds, after :meth:`gather_nodes` or :meth:`gather_cells`, the whole array in the
    file's order; the other ranks get None."""

    def __init__(self, mesh):
        self.mesh, self.comm = mesh, mesh.comm
        geometry, topology = mesh.geometry, mesh.topology
        self.owned_nodes = geometry.index_map().size_local
        self.owned_cells = topology.index_map(topology.dim).size_local
        inputs = np.asarray(geometry.input_global_indices, dtype=np.int64)
        node_keys = self.comm.gather(inputs[: self.owned_nodes], root=0)
        cell_keys = self.comm.gather(np.asarray(topology.original_cell_index[: self.owned_cells], dtype=np.int64), root=0)
        self._node_order = self._cell_order = self._sorted_inputs = None
        if self.comm.rank == 0:
            keys = np.concatenate(node_keys)
            self._node_order = np.argsort(keys, kind="stable")
            self._sorted_inputs = keys[self._node_order]
            self._cell_order = np.argsort(np.concatenate(cell_keys), kind="stable")
        dofmap = geometry.dofmaps[0]
        nodes_per_cell = dofmap.shape[1]
        self.topology_type = _TOPOLOGY_TYPE[(topology.dim, nodes_per_cell)]
        to_vtk = np.argsort(perm_vtk(topology.cell_type, nodes_per_cell))  # perm_vtk maps VTK to dolfinx order
        self._cell_inputs = inputs[dofmap[: self.owned_cells]][:, to_vtk]

    def gather_nodes(self, owned: np.ndarray) -> np.ndarray | None:
        """The owned nodes' rows of every rank, on rank 0 in the file's node order."""
        parts = self.comm.gather(np.asarray(owned[: self.owned_nodes]), root=0)
        return None if parts is None else np.concatenate(parts)[self._node_order]

    def gather_cells(self, owned: np.ndarray) -> np.ndarray | None:
        """The owned cells' rows of every rank, on rank 0 in the file's cell order."""
        parts = self.comm.gather(np.asarray(owned[: self.owned_cells]), root=0)
        return None if parts is None else np.concatenate(parts)[self._cell_order]

    def geometry(self) -> np.ndarray | None:
        return self.gather_nodes(self.mesh.geometry.x)

    def topology(self) -> np.ndarray | None:
        """Each cell's nodes as indices into :meth:`geometry`, in VTK's order within the cell."""
        cells = self.gather_cells(self._cell_inputs)
        return None if cells is None else np.searchsorted(self._sorted_inputs, cells).astype(np.int64)


class _Field:
    """One function as the series writes it: its values on the owned nodes or cells."""

    def __init__(self, f, order: MeshOrder):
        self.f, self.name = f, f.name
        V = f.function_space
        self.bs = V.dofmap.index_map_bs
        self.at_cells = V.element.basix_element.degree == 0 and V.element.basix_element.discontinuous
        if self.at_cells:
            self.dofs = V.dofmap.list[: order.owned_cells, 0]
        else:  # the dof of every geometry node: the space shares the geometry's nodes
            nodes = geometry_nodes(V, f"field {self.name}")
            self.dofs = np.empty(len(order.mesh.geometry.x), dtype=np.int64)
            self.dofs[nodes] = np.arange(len(nodes))

    def values(self, order: MeshOrder) -> np.ndarray | None:
        v = self.f.x.array.reshape(-1, self.bs)[self.dofs]
        if self.bs > 1 and self.bs < 3:
            v = np.hstack([v, np.zeros((len(v), 3 - self.bs))])  # ParaView warps by 3-vectors only
        return order.gather_cells(v) if self.at_cells else order.gather_nodes(v)


def _item(parent: ET.Element, h5: str, dataset: str, shape: tuple[int, ...], number: str = "Float") -> ET.Element:
    item = ET.SubElement(parent, "DataItem", Dimensions=" ".join(map(str, shape)), NumberType=number,
                         Precision="8", Format="HDF")
    item.text = f"{h5}:/{dataset}"
    return item


def _parse(path: Path) -> ET.ElementTree:
    ET.register_namespace("xi", "https://www.w3.org/2001/XInclude")
    return ET.parse(path)


def _temporal(root: ET.Element) -> list[ET.Element]:
    return [g for g in root.iter("Grid") if g.get("CollectionType") == "Temporal"]


class FieldSeries:
    """``path`` (an .xdmf) and its .h5: the fields written at each tau (collective).

    New (``append`` False): the mesh is written at once and the series starts empty. Appended:
    the series, cut back by :func:`truncate_series` and of this mesh (:func:`same_mesh`), goes on.
    """

    def __init__(self, path: Path, mesh, fields: list, append: bool = False):
        import h5py

        self.path, self.comm = Path(path), mesh.comm
        self.h5_name = self.path.with_suffix(".h5").name
        self.order = MeshOrder(mesh)
        self.fields = [_Field(f, self.order) for f in fields]
        X, cells = self.order.geometry(), self.order.topology()
        self._h5 = self._tree = None
        if self.comm.rank != 0:
            return
        self._shape = {"geometry": X.shape, "topology": cells.shape}
        if append:
            self._h5 = h5py.File(self.path.with_suffix(".h5"), "a")
            self._tree = _parse(self.path)
            self._series = _temporal(self._tree.getroot())[0]
            self._written = len(self._series.findall("Grid"))
        else:
            self._h5 = h5py.File(self.path.with_suffix(".h5"), "w")
            self._h5.create_dataset(GEOMETRY, data=X)
            self._h5.create_dataset(TOPOLOGY, data=cells)
            root = ET.Element("Xdmf", Version="3.0")
            self._series = ET.SubElement(ET.SubElement(root, "Domain"), "Grid", Name=SERIES_NAME, GridType="Collection",
                                         CollectionType="Temporal")
            self._tree, self._written = ET.ElementTree(root), 0
            self._write_xml()

    def gather_nodes(self, owned: np.ndarray) -> np.ndarray | None:
        """Per-node rows (owned nodes first, as dolfinx orders them) in this file's node order, on rank 0."""
        return self.order.gather_nodes(owned)

    def write(self, tau: float) -> None:
        """Every field's values now, as the grid of time ``tau``."""
        values = [(field, field.values(self.order)) for field in self.fields]
        if self.comm.rank != 0:
            return
        k, h5 = self._written, self.h5_name
        grid = ET.SubElement(self._series, "Grid", Name=f"step_{k}", GridType="Uniform")
        ET.SubElement(grid, "Time", Value=repr(float(tau)))
        topology = ET.SubElement(grid, "Topology", TopologyType=self.order.topology_type,
                                 NumberOfElements=str(self._shape["topology"][0]),
                                 NodesPerElement=str(self._shape["topology"][1]))
        _item(topology, h5, TOPOLOGY, self._shape["topology"], "Int")
        _item(ET.SubElement(grid, "Geometry", GeometryType="XYZ"), h5, GEOMETRY, self._shape["geometry"])
        for field, v in values:
            v = v.reshape(len(v), -1)
            dataset = f"{STEPS}/{k}/{field.name}"
            if dataset in self._h5:  # left by a killed run after its checkpoint, not named by the XML
                del self._h5[dataset]
            self._h5.create_dataset(dataset, data=v)
            attribute = ET.SubElement(grid, "Attribute", Name=field.name, AttributeType="Vector" if v.shape[1] > 1 else "Scalar",
                                      Center="Cell" if field.at_cells else "Node")
            _item(attribute, h5, dataset, v.shape)
        self._h5.flush()  # the data first: the XML then names only what the .h5 has
        self._written += 1
        self._write_xml()

    def _write_xml(self) -> None:
        ET.indent(self._tree)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self._tree.write(tmp, encoding="utf-8", xml_declaration=True)
        tmp.replace(self.path)

    def close(self) -> None:
        if self._h5 is not None:
            self._h5.close()
            self._h5 = None


def truncate_series(xdmf: Path, tau: float) -> str | None:
    """Cut an XDMF time series (rank 0) back to the times <= tau, for a resumed run to go on
    with: the grids of later times leave the XML and the .h5 keeps only the step datasets the
    XML names. None when the series is fit to go on, else why not (missing, unreadable, or
    not a series of this layout, as written before it)."""
    import h5py

    xdmf = Path(xdmf)
    if not xdmf.is_file():
        return f"no {xdmf.name}"
    try:
        tree = _parse(xdmf)
    except ET.ParseError as err:
        return f"{xdmf.name} unreadable ({err})"
    series = _temporal(tree.getroot())
    if len(series) != 1:
        return f"{xdmf.name} is not one series of all fields (written by an earlier version)"
    rewrite = False
    try:
        for grid in list(series[0].findall("Grid")):
            if float(grid.find("Time").get("Value")) > tau + 1e-12 * max(1.0, abs(tau)):
                series[0].remove(grid)
                rewrite = True
        named = {item.text.strip().split(":/", 1)[1] for item in tree.getroot().iter("DataItem")}
        with h5py.File(xdmf.with_suffix(".h5"), "r+") as f:
            stale: list[str] = []
            f.visititems(lambda name, obj: stale.append(name) if isinstance(obj, h5py.Dataset)
                         and name.startswith(STEPS + "/") and name not in named else None)
            for name in stale:  # written after the checkpoint: written again by the resumed run
                del f[name]
            missing = [name for name in named if name not in f]
    except (OSError, AttributeError, ValueError, IndexError) as err:
        return f"{xdmf.name} or its .h5 unreadable ({err})"
    if missing:
        return f"{xdmf.with_suffix('.h5').name} lacks {missing[0]}"
    if rewrite:
        tmp = xdmf.with_name(f".{xdmf.name}.{os.getpid()}.tmp")
        tree.write(tmp, encoding="utf-8", xml_declaration=True)
        tmp.replace(xdmf)
    return None


def same_mesh(mesh, xdmf: Path) -> bool:
    """Whether the series ``xdmf`` is written on ``mesh`` (collective): its nodes and cells are
    this mesh's in the file's order (:class:`MeshOrder`), whatever the rank count."""
    import h5py

    order = MeshOrder(mesh)
    X, cells = order.geometry(), order.topology()
    same = False
    if mesh.comm.rank == 0:
        try:
            with h5py.File(Path(xdmf).with_suffix(".h5"), "r") as f:
                same = np.array_equal(f[GEOMETRY][()], X) and np.array_equal(f[TOPOLOGY][()], cells)
        except (OSError, KeyError):
            same = False
    return mesh.comm.bcast(same, root=0)
