"""Material sections from the mesh's own structure: exact on the undeformed body, the same in
every body and on any rank count, and the same numbers from the run and from its files."""

import csv

import numpy as np
import pytest
from dolfinx import fem
from mpi4py import MPI
from scipy.optimize import brentq

from conftest import COARSE_3D, scene
from vfurrow_fenicsx.config import ConfigError
from vfurrow_fenicsx.model.body import load_body
from vfurrow_fenicsx.model.geometry import outline_for, ventral_angle
from vfurrow_fenicsx.model.probes import SurfaceProbe
from vfurrow_fenicsx.model.sections import SectionError, enclosed_area, material_section
from vfurrow_fenicsx.results import read_solution
from vfurrow_fenicsx.runs.runner import run


def _basal_radius(geo, z: float) -> float:
    """Radius of the reference basal surface at axial position z, from the outline alone."""
    outline = outline_for(geo)

    def point(phi):
        p = outline.point(np.array([phi]))[0]
        return p - geo.thickness * outline.normal(p[None, :])[0]

    phi = brentq(lambda f: point(f)[1] - z, 0.3, np.pi - 0.3, xtol=1e-15)
    return float(point(phi)[0])


def _probe(sc, comm=MPI.COMM_WORLD):
    body = load_body(sc.geometry, sc.mesh, comm)
    V = fem.functionspace(body.mesh, ("Lagrange", sc.mesh.degree, (3,)))
    return SurfaceProbe(fem.Function(V), body, "basal")


def _circumferential_lines(sc) -> int:
    R, size = sc.geometry.diameter / 2, sc.mesh.size
    n = max(8, 8 * int(round(2 * np.pi * R / size / 8))) * sc.mesh.degree
    return n if sc.geometry.symmetry == "full" else n // 2 + 1


BODIES = [(30, 1, "full"), (30, 1, "half"), (30, 1, "quarter"), (12, 1, "half"),
          (30, 2, "full"), (30, 2, "half"), (30, 2, "quarter")]


@pytest.mark.mpi
@pytest.mark.parametrize("size,degree,symmetry", BODIES)
@pytest.mark.slow
def test_undeformed_yolk_sections_are_the_basal_polygons(size, degree, symmetry):
    sc = scene(COARSE_3D, f"mesh.size={size}", f"mesh.degree={degree}", f"geometry.symmetry={symmetry}")
    geo = sc.geometry
    a = geo.length / 2
    probe = _probe(sc)
    half = symmetry != "full"
    # one section exactly on a basal node line (the trunk line nearest z = 20 um), the rest between
    trunk = probe.structure[:, 1] >= 0
    z_lines = np.unique(probe.X[trunk, 2])
    on_line = float(z_lines[np.argmin(np.abs(z_lines - 20.0))]) + a
    for s in [*sc.output.yolk_sections, on_line]:
        sec = probe.section(s, a, 3)
        # every circumferential line, in order, none dropped
        assert len(sec.circ) == _circumferential_lines(sc), s
        assert np.all(np.diff(sec.circ) == 1)
        # the material line at s: reference z = s - a (mirrored to the anterior half in a quarter body)
        z = s - a
        assert np.allclose(np.abs(sec.X[:, 2]), abs(z), atol=1e-9 * a), s
        r = np.hypot(sec.X[:, 0], sec.X[:, 1])
        theta = np.unwrap(ventral_angle(sec.X[:, 0], sec.X[:, 1]))
        if s == on_line:
            # on a node line the vertices lie on the basal surface; the area is that polygon's
            r_exact = _basal_radius(geo, abs(z))
            assert np.allclose(r, r_exact, rtol=1e-9), s
            closing = [] if half else [2 * np.pi + theta[0] - theta[-1]]
            expected = 0.5 * r_exact**2 * np.sum(np.sin(np.r_[np.diff(theta), closing]))
            assert enclosed_area(sec, half) == pytest.approx(expected * (2 if half else 1), rel=1e-12)
        else:
            # between lines: all on one circle (a surface of revolution); in Q1 the chord between
            # the two surface lines around it, in Q2 a curve closer to the surface
            assert np.ptp(r) < 1e-9 * r.mean()
            lo, hi = z_lines[z_lines <= abs(z)].max(), z_lines[z_lines >= abs(z)].min()
            r_lo, r_hi = _basal_radius(geo, lo), _basal_radius(geo, hi)
            chord = r_lo + (abs(z) - lo) / (hi - lo) * (r_hi - r_lo)
            if degree == 1:
                assert r.mean() == pytest.approx(chord, rel=1e-9), s
            else:  # measured: 2.4e-4 at mesh size 30
                assert r.mean() == pytest.approx(_basal_radius(geo, abs(z)), rel=5e-4), s


