"""The graded mesh: node lines round the body fine where the active strain varies and the furrow
forms, growing to mesh.size_dorsal beyond; the same answer as the uniform mesh of its fine size."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_3D, scene
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model import meshing
from vfurrow_fenicsx.model.activation import variation_extent
from vfurrow_fenicsx.model.geometry import outline_for
from vfurrow_fenicsx.runs.runner import run

GRADED_3D = [*COARSE_3D, "mesh.size_circumferential=8", "mesh.size_dorsal=24"]


def _theta(sc):
    return meshing.circumferential_nodes(sc.geometry, sc.mesh, sc.activation)


@pytest.mark.parametrize("dimension", [2, 3])
def test_graded_node_lines_are_fine_over_the_furrow_and_grow_to_the_dorsal_size(dimension):
    sc = scene([f"geometry.dimension={dimension}", "mesh.size_circumferential=2", "mesh.size_dorsal=10",
                "mesh.growth=1.2", "mesh.fine_margin=30"])
    theta = _theta(sc)
    R = sc.geometry.diameter / 2
    h = np.radians(sc.geometry.mesoderm_half_angle)
    assert theta[0] == 0 and theta[-1] == 2 * np.pi
    assert np.isclose(theta, np.pi, atol=1e-14).any()  # the dorsal midline, a mirror plane
    assert np.isclose(theta, h, atol=1e-14).any() and np.isclose(theta, 2 * np.pi - h, atol=1e-14).any()
    assert np.allclose(theta, (2 * np.pi - theta)[::-1], atol=1e-13)  # mirror-symmetric about x = 0
    size = np.diff(theta) * R
    mid = 0.5 * (theta[1:] + theta[:-1])
    s = np.minimum(mid, 2 * np.pi - mid) * R  # arclength from the ventral midline
    extent = R * h + 30.0
    assert np.all(np.abs(size[s < extent] - 2.0) < 0.15)  # the fine size, rounded to fit the borders
    assert size.max() <= 10.0 * 1.05 and size.max() > 8.0  # grows to the dorsal size
    half = size[: len(size) // 2]
    assert np.all(half[1:] / half[:-1] <= 1.2 * 1.05)  # no faster than mesh.growth
    uniform = _theta(scene(["preset=paper", f"geometry.dimension={dimension}", "mesh.size_circumferential=2"]))
    assert len(theta) < 0.6 * len(uniform)


def test_the_fine_zone_follows_the_activation_profiles():
    base = ["geometry.dimension=2", "mesh.size_circumferential=2", "mesh.size_dorsal=10", "mesh.fine_margin=0"]
    sc = scene(base)
    R = sc.geometry.diameter / 2
    assert meshing.fine_extent(sc.geometry, sc.mesh, sc.activation) == pytest.approx(
        R * np.radians(sc.geometry.mesoderm_half_angle))
    wide = scene(base, "activation.shortening.profile=sigmoid", "activation.shortening.half_width=100",
                 "activation.shortening.steepness=0.2")
    assert variation_extent(wide.activation.shortening) == pytest.approx(125.0)
    assert meshing.fine_extent(wide.geometry, wide.mesh, wide.activation) == pytest.approx(125.0)
    bordered = scene(base, "geometry.border_width=10")
    assert meshing.fine_extent(bordered.geometry, bordered.mesh, bordered.activation) == pytest.approx(
        R * np.radians(sc.geometry.mesoderm_half_angle) + 5.0)
    assert variation_extent(scene(base, "activation.constriction.profile=table",
                                  "activation.constriction.table=[[0, 1], [12, 0]]").activation.constriction) == 12.0


def test_a_graded_shell_is_valid_and_smaller_and_its_cache_key_is_its_own():
    graded = scene(GRADED_3D, "geometry.symmetry=full")
    uniform = scene(COARSE_3D, "mesh.size_circumferential=8", "geometry.symmetry=full")
    a = meshing.build_arrays(graded.geometry, graded.mesh, graded.activation)  # checks every Jacobian
    b = meshing.build_arrays(uniform.geometry, uniform.mesh, uniform.activation)
    assert len(a.cells) < 0.75 * len(b.cells)
    n_half = (len(_theta(graded)) - 1) // 2
    trunk = a.structure[:, 1] != meshing.NOT_TRUNK
    assert a.structure[trunk, 0].max() == n_half and a.structure[trunk, 0].min() == -n_half + 1
    # an ungraded mesh keeps the key it had before grading existed, whatever the grading keys say
    key = meshing.mesh_key(uniform.geometry, uniform.mesh)
    assert meshing.mesh_key(uniform.geometry, scene(COARSE_3D, "mesh.size_circumferential=8", "geometry.symmetry=full",
                                                    "mesh.growth=2", "mesh.fine_margin=5").mesh) == key
    g_key = meshing.mesh_key(graded.geometry, graded.mesh, graded.activation)
    assert g_key != key
    assert meshing.mesh_key(graded.geometry, scene(GRADED_3D, "mesh.fine_margin=10").mesh) != g_key
    shifted = scene(GRADED_3D, "activation.shortening.profile=gaussian", "activation.shortening.width=40")
    assert meshing.mesh_key(shifted.geometry, shifted.mesh, shifted.activation) != g_key


def test_a_dorsal_size_finer_than_the_fine_one_is_refused():
    with pytest.raises(ConfigError, match="mesh.size_dorsal: the far size must be at least the fine one"):
        load_scene(None, ["mesh.size_circumferential=8", "mesh.size_dorsal=4"])


def _relative_errors(row, ref):
    return max(abs(row[k] / ref[k] - 1) for k in ("h", "g", "h_over_g"))


def test_a_graded_ring_is_as_accurate_as_the_uniform_ring_of_its_fine_size(tmp_path):
    """The reference cross-section to tau 1.9: the graded ring (3 um over the furrow, 12 um
    dorsally) is no further from the fine ring's answer (0.75 um) than the uniform 3 um ring is."""
    base = ["load.steps=5", "vitelline.method=penalty"]

    def final(name, *overrides):
        sc = load_scene("configs/cross_section_2d.yaml", [*base, *overrides])
        return run(sc, tmp_path / name, MPI.COMM_WORLD).rows[-1]

    ref = final("ref", "mesh.size=0.75")
    uniform = final("uniform", "mesh.size=3")
    graded = final("graded", "mesh.size=3", "mesh.size_dorsal=12")
    assert graded["tau"] == pytest.approx(1.9) and uniform["tau"] == pytest.approx(1.9)
    assert _relative_errors(graded, ref) <= _relative_errors(uniform, ref) + 1e-3


