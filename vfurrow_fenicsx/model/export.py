"""Export: the scene's tagged mesh in formats other tools read (ParaView, Gmsh, Abaqus).

This module owns writing the arrays of ``meshing.build_arrays`` for other tools, so that a
scene can be looked at in ParaView or Gmsh or cross-checked in another solver: the names of
the formats and the parsing of ``mesh --format``, the conversion from Gmsh's node order (the
builders') to meshio's (VTK's), how each format keeps the region and surface tags, and the
Abaqus input, written here rather than by meshio. It writes on rank 0 only, but for the
default of ``mesh``, ``mesh.xdmf`` (``--format xdmf``), which dolfinx writes collectively
with its region and surface tags (``write_mesh_xdmf``); :func:`write_mesh` writes any of them.

Files, in the output folder (tags as in ``geometry.CELL_REGIONS`` / ``FACET_REGIONS``):

- ``mesh.vtu`` (ParaView), by meshio: one unstructured grid holding the cells and the
  tagged facets; cell data ``region`` (1 mesoderm, 2 ectoderm, 3 anterior, 4 posterior; 0
  on facets) and ``surface`` (1 apical, 2 basal, 3 symmetry_x, 4 symmetry_z; 0 on cells).
  Q2 cells are VTK's tri-quadratic hexahedra (bi-quadratic quads in 2D).
- ``mesh.msh`` (Gmsh 2.2 ASCII), by meshio: cells and facets with per-element physical and
  geometrical (entity) tag both equal to the region or surface tag, and ``$PhysicalNames``
  naming them, so Gmsh lists the physical groups and ``meshio.read`` returns
  ``gmsh:physical`` / ``gmsh:geometrical`` and the names in ``field_data``. Not 4.1: meshio's
  4.1 writer keeps physical tags only in ``$Entities``, which it builds from a
  classification of the nodes on entities that this mesh does not have.
- ``mesh.inp`` (Abaqus; read back by meshio): nodes, elements, one ``*ELSET`` per region
  (``mesoderm``, ...), one ``*NSET`` per surface (``apical``, ``basal``, ``symmetry_x``,
  ``symmetry_z``: the nodes of its facets) and, for loads, contact or a fluid cavity, one
  element-based ``*SURFACE`` per surface (``apical_faces``, ...: element and face S1..S6 /
  S1..S4). Elements: C3D8 (Q1) and C3D20 (Q2; Abaqus has no 27-node brick that meshio
  reads, so the face and centre nodes of the Q2 cells are left out); in 2D the plane-strain
  CPE4 and CPE8 (Abaqus has no 9-node plane element; the centre node is left out) with
  two coordinates per node. Only the nodes of these elements are written, renumbered
  from 1. meshio 5.3 does not know the plane-strain names: read the 2D file back with
  :func:`read`, which teaches them to meshio for the call.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

import numpy as np

from .geometry import CELL_REGIONS, FACET_REGIONS, MeshGenerationError

#: the names ``mesh --format`` takes; ``xdmf`` (the default) is written by dolfinx
FORMATS = ("vtu", "msh", "inp", "xdmf")
EXPORTED = ("vtu", "msh", "inp")

# meshio cell type by (topological dimension, degree)
MESHIO_TYPE = {(3, 1): "hexahedron", (3, 2): "hexahedron27", (2, 1): "quad", (2, 2): "quad9",
                (1, 1): "line", (1, 2): "line3"}

# Gmsh order -> meshio (= VTK) order: vtk_cell = gmsh_cell[:, perm]. The hexahedron27 row is
# meshio's own (meshio.gmsh.common._gmsh_to_meshio_order); Gmsh's local node coordinates
# (gmsh.model.mesh.getElementProperties) taken in this order equal VTK 9.7's parametric
# coordinates of vtkTriQuadraticHexahedron. quad9 and line3 (and all Q1 types) agree as they
# are: edges 0-1, 1-2, 2-3, 3-0, then the centre.
_GMSH_TO_VTK = {
    "hexahedron27": np.array([0, 1, 2, 3, 4, 5, 6, 7,
                              8, 11, 13, 9, 16, 18, 19, 17, 10, 12, 14, 15,
                              22, 23, 21, 24, 20, 25, 26]),
}

# Abaqus: element type by (gdim, degree), nodes kept per element (the first ones in VTK
# order: VTK's quadratic hexahedron / quad are the first 20 / 8 nodes of the tri- /
# bi-quadratic ones and number like C3D20 / CPE8), and the corners of faces S1.. (0-based)
ABAQUS_TYPE = {(3, 1): ("C3D8", 8), (3, 2): ("C3D20", 20), (2, 1): ("CPE4", 4), (2, 2): ("CPE8", 8)}
_ABAQUS_FACES = {
    3: [(0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)],
    2: [(0, 1), (1, 2), (2, 3), (3, 0)],
}
_ABAQUS_TO_MESHIO = {"CPE4": "quad", "CPE4R": "quad", "CPE8": "quad8", "CPE8R": "quad8"}
_PER_LINE = 8  # set entries per data line (Abaqus takes at most 16)


# ------------------------------------------------------------------------ --format
def parse_formats(text: str) -> list[str]:
    """``"vtu,msh"`` -> ``["vtu", "msh"]``; ValueError naming an unknown format."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    choose = f"(choose from {', '.join(FORMATS)})"
    if not names:
        raise ValueError(f"no format given {choose}")
    for name in names:
        if name.lower() not in FORMATS:
            raise ValueError(f"unknown format {name!r} {choose}")
    return list(dict.fromkeys(n.lower() for n in names))


