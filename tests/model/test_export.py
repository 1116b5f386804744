"""``mesh --format vtu,msh,inp``: the tagged mesh written for other tools, read back with meshio."""

from __future__ import annotations

import re

import numpy as np
import pytest

from conftest import scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.model import export
from vfurrow_fenicsx.model.geometry import CELL_REGIONS, FACET_REGIONS
from vfurrow_fenicsx.model.meshing import build_arrays

CASES = {
    "3d_half_q1": ["geometry.dimension=3", "mesh.size=30"],
    "3d_half_q2": ["geometry.dimension=3", "mesh.size=30", "mesh.degree=2"],
    "3d_quarter_q2": ["geometry.dimension=3", "mesh.size=30", "mesh.degree=2", "geometry.symmetry=quarter"],
    "2d_ring_q1": ["geometry.dimension=2", "mesh.size=15"],
    "2d_ring_q2": ["geometry.dimension=2", "mesh.size=15", "mesh.degree=2"],
}

# VTK 9.7.1's parametric coordinates (vtkTriQuadraticHexahedron::GetParametricCoords): VTK's
# definition of the node order, independent of the Gmsh -> VTK table under test. The first
# 20 rows are vtkQuadraticHexahedron's (= Abaqus C3D20); the first 9 rows of the z = 0 face
# in the order 0 1 2 3 8 9 10 11 24 are vtkBiQuadraticQuad's (first 8: quad8 = CPE8).
VTK_HEX27 = np.array([
    [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1],
    [.5, 0, 0], [1, .5, 0], [.5, 1, 0], [0, .5, 0], [.5, 0, 1], [1, .5, 1], [.5, 1, 1], [0, .5, 1],
    [0, 0, .5], [1, 0, .5], [1, 1, .5], [0, 1, .5],
    [0, .5, .5], [1, .5, .5], [.5, 0, .5], [.5, 1, .5], [.5, .5, 0], [.5, .5, 1], [.5, .5, .5]])
VTK_QUAD9 = VTK_HEX27[[0, 1, 2, 3, 8, 9, 10, 11, 24], :2]
VTK_LINE3 = np.array([[0.0], [1.0], [0.5]])
REFERENCE = {"hexahedron27": VTK_HEX27, "hexahedron20": VTK_HEX27[:20], "quad9": VTK_QUAD9,
             "quad8": VTK_QUAD9[:8], "line3": VTK_LINE3}
# Abaqus faces S1..S6 (C3D8 / C3D20) and S1..S4 (CPE4 / CPE8), corners 0-based (Abaqus manual)
ABAQUS_FACES = {3: [(0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)],
                2: [(0, 1), (1, 2), (2, 3), (3, 0)]}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request, tmp_path_factory):
    """(arrays, {format: path}) of one coarse scene, every format written once."""
    sc = scene(CASES[request.param])
    folder = tmp_path_factory.mktemp(request.param)
    paths = export.export_mesh(sc, folder, list(export.EXPORTED))
    assert [p.name for p in paths] == ["mesh.vtu", "mesh.msh", "mesh.inp"]
    return build_arrays(sc.geometry, sc.mesh), {p.suffix[1:]: p for p in paths}


# ------------------------------------------------------------------------- helpers
def _volume(points: np.ndarray, cells: np.ndarray, gdim: int) -> float:
    """Total volume from the corners (VTK = Gmsh corner order): 6 tetrahedra about the
    diagonal 0-6 per hex, or the shoelace area per quad."""
    if gdim == 2:
        x, y = points[cells[:, :4], 0], points[cells[:, :4], 1]
        return float(0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y))
    v = points[cells[:, :8]]
    total = 0.0
    for a, b in ((1, 2), (2, 3), (3, 7), (7, 4), (4, 5), (5, 1)):
        total += np.sum(np.einsum("ij,ij->i", v[:, a] - v[:, 0], np.cross(v[:, b] - v[:, 0], v[:, 6] - v[:, 0]))) / 6
    return float(total)