def test_a_graded_shell_runs_with_a_spreading_furrow(tmp_path):
    sc = scene(GRADED_3D, "activation.constriction.axial_from=0.3", "activation.constriction.axial_to=0.6",
               "activation.constriction.onset_position=0.4", "activation.constriction.onset_speed=1",
               "mesh.size_axial_edge=15")
    assert meshing.axial_fine_zones(sc.geometry, sc.mesh, sc.activation)  # graded along the body too
    result = run(sc, tmp_path / "spread", MPI.COMM_WORLD)
    final = result.rows[-1]
    assert final["tau"] == pytest.approx(0.4) and final["min_det_F_nodes"] > 0.5
    assert abs(final["yolk_volume_error"]) < 1e-9


def _trunk(sc):
    """The trunk's node-line arclengths and the arclengths of the outline's points at given z."""
    geo = sc.geometry
    outline = outline_for(geo)
    phi_p = outline.phi_at_z(-geo.length / 2 + geo.cap_length)
    s_p, s_a = outline.arclength(np.array([phi_p, np.pi - phi_p]))
    nodes = meshing.trunk_arclengths(geo, sc.mesh, outline, s_p, s_a, sc.activation)

    def s_at(z_from_pole):
        return float(outline.arclength(np.array([outline.phi_at_z(z_from_pole - geo.length / 2)]))[0])

    return nodes, s_at