class FormatsAction(argparse.Action):
    """argparse action of ``--format``: a checked list, or the parser's error (exit 2)."""

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            setattr(namespace, self.dest, parse_formats(values))
        except ValueError as err:
            parser.error(f"{option_string}: {err}")


# ------------------------------------------------------------------ node order, tags
def to_vtk_order(cell_type: str, cells: np.ndarray) -> np.ndarray:
    """Cells of a meshio type from Gmsh node order to meshio's (VTK's)."""
    perm = _GMSH_TO_VTK.get(cell_type)
    return cells if perm is None else cells[:, perm]


def _blocks(arrays):
    """(cell type, cells) and (facet type, facets), both in meshio order."""
    ctype = MESHIO_TYPE[(arrays.gdim, arrays.degree)]
    ftype = MESHIO_TYPE[(arrays.gdim - 1, arrays.degree)]
    return (ctype, to_vtk_order(ctype, arrays.cells)), (ftype, to_vtk_order(ftype, arrays.facets))


def _write_vtu(arrays, path: Path) -> None:
    import meshio

    cells, facets = _blocks(arrays)
    nc, nf = len(arrays.cells), len(arrays.facets)
    region = [arrays.cell_tags.astype(np.int32), np.zeros(nf, np.int32)]
    surface = [np.zeros(nc, np.int32), arrays.facet_tags.astype(np.int32)]
    mesh = meshio.Mesh(arrays.nodes, [cells, facets], cell_data={"region": region, "surface": surface})
    meshio.write(path, mesh, file_format="vtu")


def _write_msh(arrays, path: Path) -> None:
    import meshio

    cells, facets = _blocks(arrays)
    tags = [arrays.cell_tags.astype(np.int32), arrays.facet_tags.astype(np.int32)]
    names = {}
    for regions, dim, present in ((CELL_REGIONS, arrays.gdim, arrays.cell_tags),
                                  (FACET_REGIONS, arrays.gdim - 1, arrays.facet_tags)):
        for name, tag in regions.items():
            if np.any(present == tag):
                names[name] = np.array([tag, dim])
    mesh = meshio.Mesh(arrays.nodes, [cells, facets], field_data=names,
                       cell_data={"gmsh:physical": tags, "gmsh:geometrical": [t.copy() for t in tags]})
    meshio.write(path, mesh, file_format="gmsh22", binary=False)