@pytest.mark.slow
def test_full_half_and_quarter_sections_agree():
    areas = {}
    for symmetry in ("full", "half", "quarter"):
        sc = scene(COARSE_3D, f"geometry.symmetry={symmetry}", "mesh.degree=2")
        probe = _probe(sc, MPI.COMM_SELF)
        areas[symmetry] = [enclosed_area(probe.section(s, sc.geometry.length / 2, 3), symmetry != "full")
                           for s in sc.output.yolk_sections]
    assert np.allclose(areas["half"], areas["full"], rtol=1e-12)
    assert np.allclose(areas["quarter"], areas["full"], rtol=1e-12)


def test_sections_outside_the_trunk_are_refused():
    sc = scene(COARSE_3D)
    probe = _probe(sc, MPI.COMM_SELF)
    with pytest.raises(SectionError, match="no material section at 20 um"):
        probe.section(20.0, sc.geometry.length / 2, 3)



@pytest.mark.parametrize("symmetry", ["half", "quarter"])
def test_a_section_outside_the_basal_trunk_is_an_input_error_before_any_step(tmp_path, symmetry):
    """The basal trunk is shorter than the apical one (the blunt ends tilt the outline's normal
    towards the poles): 80 um passes the scene's check (the apical trunk starts at cap_length
    75 um) but has no basal section; the run refuses it at set-up, naming the basal span."""
    geo = scene(COARSE_3D).geometry
    outline = outline_for(geo)
    phi = outline.phi_at_z(-geo.length / 2 + geo.cap_length)
    foot = outline.point(np.array([phi]))
    basal_start = geo.cap_length - geo.thickness * outline.normal(foot)[0, 1]  # the normal's z points to the pole
    assert 80.0 < basal_start < 90.0
    sim_scene = scene(COARSE_3D, f"geometry.symmetry={symmetry}", "output.yolk_sections=[80]")
    with pytest.raises(ConfigError, match=rf"output.yolk_sections: 80 um has no section on the basal surface, "
                                          rf"whose trunk spans {basal_start:.6g} to"):
        run(sim_scene, tmp_path / "run", MPI.COMM_WORLD)
    for s in (basal_start + 0.01, geo.length - basal_start - 0.01):  # both ends hold, the mirrored one too
        assert run(scene(COARSE_3D, f"geometry.symmetry={symmetry}", f"output.yolk_sections=[{s}]",
                         "load.steps=1", "load.tau_end=0.1", "output.xdmf=false"),
                   tmp_path / f"ok{s:.0f}", MPI.COMM_WORLD).ok

@pytest.mark.mpi
@pytest.mark.slow
def test_observables_agree_with_sections_recomputed_from_the_files(shared_path):
    """What observables.csv says equals what solution.h5 and solution_structure.npy give, at every step."""
    folder = shared_path / "run"
    sc = scene(COARSE_3D, "vitelline.enabled=true", "load.tau_end=0.6", "load.steps=3")
    result = run(sc, folder, MPI.COMM_WORLD)
    assert result.ok
    if MPI.COMM_WORLD.rank != 0:
        return
    sol = read_solution(folder)
    with open(folder / "observables.csv") as f:
        rows = list(csv.DictReader(f))
    assert sol.times() == pytest.approx([float(r["tau"]) for r in rows])
    a = sc.geometry.length / 2
    for i, row in enumerate(rows):
        x = sol.X + sol.values("displacement", i)
        for s in sc.output.yolk_sections:
            sec = material_section(sol.X, x, sol.structure, "basal", s, a, 3, sc.mesh.degree)
            assert enclosed_area(sec, True) == pytest.approx(float(row[f"yolk_area_{s:g}"]), rel=1e-9)
            assert np.mean(sec.x[:, 2]) + a == pytest.approx(float(row[f"section_z_{s:g}"]), rel=1e-9)