@pytest.mark.parametrize("extent", [(0.2, 0.8), (0.25, 0.7)], ids=["z-symmetric", "asymmetric"])
def test_axial_node_lines_are_fine_over_the_extents_edges_and_grow_back_to_the_axial_size(extent):
    lo, hi = extent
    sc = scene(["geometry.dimension=3", "mesh.size_circumferential=4", "mesh.size_dorsal=8", "mesh.size_axial=16",
                "mesh.size_axial_edge=6", "mesh.growth=1.2", "mesh.fine_margin=30",
                f"activation.constriction.axial_from={lo}", f"activation.constriction.axial_to={hi}",
                "activation.constriction.axial_edge=20"])
    L = sc.geometry.length
    assert meshing.axial_fine_zones(sc.geometry, sc.mesh, sc.activation) == [
        [lo * L - 40, lo * L + 40], [hi * L - 40, hi * L + 40]]  # the edge's half width and the margin
    nodes, s_at = _trunk(sc)
    size = np.diff(nodes)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    assert len(nodes) % 2 == 1  # an even count of elements, as the uniform trunk has
    for z0 in (lo * L, hi * L):
        near = np.abs(mid - s_at(z0)) < 30  # over the edge (about 20 um) and into its margin
        assert near.sum() >= 8 and size[near].max() <= 6.0 * 1.05
    assert size.max() <= 16.0 * 1.05 and size.max() > 12.0  # back to the axial size between the edges
    assert np.max(np.maximum(size[1:] / size[:-1], size[:-1] / size[1:])) < 1.2 * 1.1  # the growth
    middle = 0.5 * (nodes[0] + nodes[-1])
    symmetric = np.allclose(nodes, nodes[0] + nodes[-1] - nodes[::-1], atol=1e-9)
    assert symmetric == (lo + hi == 1.0)
    if symmetric:  # a quarter body's mirror plane z = 0 is a node line
        assert nodes[len(nodes) // 2] == middle


def test_a_mesh_graded_round_the_body_only_keeps_its_nodes_and_key_and_a_partial_extent_changes_them():
    base = ["geometry.dimension=3", "mesh.size_circumferential=4", "mesh.size_dorsal=8", "mesh.size_axial=16"]
    plain = scene(base)
    nodes, _ = _trunk(plain)
    assert np.array_equal(nodes, np.linspace(nodes[0], nodes[-1], len(nodes)))  # uniform along the body
    key = meshing.mesh_key(plain.geometry, plain.mesh, plain.activation)
    assert meshing.mesh_key(plain.geometry, scene(base, "mesh.size_axial_edge=3").mesh, plain.activation) == key
    partial = scene(base, "activation.constriction.axial_from=0.2", "activation.constriction.axial_to=0.8")
    p_key = meshing.mesh_key(partial.geometry, partial.mesh, partial.activation)
    coarse_edges = scene(base, "activation.constriction.axial_from=0.2", "activation.constriction.axial_to=0.8",
                         "mesh.size_axial_edge=16")  # as coarse as the trunk: nothing to grade
    assert not meshing.axial_fine_zones(coarse_edges.geometry, coarse_edges.mesh, coarse_edges.activation)
    assert p_key != key
    assert meshing.mesh_key(coarse_edges.geometry, coarse_edges.mesh, coarse_edges.activation) == key
    # an edge inside a pole cap (cap_length 75 um: 5 um from the pole) is not graded for
    in_cap = scene(base, "activation.constriction.axial_from=0.01", "activation.constriction.axial_to=0.99")
    assert not meshing.axial_fine_zones(in_cap.geometry, in_cap.mesh, in_cap.activation)
    assert meshing.mesh_key(in_cap.geometry, in_cap.mesh, in_cap.activation) == key
    assert in_cap.estimated_cells == plain.estimated_cells
    uniform = scene(base, "mesh.size_dorsal=null", "activation.constriction.axial_from=0.2")  # not graded at all
    assert not meshing.axial_fine_zones(uniform.geometry, uniform.mesh, uniform.activation)


def test_a_strongly_graded_shell_keeps_its_caps_valid_and_a_too_strong_one_is_refused_clearly():
    # 3 um over the furrow, 30 um dorsally (ratio 10): the caps' quadrilateral is far from a square
    ok = scene(COARSE_3D, "mesh.size=16", "mesh.size_circumferential=3", "mesh.size_dorsal=30", "geometry.symmetry=full")
    arrays = meshing.build_arrays(ok.geometry, ok.mesh, ok.activation)  # every corner Jacobian positive
    assert np.isclose(np.linalg.norm(arrays.nodes - [0, 0, -ok.geometry.length / 2], axis=1), 0).any()  # the pole
    bad = scene(COARSE_3D, "mesh.size=16", "mesh.size_circumferential=1.5", "mesh.size_dorsal=24")
    with pytest.raises(meshing.MeshGenerationError, match=r"or grade less: mesh.size_dorsal / mesh.size_circumferential = 16"):
        meshing.build_arrays(bad.geometry, bad.mesh, bad.activation)


def test_an_axial_edge_size_that_would_make_too_many_cells_is_refused_naming_it():
    partial = ["geometry.dimension=3", "activation.constriction.axial_from=0.2"]
    with pytest.raises(ConfigError, match=r"mesh.size_axial_edge: the mesh would have about 2.5e\+08 cells"):
        load_scene(None, [*partial, "mesh.size_axial_edge=1e-4"])
    assert load_scene(None, [*partial, "mesh.size_axial_edge=1e-4", "mesh.size_dorsal=null"])  # ungraded: unused


def test_a_quarter_body_is_refused_for_a_scene_that_is_not_symmetric_about_the_middle_of_the_egg():
    skewed = ["geometry.dimension=3", "activation.constriction.axial_from=0.2", "activation.constriction.axial_to=0.7"]
    with pytest.raises(ConfigError, match=r"geometry.symmetry: the quarter body mirrors the embryo about the middle "
                                          r"of the egg \(z = 0\), but activation.constriction is not symmetric"):
        load_scene(None, [*skewed, "geometry.symmetry=quarter"])
    assert load_scene(None, skewed).geometry.symmetry == "half"  # what auto picks
    assert load_scene(None, [*skewed[:2], "activation.constriction.axial_to=0.8",
                             "geometry.symmetry=quarter"]).geometry.symmetry == "quarter"