# -------------------------------------------------------------------------- Abaqus
def abaqus_arrays(arrays):
    """The Abaqus view of the mesh, everything 0-based.

    Returns (element type, nodes (n, gdim), elements (ne, k) in Abaqus order, node
    numbers kept (into ``arrays.nodes``), {surface: nodes}, {surface: (element, face)}).
    """
    (_, cells), (_, facets) = _blocks(arrays)
    etype, keep = ABAQUS_TYPE[(arrays.gdim, arrays.degree)]
    cells = cells[:, :keep]
    used = np.unique(cells)
    new = np.full(len(arrays.nodes), -1)
    new[used] = np.arange(len(used))
    elements = new[cells]
    node_sets, faces = {}, {}
    corners = 2 ** (arrays.gdim - 1)
    owner = {}
    for k, local in enumerate(_ABAQUS_FACES[arrays.gdim]):
        for e, key in enumerate(np.sort(elements[:, local], axis=1)):
            owner.setdefault(tuple(key), []).append((e, k))
    fnodes = new[facets]
    for name, tag in FACET_REGIONS.items():
        sel = arrays.facet_tags == tag
        if not np.any(sel):
            continue
        ids = fnodes[sel]
        node_sets[name] = np.unique(ids[ids >= 0])
        pairs = []
        for key in np.sort(ids[:, :corners], axis=1):
            hits = owner.get(tuple(key), [])
            if len(hits) != 1:  # a tagged facet is a boundary face of exactly one cell
                raise MeshGenerationError(f"{name} facet {tuple(key)} is a face of {len(hits)} cells")
            pairs.append(hits[0])
        faces[name] = np.array(sorted(pairs))
    return etype, arrays.nodes[used][:, :arrays.gdim], elements, used, node_sets, faces


def _real(x: float) -> str:
    """A float in at most 20 characters, as Abaqus (and CalculiX) read them; exact when
    Python's shortest repr fits, else 14 or 15 significant digits."""
    text = repr(float(x))
    digits = 14
    while len(text) > 20:
        text, digits = f"{x:.{digits}e}", digits - 1
    return text


def _lines(values, per_line: int = _PER_LINE) -> str:
    values = [str(v) for v in values]
    return ",\n".join(", ".join(values[i:i + per_line]) for i in range(0, len(values), per_line)) + "\n"


def _write_inp(arrays, path: Path, title: str) -> None:
    etype, nodes, elements, _, node_sets, faces = abaqus_arrays(arrays)
    out = ["*HEADING", f"{title}: tagged mesh written by vfurrow_fenicsx (um)",
           "** regions: ELSET " + ", ".join(CELL_REGIONS) + "; surfaces: NSET "
           + ", ".join(FACET_REGIONS) + " and element-based SURFACE <name>_faces",
           "*NODE"]
    out += [", ".join([str(i + 1), *map(_real, x)]) for i, x in enumerate(nodes)]
    out.append(f"*ELEMENT, TYPE={etype}")
    for e, row in enumerate(elements + 1):
        entries = [e + 1, *row.tolist()]
        # at most 16 entries per data line; a trailing comma continues the element
        out.append(",\n".join(", ".join(map(str, entries[i:i + 16])) for i in range(0, len(entries), 16)))
    text = "\n".join(out) + "\n"
    for name, tag in CELL_REGIONS.items():
        ids = np.flatnonzero(arrays.cell_tags == tag) + 1
        if len(ids):
            text += f"*ELSET, ELSET={name}\n" + _lines(ids)
    for name, ids in node_sets.items():
        text += f"*NSET, NSET={name}\n" + _lines(ids + 1)
    for name, pairs in faces.items():
        text += f"*SURFACE, TYPE=ELEMENT, NAME={name}_faces\n"
        text += "".join(f"{e + 1}, S{k + 1}\n" for e, k in pairs)
    path.write_text(text)