def _lagrange_jacobians(points: np.ndarray, cells: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """det dx/dxi of the tensor Q2 Lagrange map at every node of every cell (hex27, quad9)."""
    dim = ref.shape[1]
    knots = np.array([0.0, 0.5, 1.0])

    def basis(t):  # the three 1D quadratics at t, and their derivatives
        value = np.array([2 * (t - .5) * (t - 1), -4 * t * (t - 1), 2 * t * (t - .5)])
        deriv = np.array([4 * t - 3, -8 * t + 4, 4 * t - 1])
        return value, deriv

    idx = np.rint(ref * 2).astype(int)  # node -> knot index per direction
    x = points[cells][..., :dim]        # (nc, nn, dim)
    dets = []
    for p in ref:
        vals = [basis(p[d]) for d in range(dim)]
        grad = np.ones((len(ref), dim))
        for d in range(dim):
            for e in range(dim):
                grad[:, d] *= (vals[e][1] if e == d else vals[e][0])[idx[:, e]]
        J = np.einsum("cnk,nd->ckd", x, grad)
        dets.append(np.linalg.det(J))
    assert np.allclose(knots[idx], ref)
    return np.array(dets).T


def _edge_jacobians(points: np.ndarray, cells: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """det dx/dxi at the corners of quadratic cells from the edge nodes alone.

    At a corner the tangent along an edge is -3 x_corner + 4 x_mid - x_far (times the
    direction's sign); the edges and their mid nodes follow from VTK's parametric
    coordinates, so this holds for serendipity (hex20, quad8) and Lagrange cells alike."""
    dim = ref.shape[1]
    corners = [i for i, p in enumerate(ref) if np.all((p == 0) | (p == 1))]
    where = {tuple(p): i for i, p in enumerate(ref)}
    x = points[cells][..., :dim]
    dets = []
    for c in corners:
        tangents = []
        for d in range(dim):
            far = ref[c].copy()
            far[d] = 1 - far[d]
            mid = 0.5 * (ref[c] + far)
            sign = 1.0 if ref[c][d] == 0 else -1.0
            t = -3 * x[:, c] + 4 * x[:, where[tuple(mid)]] - x[:, where[tuple(far)]]
            tangents.append(sign * t)
        dets.append(np.linalg.det(np.stack(tangents, axis=-1)))
    return np.array(dets).T


def _mid_edge_offsets(points: np.ndarray, cells: np.ndarray, ref: np.ndarray) -> float:
    """Largest distance of a mid-edge node from its edge's chord midpoint, per chord length."""
    corners = {tuple(p): i for i, p in enumerate(ref) if np.all((p == 0) | (p == 1))}
    worst = 0.0
    for i, p in enumerate(ref):
        half = np.flatnonzero(p == 0.5)
        if len(half) != 1:
            continue
        a, b = p.copy(), p.copy()
        a[half], b[half] = 0, 1
        xa, xb, xm = points[cells[:, corners[tuple(a)]]], points[cells[:, corners[tuple(b)]]], points[cells[:, i]]
        worst = max(worst, float(np.max(np.linalg.norm(xm - 0.5 * (xa + xb), axis=1) / np.linalg.norm(xb - xa, axis=1))))
    return worst


def _counts(tags: np.ndarray) -> dict[int, int]:
    values, counts = np.unique(tags, return_counts=True)
    return {int(v): int(c) for v, c in zip(values, counts, strict=True)}


def _types(arrays) -> tuple[str, str]:
    return export.MESHIO_TYPE[(arrays.gdim, arrays.degree)], export.MESHIO_TYPE[(arrays.gdim - 1, arrays.degree)]


def _check_quadratic_cells(points, cell_type, cells):
    ref = REFERENCE[cell_type]
    assert np.all(_edge_jacobians(points, cells, ref) > 0)
    if cell_type in ("hexahedron27", "quad9"):
        assert np.all(_lagrange_jacobians(points, cells, ref) > 0)
    assert _mid_edge_offsets(points, cells, ref) < 0.1


# ------------------------------------------------------------------- node order
def test_gmsh_to_vtk_table_is_meshios():
    common = pytest.importorskip("meshio.gmsh.common")
    for cell_type, n in (("hexahedron27", 27), ("quad9", 9), ("line3", 3), ("hexahedron", 8), ("quad", 4)):
        ours = export.to_vtk_order(cell_type, np.arange(n)[None])
        assert np.array_equal(ours, common._gmsh_to_meshio_order(cell_type, np.arange(n)[None]))


def test_gmsh_local_coordinates_in_vtk_order_are_vtks():
    """Gmsh's own reference nodes (getElementProperties), reordered, are VTK's."""
    import gmsh

    if not gmsh.isInitialized():
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    for gmsh_type, cell_type in ((12, "hexahedron27"), (10, "quad9"), (8, "line3")):
        _, dim, _, nn, local, _ = gmsh.model.mesh.getElementProperties(gmsh_type)
        local = (np.asarray(local).reshape(nn, dim) + 1) / 2  # [-1, 1] -> VTK's [0, 1]
        order = export.to_vtk_order(cell_type, np.arange(nn)[None])[0]
        assert np.allclose(local[order], REFERENCE[cell_type])


def test_the_jacobian_check_catches_gmsh_order_taken_as_vtk():
    """Negative control: the Q2 cells in Gmsh order, read as VTK's, fail the checks."""
    sc = scene(CASES["3d_half_q2"])
    arrays = build_arrays(sc.geometry, sc.mesh)
    dets = _lagrange_jacobians(arrays.nodes, arrays.cells, VTK_HEX27)
    assert np.any(dets <= 0) and _mid_edge_offsets(arrays.nodes, arrays.cells, VTK_HEX27) > 0.1


# ---------------------------------------------------------------- formats, read back
def test_vtu(case):
    arrays, paths = case
    mesh = export.read(paths["vtu"])
    ctype, ftype = _types(arrays)
    assert len(mesh.points) == len(arrays.nodes)
    assert np.array_equal(mesh.points[:, 2], arrays.nodes[:, 2])
    assert [(b.type, len(b.data)) for b in mesh.cells] == [(ctype, len(arrays.cells)), (ftype, len(arrays.facets))]
    region, surface = mesh.cell_data["region"], mesh.cell_data["surface"]
    assert _counts(region[0]) == _counts(arrays.cell_tags) and not np.any(region[1])
    assert _counts(surface[1]) == _counts(arrays.facet_tags) and not np.any(surface[0])
    _check_common(arrays, mesh.points, mesh.cells)


def test_msh(case):
    arrays, paths = case
    mesh = export.read(paths["msh"])
    ctype, ftype = _types(arrays)
    assert len(mesh.points) == len(arrays.nodes)
    assert [(b.type, len(b.data)) for b in mesh.cells] == [(ctype, len(arrays.cells)), (ftype, len(arrays.facets))]
    for key in ("gmsh:physical", "gmsh:geometrical"):
        assert _counts(mesh.cell_data[key][0]) == _counts(arrays.cell_tags)
        assert _counts(mesh.cell_data[key][1]) == _counts(arrays.facet_tags)
    names = {k: (int(v[0]), int(v[1])) for k, v in mesh.field_data.items()}
    assert names == {**{k: (v, arrays.gdim) for k, v in CELL_REGIONS.items() if v in arrays.cell_tags},
                     **{k: (v, arrays.gdim - 1) for k, v in FACET_REGIONS.items() if v in arrays.facet_tags}}
    _check_common(arrays, mesh.points, mesh.cells)


def test_msh_opens_in_gmsh_with_physical_groups(case):
    """Gmsh itself reads the file: named physical groups, and the cells in Gmsh's order
    are the builder's (meshio's permutation undone exactly)."""
    import gmsh

    arrays, paths = case
    if not gmsh.isInitialized():
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("export-check")
    try:
        gmsh.merge(str(paths["msh"]))
        groups = {gmsh.model.getPhysicalName(d, t): (t, d) for d, t in gmsh.model.getPhysicalGroups()}
        assert groups == {**{k: (v, arrays.gdim) for k, v in CELL_REGIONS.items() if v in arrays.cell_tags},
                          **{k: (v, arrays.gdim - 1) for k, v in FACET_REGIONS.items() if v in arrays.facet_tags}}
        for dim, tags, items in ((arrays.gdim, arrays.cell_tags, arrays.cells),
                                 (arrays.gdim - 1, arrays.facet_tags, arrays.facets)):
            for tag in np.unique(tags):
                nodes = np.concatenate([gmsh.model.mesh.getElements(dim, int(e))[2][0]
                                        for e in gmsh.model.getEntitiesForPhysicalGroup(dim, int(tag))])
                assert np.array_equal(nodes.reshape(-1, items.shape[1]) - 1, items[tags == tag])
    finally:
        gmsh.model.remove()


def test_inp(case):
    arrays, paths = case
    mesh = export.read(paths["inp"])
    etype, keep = export.ABAQUS_TYPE[(arrays.gdim, arrays.degree)]
    kept_type = {"C3D8": "hexahedron", "C3D20": "hexahedron20", "CPE4": "quad", "CPE8": "quad8"}[etype]
    all_nodes = export.to_vtk_order(_types(arrays)[0], arrays.cells)
    vtk_cells = all_nodes[:, :keep]
    used = np.unique(vtk_cells)
    # Q2: the face and centre nodes (VTK's last 7 of 27, the last 1 of 9) are left out
    dropped = np.unique(all_nodes[:, keep:])
    assert len(dropped) == (0 if arrays.degree == 1 else len(arrays.nodes) - len(used))
    assert len(np.intersect1d(dropped, used)) == 0
    assert len(mesh.points) == len(used) and mesh.points.shape[1] == arrays.gdim
    assert [(b.type, len(b.data)) for b in mesh.cells] == [(kept_type, len(arrays.cells))]
    cells = mesh.cells[0].data
    # the element's nodes are the builder's first `keep` nodes in VTK order (coordinates in
    # at most 20 characters, as Abaqus reads them: exact or 14 significant digits)
    assert np.allclose(mesh.points[cells], arrays.nodes[vtk_cells][..., :arrays.gdim], rtol=1e-13, atol=1e-12)
    # regions: element sets named after them
    sets = {k: np.concatenate(v) for k, v in mesh.cell_sets.items()}
    assert {k: len(v) for k, v in sets.items()} == {k: int(np.sum(arrays.cell_tags == v))
                                                   for k, v in CELL_REGIONS.items() if v in arrays.cell_tags}
    for name, ids in sets.items():
        assert np.all(arrays.cell_tags[ids] == CELL_REGIONS[name])
    # surfaces: node sets (every node of the tagged facets that an element uses)
    vtk_facets = export.to_vtk_order(_types(arrays)[1], arrays.facets)
    new = {old: i for i, old in enumerate(used)}
    expected_sets = {}
    for name, tag in FACET_REGIONS.items():
        if tag in arrays.facet_tags:
            expected_sets[name] = sorted(new[n] for n in np.unique(vtk_facets[arrays.facet_tags == tag]) if n in new)
    assert {k: sorted(v.tolist()) for k, v in mesh.point_sets.items()} == expected_sets
    # and element-based surfaces: element, face -> the tagged facets' corners
    text = paths["inp"].read_text()
    corners = 2 ** (arrays.gdim - 1)
    for name, tag in FACET_REGIONS.items():
        block = re.search(rf"^\*SURFACE, TYPE=ELEMENT, NAME={name}_faces\n((?:\d+, S\d\n)+)", text, re.M)
        if tag not in arrays.facet_tags:
            assert block is None
            continue
        pairs = [tuple(map(int, re.findall(r"\d+", line))) for line in block.group(1).splitlines()]
        got = sorted(tuple(sorted(cells[e - 1, list(ABAQUS_FACES[arrays.gdim][k - 1])])) for e, k in pairs)
        want = sorted(tuple(sorted(new[n] for n in f[:corners])) for f in vtk_facets[arrays.facet_tags == tag])
        assert got == want
    _check_common(arrays, mesh.points, mesh.cells[:1])


def _check_common(arrays, points, blocks):
    """Volume of the cells read back = the builder's; Q2 cells (and facets) not scrambled."""
    reference = _volume(arrays.nodes, arrays.cells, arrays.gdim)
    assert reference > 0
    assert _volume(points, blocks[0].data, arrays.gdim) == pytest.approx(reference, rel=1e-10)
    if arrays.degree == 2:
        _check_quadratic_cells(points, blocks[0].type, blocks[0].data)
        if len(blocks) > 1:
            assert _mid_edge_offsets(points, blocks[1].data, REFERENCE[blocks[1].type]) < 0.1


def test_abaqus_data_lines_keep_abaqus_limits(case):
    """At most 16 entries per data line, a number in at most 20 characters."""
    _, paths = case
    for line in paths["inp"].read_text().splitlines():
        if not line.startswith("*") and re.match(r"^\d+,", line):
            entries = line.rstrip(",").split(",")
            assert len(entries) <= 16 and max(len(e.strip()) for e in entries) <= 20


# ------------------------------------------------------------------------ CLI
def test_cli_writes_every_format(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["mesh", "configs/alpha4.yaml", "--set", "mesh.size=30", "--format", "vtu,msh,inp",
                 "--output", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"mesh written to {out / name}" for name in ("mesh.vtu", "mesh.msh", "mesh.inp")]
    assert sorted(p.name for p in out.iterdir()) == ["mesh.inp", "mesh.msh", "mesh.vtu"]
    assert export.read(out / "mesh.vtu").cells[0].type == "hexahedron"


def test_cli_format_xdmf_is_the_default(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("VFURROW_MESH_CACHE", str(tmp_path / "cache"))
    assert main(["mesh", "configs/smoke.yaml", "--set", "mesh.size=30", "--format", "xdmf,inp",
                 "--output", str(tmp_path / "m")]) == 0
    assert capsys.readouterr().out.splitlines() == [f"mesh written to {tmp_path / 'm' / name}"
                                                    for name in ("mesh.xdmf", "mesh.inp")]
    assert main(["mesh", "configs/smoke.yaml", "--set", "mesh.size=30", "--output", str(tmp_path / "d")]) == 0
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["mesh.h5", "mesh.xdmf"]


@pytest.mark.parametrize("value, bad", [("vtu,foo", "foo"), ("stl", "stl")])
def test_cli_unknown_format_exits_2(tmp_path, capsys, value, bad):
    with pytest.raises(SystemExit) as exit_:
        main(["mesh", "configs/smoke.yaml", "--set", "mesh.size=30", "--format", value, "--output", str(tmp_path / "m")])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == f"error: --format: unknown format '{bad}' (choose from vtu, msh, inp, xdmf)\n"
    assert not (tmp_path / "m").exists()


def test_format_list_parsing():
    assert export.parse_formats("vtu, MSH,vtu") == ["vtu", "msh"]
    with pytest.raises(ValueError, match="no format given"):
        export.parse_formats(" , ")
    with pytest.raises(ValueError, match="cannot export 'xdmf'"):
        export.export_mesh(scene(CASES["2d_ring_q1"]), "unused", ["xdmf"])


@pytest.mark.mpi
def test_export_under_mpi_writes_once_and_every_rank_gets_the_paths(tmp_path):
    from mpi4py import MPI

    world = MPI.COMM_WORLD
    folder = world.bcast(str(tmp_path), root=0)
    paths = export.export_mesh(scene(CASES["2d_ring_q2"]), folder, ["vtu", "inp"], comm=world)
    assert [str(p) for p in paths] == [f"{folder}/mesh.vtu", f"{folder}/mesh.inp"]
    assert world.allgather([str(p) for p in paths]) == [[str(p) for p in paths]] * world.size
    world.barrier()
    assert all(p.exists() for p in paths)


def test_cli_mesh_error_exits_2(tmp_path, capsys, monkeypatch):
    from vfurrow_fenicsx.model import meshing
    from vfurrow_fenicsx.model.geometry import MeshGenerationError

    def fail(*_):
        raise MeshGenerationError("2 cells with non-positive Jacobian")

    monkeypatch.setattr(meshing, "build_arrays", fail)
    assert main(["mesh", "configs/smoke.yaml", "--format", "vtu", "--output", str(tmp_path / "m")]) == 2
    assert capsys.readouterr().err == "error: 2 cells with non-positive Jacobian\n"