def test_folds_of_a_section_curve():
    """The sharpest turn within FOLD_ARC of reference arc, where it is, and the self-crossings of
    a closed section curve."""
    import numpy as np

    from vfurrow_fenicsx.model.sections import FOLD_ARC, Section, folds

    def section(points, reference=None):
        x = np.hstack([points, np.zeros((len(points), 1))])
        X = x.copy() if reference is None else np.hstack([reference, np.zeros((len(points), 1))])
        return Section(np.arange(len(points)), x, X)

    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    circle = np.stack([np.sin(t), -np.cos(t)], axis=1)  # from the ventral midline (-y) towards +x
    found = folds(section(circle), mirror=False)  # segments of 0.098: the turns within FOLD_ARC add up
    within = int(FOLD_ARC / (2 * np.sin(np.pi / 64)))  # segments in the arc
    assert found.kink == pytest.approx(360 / 64 * (within + 1), rel=1e-9) and found.crossings == 0
    big = folds(section(100 * circle), mirror=False)  # segments of 9.8 um: one vertex's turn
    assert big.kink == pytest.approx(360 / 64, rel=1e-9)
    eight = np.stack([np.sin(t), np.sin(t) * np.cos(t)], axis=1)  # a figure eight: one crossing at the origin
    assert folds(section(eight[1:]), mirror=False).crossings >= 1
    # a V fold: the curve runs out and back on itself almost along the same line
    fold = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.05], [2.0, 0.1], [2.0, 1.0], [0.0, 1.0]])
    assert folds(section(fold), mirror=False).kink > 170
    # a fold resolved by many short segments (a crease on a fine mesh): a tip of radius 0.2 um
    # whose segments turn by 18 deg each, 180 deg as a whole within FOLD_ARC, behind smooth shoulders
    def arc(centre, radius, start, stop, n):
        a = np.radians(np.linspace(start, stop, n))
        return np.asarray(centre) + radius * np.stack([np.cos(a), np.sin(a)], axis=1)

    crease = np.vstack([[[-20.0, 0.0]], arc([3.8, -1.0], 1.0, 90, 0, 11)[:-1],  # left shoulder, down into the fold
                        np.linspace([4.8, -1.0], [4.8, -3.0], 5)[:-1], arc([5.0, -3.0], 0.2, 180, 360, 11)[:-1],
                        np.linspace([5.2, -3.0], [5.2, -1.0], 5)[:-1], arc([6.2, -1.0], 1.0, 180, 90, 11)[:-1],
                        arc([0.0, 0.0], 20.0, 0, 180, 37)[:-1]])  # the rest of the curve, round the top
    crease -= [0.0, 10.0]  # the ventral midline through x = 0, below the origin
    turns = np.degrees(np.abs(np.angle(np.exp(1j * np.diff(np.arctan2(*np.diff(np.vstack([crease, crease[:1]]),
                                                                               axis=0).T[::-1]))))))
    assert turns.max() < 93  # no vertex turns by more than the curve's two closing corners (90 deg, 116 deg away)
    found = folds(section(crease), mirror=False)
    assert found.kink == pytest.approx(180, abs=1) and found.crossings == 0
    assert found.theta == pytest.approx(np.degrees(np.arctan2(5.0, 13.0)), abs=1.5)  # the tip's reference angle


@pytest.mark.slow
@pytest.mark.parametrize("layers, size", [(2, 6), (4, 6), (4, 1.5)])
def test_a_multi_layer_ring_stops_at_its_crease(tmp_path, layers, size):
    """Q2 with several layers on the exponential wedge creases at the basal hinge of the furrow
    (bench/thickness/README.md: no border width up to 64 um has a smooth branch to tau 1.9); the
    run stops there with a reason that names the crease, not with a bare Newton failure."""
    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.runs.runner import run

    res = run(load_scene("configs/cross_section_2d.yaml", ["preset=paper", f"mesh.size={size}", "mesh.degree=2",
                                                           f"mesh.layers={layers}", "geometry.border_width=8",
                                                           "active.wedge=exponential"]),
              tmp_path, MPI.COMM_WORLD)
    assert res.status == "stopped" and res.rows[-1]["tau"] < 1.9  # the model's limit, not a failure
    assert res.record["limit"].startswith("a crease of the basal surface")
    last = res.rows[-1]
    assert 40 < last["basal_kink_theta"] < 50  # the ectoderm side of the 45 deg mesoderm border
    assert last["basal_kink"] > 90 and last["basal_crossings"] == 0
    if res.reason.startswith("check basal_crossings failed"):  # a step converged through the crease
        assert "the basal surface passes through itself at theta = " in res.reason
    else:  # the model's limit first, where and at what tau, then how Newton met it
        assert res.reason.startswith(f"the basal surface creases at theta = {last['basal_kink_theta']:.1f} deg from "
                                     f"the ventral midline (at tau = {last['tau']:.4g}, the last converged step")
        assert "Newton failed" in res.reason
    assert "model's limit" in res.reason