@contextlib.contextmanager
def _abaqus_plane_names():
    """meshio 5.3 reads no plane-strain element (CPE4, CPE8): add them for the call."""
    from meshio.abaqus import _abaqus

    table = _abaqus.abaqus_to_meshio_type
    added = [k for k in _ABAQUS_TO_MESHIO if k not in table]
    table.update({k: _ABAQUS_TO_MESHIO[k] for k in added})
    try:
        yield
    finally:
        for k in added:
            table.pop(k, None)


def read(path):
    """``meshio.read`` of a file written here (for the 2D .inp it knows CPE4 / CPE8)."""
    import meshio

    if Path(path).suffix == ".inp":
        with _abaqus_plane_names():
            return meshio.read(path)
    return meshio.read(path)


# ------------------------------------------------------------------------- writing
def write_mesh(scene, folder, formats, comm=None) -> list[Path]:
    """Write the scene's tagged mesh as ``folder/mesh.<format>`` for each of ``formats``
    (``FORMATS``: xdmf through dolfinx, the others through :func:`export_mesh`); the paths."""
    paths = [write_mesh_xdmf(scene, folder, comm)] if "xdmf" in formats else []
    others = [f for f in formats if f != "xdmf"]
    return paths + (export_mesh(scene, folder, others, comm) if others else [])


def write_mesh_xdmf(scene, folder, comm=None) -> Path:
    """``folder/mesh.xdmf``: the mesh as dolfinx reads it, with the cell tags ``regions`` and
    the facet tags ``surfaces`` (collective)."""
    from .. import solver  # noqa: F401 - first: dolfinx_solver ahead of dolfinx, its version checked (the gate)

    # isort: split

    from dolfinx import io
    from mpi4py import MPI

    from .body import load_body

    comm = comm or MPI.COMM_WORLD
    body = load_body(scene.geometry, scene.mesh, comm, scene.varying_fields)
    folder = Path(folder)
    if comm.rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
    comm.barrier()
    path = folder / "mesh.xdmf"
    body.mesh.topology.create_connectivity(body.mesh.topology.dim - 1, body.mesh.topology.dim)
    with io.XDMFFile(comm, str(path), "w") as f:
        f.write_mesh(body.mesh)
        body.cell_tags.name = "regions"
        body.facet_tags.name = "surfaces"
        f.write_meshtags(body.cell_tags, body.mesh.geometry)
        f.write_meshtags(body.facet_tags, body.mesh.geometry)
    return path


def export_mesh(scene, folder, formats, comm=None) -> list[Path]:
    """Write the scene's tagged mesh as ``folder/mesh.<format>`` for each format.

    ``formats`` from ``EXPORTED`` (vtu, msh, inp). The mesh is built and the files are
    written on rank 0; the other ranks only wait. Every rank returns the paths written, or
    raises (a ``MeshGenerationError`` when the mesh cannot be built).
    """
    if comm is None:
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    unknown = [f for f in formats if f not in EXPORTED]
    if unknown:
        raise ValueError(f"cannot export {unknown[0]!r} (choose from {', '.join(EXPORTED)})")
    folder = Path(folder)
    paths, error = [], None
    if comm.rank == 0:
        from .meshing import build_arrays

        try:
            arrays = build_arrays(scene.geometry, scene.mesh, scene.varying_fields)
            folder.mkdir(parents=True, exist_ok=True)
            for fmt in formats:
                path = folder / f"mesh.{fmt}"
                if fmt == "vtu":
                    _write_vtu(arrays, path)
                elif fmt == "msh":
                    _write_msh(arrays, path)
                else:
                    _write_inp(arrays, path, getattr(scene, "name", "scene"))
                paths.append(path)
        except Exception as exc:  # noqa: BLE001 - raised on every rank below
            error = exc
    said = None if error is None else (isinstance(error, MeshGenerationError), str(error))
    paths, said = comm.bcast((paths, said), root=0)
    if error is not None:
        raise error
    if said is not None:  # the other ranks: the same kind of error, the same words
        raise (MeshGenerationError if said[0] else RuntimeError)(said[1])
    return paths
