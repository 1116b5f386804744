"""The tagged shell and ring: regions, surfaces, Jacobians, the frame fields, the cache."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.model import geometry as geo_mod
from vfurrow_fenicsx.model import meshing
from vfurrow_fenicsx.model.body import load_body
from vfurrow_fenicsx.model.geometry import ANTERIOR, APICAL, BASAL, ECTODERM, MESODERM, POSTERIOR, SYMMETRY_X, SYMMETRY_Z, Outline


def _integral(mesh, expr, measure):
    return mesh.comm.allreduce(fem.assemble_scalar(fem.form(expr * measure)))


@pytest.mark.mpi
@pytest.mark.parametrize("base, sym, degree", [(COARSE_3D, "full", 1), (COARSE_3D, "quarter", 2),
                                                (COARSE_3D, "half", 1), (COARSE_2D, "half", 2)])
@pytest.mark.slow
def test_tags_jacobians_and_fields(base, sym, degree):
    sc = scene(base, f"geometry.symmetry={sym}", f"mesh.degree={degree}")
    g = sc.geometry
    body = load_body(g, sc.mesh, MPI.COMM_WORLD)
    mesh = body.mesh
    d = g.dimension
    tags = set(np.concatenate(MPI.COMM_WORLD.allgather(body.cell_tags.values)))
    assert tags == ({MESODERM, ECTODERM, ANTERIOR, POSTERIOR} if d == 3 else {MESODERM, ECTODERM}) - \
        ({POSTERIOR} if sym == "quarter" else set())
    ftags = set(np.concatenate(MPI.COMM_WORLD.allgather(body.facet_tags.values)))
    expected = {APICAL, BASAL} | ({SYMMETRY_X} if sym != "full" else set()) | ({SYMMETRY_Z} if sym == "quarter" else set())
    assert ftags == expected
    # positive Jacobians at every quadrature point
    detJ = fem.Expression(ufl.JacobianDeterminant(mesh), fem.functionspace(mesh, ("DG", 2)).element.interpolation_points)
    n = mesh.topology.index_map(mesh.topology.dim).size_local
    assert detJ.eval(mesh, np.arange(n, dtype=np.int32)).min() > 0
    # shell volume of the 2D ring: the annulus
    fraction = {"full": 1, "half": 0.5, "quarter": 0.25}[sym]
    vol = _integral(mesh, 1.0, ufl.dx(domain=mesh, metadata={"quadrature_degree": 4}))
    if d == 2:
        R, t = g.diameter / 2, g.thickness
        assert vol == pytest.approx(fraction * np.pi * (R**2 - (R - t) ** 2), rel=2e-2 if degree == 1 else 1e-3)
    # xi runs from -1 (apical) to +1 (basal); the normal is a unit vector pointing outward
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=body.facet_tags, metadata={"quadrature_degree": 4})
    area_a = _integral(mesh, 1.0, ds(APICAL))
    assert _integral(mesh, body.xi, ds(APICAL)) / area_a == pytest.approx(-1, abs=1e-6)
    assert _integral(mesh, body.xi, ds(BASAL)) / _integral(mesh, 1.0, ds(BASAL)) == pytest.approx(1, abs=1e-6)
    N = ufl.FacetNormal(mesh)
    assert _integral(mesh, ufl.dot(body.normal, N), ds(APICAL)) / area_a == pytest.approx(1, abs=5e-2 if degree == 1 else 1e-2)
    # the mesoderm covers its angular strip: area fraction of the trunk's apical surface
    if d == 2:
        meso = _integral(mesh, body.chi_meso, ds(APICAL))
        assert meso / area_a == pytest.approx(g.mesoderm_half_angle / (180 * fraction * 2) * (2 * fraction), rel=0.15)


def test_mesh_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("VFURROW_MESH_CACHE", str(tmp_path))
    sc = scene(COARSE_3D)
    p1 = meshing.cached_msh(sc.geometry, sc.mesh, MPI.COMM_SELF)
    stamp = p1.stat().st_mtime_ns
    p2 = meshing.cached_msh(sc.geometry, sc.mesh, MPI.COMM_SELF)
    assert p1 == p2 and p2.stat().st_mtime_ns == stamp
    # parameters that do not change the mesh reuse it; those that do, do not
    key = meshing.mesh_key(sc.geometry, sc.mesh)
    assert meshing.mesh_key(scene(COARSE_3D, "geometry.border_width=5").geometry, sc.mesh) == key
    assert meshing.mesh_key(scene(COARSE_3D, "geometry.thickness=30").geometry, sc.mesh) != key


def test_outline_projection():
    out = Outline(90.0, 250.0, 4.0)
    phi = np.linspace(0.01, np.pi - 0.01, 50)
    p = out.point(phi)
    assert np.allclose((p[:, 0] / 90) ** 2 + np.abs(p[:, 1] / 250) ** 4, 1, atol=1e-12)
    n = out.normal(p)
    inner = p - 20.0 * n
    phi2, depth, foot = out.project(inner[:, 0], inner[:, 1])
    assert np.allclose(depth, 20.0, atol=1e-8) and np.allclose(foot, p, atol=1e-8)
    # the poles project onto themselves
    _, depth, foot = out.project(np.array([0.0, 0.0]), np.array([-240.0, 240.0]))
    assert np.allclose(depth, 10.0) and np.allclose(foot, [[0, -250], [0, 250]])


def test_pins_match_mesh_vertices_for_each_symmetry():
    for base in (COARSE_3D, COARSE_2D):
        for sym in ("full", "half") + (("quarter",) if base is COARSE_3D else ()):
            sc = scene(base, f"geometry.symmetry={sym}")
            arrays = meshing.build_arrays(sc.geometry, sc.mesh)
            pins = geo_mod.rigid_pins(sc.geometry)
            held = sum(len(c) for _, c in pins) + {"full": 0, "half": 2 if base is COARSE_2D else 3, "quarter": 5}[sym]
            assert held == (6 if base is COARSE_3D else 3)  # exactly the rigid-body modes
            for point, _ in pins:
                assert np.min(np.linalg.norm(arrays.nodes - np.array(point), axis=1)) < 1e-9


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
def test_circumferential_and_axial_sizes_refine_their_own_direction(base):
    def lines(*overrides):
        sc = scene(base, *overrides)
        arrays = (meshing.build_shell_3d if sc.geometry.dimension == 3 else meshing.build_ring_2d)(sc.geometry, sc.mesh)
        s = arrays.structure
        axial = s[:, 1][s[:, 1] != meshing.NOT_TRUNK] if sc.geometry.dimension == 3 else np.zeros(1)
        return int(s[:, 0].max()), int(axial.max()), meshing.mesh_key(sc.geometry, sc.mesh)

    size = scene(base).mesh.size
    circ, axial, key = lines()
    assert lines(f"mesh.size_circumferential={size}", f"mesh.size_axial={size}")[2] == key  # = mesh.size: the same mesh
    c2, a2, _ = lines(f"mesh.size_circumferential={size / 2}")
    assert c2 > 1.5 * circ and a2 == axial  # (counts are rounded to multiples of 8 round the body)
    if base is COARSE_3D:
        c3, a3, _ = lines(f"mesh.size_axial={size / 2}")
        assert c3 == circ and a3 > 1.5 * axial
