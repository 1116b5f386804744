"""The control without mesoderm (geometry.mesoderm_half_angle = 0), and an independent check.

Without mesoderm the 2D ring is axisymmetric: with no membrane and the exact yolk its
plane-strain deformation r = r(R) solves a 1D problem, integrated here with scipy from the
energy det(Fa) Psi(F Fa^-1) alone (none of the FE code), and compared with the FE ring.
"""

from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI
from scipy.integrate import solve_bvp, solve_ivp
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model import meshing
from vfurrow_fenicsx.model.body import load_body
from vfurrow_fenicsx.model.geometry import ECTODERM, MESODERM, SYMMETRY_X
from vfurrow_fenicsx.model.material import NeoHookean
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run

NO_MESODERM = "geometry.mesoderm_half_angle=0"
CONTROL_3D = Path(__file__).resolve().parents[2] / "configs" / "no_mesoderm.yaml"
CONTROL_2D = CONTROL_3D.with_name("no_mesoderm_2d.yaml")


# ------------------------------------------------------------------ mesh and regions
@pytest.mark.parametrize("n_theta", [8, 48, 96])
def test_theta_nodes_without_mesoderm_are_uniform(n_theta):
    geo = scene(COARSE_2D, NO_MESODERM).geometry
    theta, n_meso = meshing.theta_nodes(geo, n_theta)
    assert n_meso == 0 and len(theta) == n_theta + 1
    # ventral and dorsal node lines exactly (the mirror plane x = 0), periodic end
    assert theta[0] == 0.0 and theta[n_theta // 2] == np.pi and theta[-1] == 2 * np.pi
    assert np.allclose(np.diff(theta), 2 * np.pi / n_theta, rtol=1e-12, atol=0)


def test_theta_nodes_with_mesoderm_keep_its_borders():
    geo = scene(COARSE_2D).geometry
    theta, n_meso = meshing.theta_nodes(geo, 48)
    h = np.radians(geo.mesoderm_half_angle)
    assert n_meso > 0 and theta[n_meso // 2] == pytest.approx(h) and theta[-1 - n_meso // 2] == pytest.approx(2 * np.pi - h)


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D])
def test_no_cell_is_mesoderm(base):
    sc = scene(base, NO_MESODERM)
    arrays = meshing.build_arrays(sc.geometry, sc.mesh)
    assert MESODERM not in set(arrays.cell_tags.tolist()) and ECTODERM in set(arrays.cell_tags.tolist())
    assert np.any(arrays.facet_tags == SYMMETRY_X)  # the half body still has its mirror plane


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D])
@pytest.mark.parametrize("border", [0.0, 10.0])
@pytest.mark.slow
def test_region_weights_without_mesoderm(base, border):
    sc = scene(base, NO_MESODERM, f"geometry.border_width={border}")
    body = load_body(sc.geometry, sc.mesh, MPI.COMM_SELF)
    assert np.max(np.abs(body.chi_meso.x.array)) == 0.0  # a smooth border has no strip to smooth
    ecto = body.chi_ecto.x.array
    assert ecto.max() == pytest.approx(1.0)
    if sc.geometry.dimension == 2:
        assert ecto.min() == pytest.approx(1.0)  # the whole ring is ectoderm


# ------------------------------------------------------------------ configuration
def test_schema_takes_a_zero_half_angle():
    assert load_scene(None, [NO_MESODERM]).geometry.mesoderm_half_angle == 0
    with pytest.raises(ConfigError, match="geometry.mesoderm_half_angle"):
        load_scene(None, ["geometry.mesoderm_half_angle=-1"])


def test_layers_need_a_border_width_only_at_a_region_border():
    # the 2D ring without mesoderm has no region border: sharp layers are fine
    assert load_scene(None, ["geometry.dimension=2", NO_MESODERM, "mesh.layers=3"]).mesh.layers == 3
    with pytest.raises(ConfigError, match=r"mesh.layers: .*crease.*mesoderm-ectoderm"):
        load_scene(None, ["geometry.dimension=2", "mesh.layers=2"])
    # 3D: the trunk-cap border carries a jump while the ectoderm shortens
    with pytest.raises(ConfigError, match=r"mesh.layers: .*crease.*trunk-cap border.*border_width"):
        load_scene(None, [NO_MESODERM, "mesh.layers=2"])
    assert load_scene(None, [NO_MESODERM, "mesh.layers=2", "active.ectoderm=false"]).mesh.layers == 2
    assert load_scene(None, [NO_MESODERM, "mesh.layers=2", "active.alpha=inf"]).mesh.layers == 2
    assert load_scene(None, [NO_MESODERM, "mesh.layers=2", "geometry.border_width=10"]).mesh.layers == 2


# ------------------------------------------------------------------ the control scenes
@pytest.mark.slow
def test_3d_control_runs(tmp_path):
    sc = load_scene(CONTROL_3D, COARSE_3D)
    assert sc.geometry.mesoderm_half_angle == 0 and sc.vitelline.enabled
    res = run(sc, tmp_path / "membrane", MPI.COMM_WORLD)
    assert res.ok
    last = res.rows[-1]
    # with the membrane the free ventral region sags uniformly under the yolk's suction
    # (h = 1.1 um over g = 180 um at tau = 0.4 here; it buckles later, see docs/model.md)
    assert last["yolk_pressure"] < 0 and last["h"] < 2.0 and last["h_over_g"] < 0.02
    free = run(load_scene(CONTROL_3D, [*COARSE_3D, "vitelline.enabled=false"]),
               tmp_path / "free", MPI.COMM_WORLD)
    assert free.ok and free.rows[-1]["h"] == 0 and free.rows[-1]["g"] == 0


def _mirror_asymmetry(sc) -> float:
    """max |u(X) - M u(M X)| / max |u| over the nodes, M the mirror x -> -x."""
    sim = Simulation(sc, MPI.COMM_SELF)
    try:
        sim.stepper().run()
        X = sim.V.tabulate_dof_coordinates()
        u = sim.u.x.array.reshape(X.shape)
    finally:
        sim.destroy()
    dist, mirror = cKDTree(X).query(X * [-1.0, 1.0, 1.0])
    assert dist.max() < 1e-9 * np.abs(X).max()  # the mesh is mirror symmetric
    return float(np.max(np.abs(u - u[mirror] * [-1.0, 1.0, 1.0])) / np.max(np.abs(u)))


@pytest.mark.slow
def test_3d_control_is_left_right_symmetric():
    sc = load_scene(CONTROL_3D, [*COARSE_3D, "geometry.symmetry=full", "vitelline.unilateral_caps=false"])
    assert _mirror_asymmetry(sc) < 1e-9


@pytest.mark.slow
def test_3d_control_is_left_right_symmetric_with_unilateral_caps():
    """The cap nodes (free to detach) come from the mesh structure, so the border line is
    trunk on both sides (a |z| test once split it by round-off: 30 % asymmetry)."""
    sc = load_scene(CONTROL_3D, [*COARSE_3D, "geometry.symmetry=full"])
    assert _mirror_asymmetry(sc) < 1e-9


@pytest.mark.slow
def test_2d_control_runs_round(tmp_path):
    res = run(load_scene(CONTROL_2D, COARSE_2D), tmp_path, MPI.COMM_WORLD)
    assert res.ok
    assert all(r["h"] == 0 and r["g"] == 0 for r in res.rows)


# ------------------------------------------------------------------ axisymmetric reference
def _principal_stresses(l1, l2, mu, lm):
    """dPsi/dlambda_t, dPsi/dlambda_r and the derivatives of the latter (plane strain, lambda_z = 1)."""
    L = np.log(l1 * l2)
    s1 = mu * l1 - mu / l1 + lm * L / l1
    s2 = mu * l2 - mu / l2 + lm * L / l2
    return s1, s2, lm / (l1 * l2), mu + (mu + lm * (1 - L)) / l2**2


def _euler_lagrange(R, y, a_t, a_n, mu, lm):
    """(r, r')' of d/dR (R dW/dr') = R dW/dr, W = Psi(diag(r/(R a_t), r' / a_n, 1)) (det Fa = 1)."""
    r, rp = y
    l1, l2 = r / (R * a_t), rp / a_n
    s1, s2, ds2_dl1, ds2_dl2 = _principal_stresses(l1, l2, mu, lm)
    dl1 = rp / (R * a_t) - r / (R**2 * a_t)
    rpp = (s1 / a_t - s2 / a_n - R / a_n * ds2_dl1 * dl1) / (R / a_n**2 * ds2_dl2)
    return np.array([rp, rpp])


def axisymmetric_ring(w, R_i, R_o, mu, lm):
    """r(R) of the ectoderm ring: Fa = diag(1 + w, 1/(1 + w), 1) in (e_t, e_n, e_z).

    The exact yolk holds pi r(R_i)^2 = pi R_i^2, so r(R_i) = R_i; the outer surface is free
    (natural condition: the radial stress dW/dr' vanishes at R_o). Shooting on r'(R_i).
    Returns the dense solution R -> (r, r') and the radial Cauchy stress at R_i (Pa).
    """
    a_t, a_n = 1 + w, 1 / (1 + w)

    def shoot(slope):
        sol = solve_ivp(_euler_lagrange, (R_i, R_o), [R_i, slope], method="DOP853", rtol=1e-13, atol=1e-13,
                        args=(a_t, a_n, mu, lm), dense_output=True)
        r, rp = sol.y[:, -1]
        return _principal_stresses(r / (R_o * a_t), rp / a_n, mu, lm)[1], sol

    slope = brentq(lambda s: shoot(s)[0], 0.3, 3.0, xtol=1e-15, rtol=1e-15)
    sol = shoot(slope)[1]
    l1, l2 = 1 / a_t, slope / a_n
    s2 = _principal_stresses(l1, l2, mu, lm)[1]
    return sol.sol, s2 * l2 / (l1 * l2)  # Cauchy sigma_rr = P_rr Fe_rr / Je


def test_axisymmetric_reference_is_converged():
    mu, lm = NeoHookean.lame(1000.0, 0.3)
    R_i, R_o, w = 58.0, 90.0, 0.285
    shot, _ = axisymmetric_ring(w, R_i, R_o, mu, lm)
    a_t, a_n = 1 + w, 1 / (1 + w)
    R = np.linspace(R_i, R_o, 201)
    bvp = solve_bvp(lambda R, y: _euler_lagrange(R, y, a_t, a_n, mu, lm),
                    lambda ya, yb: np.array([ya[0] - R_i, _principal_stresses(yb[0] / (R_o * a_t), yb[1] / a_n, mu, lm)[1]]),
                    R, np.vstack([R, np.ones_like(R)]), tol=1e-12, max_nodes=100000)
    assert bvp.status == 0
    assert np.max(np.abs(shot(R)[0] - bvp.sol(R)[0])) < 1e-10 * R_o  # far below the FE error below


@pytest.mark.parametrize("symmetry", ["half", "full"])
@pytest.mark.slow
def test_ring_without_mesoderm_matches_the_axisymmetric_solution(symmetry):
    tau = 1.9
    sc = scene(COARSE_2D, NO_MESODERM, f"geometry.symmetry={symmetry}", "vitelline.enabled=false",
               "vitelline.closure=false", "yolk.enabled=true", "yolk.method=lagrange", "yolk.volume_fraction=0",
               "mesh.degree=2", "mesh.layers=3", "mesh.size=12", f"load.tau_end={tau}", "load.steps=2")
    sim = Simulation(sc, MPI.COMM_SELF)
    try:
        sim.stepper().run()
        X = sim.V.tabulate_dof_coordinates()[:, :2]
        x = X + sim.u.x.array.reshape(X.shape)
        pressure = sim.yolk.pressure(float(sim.yolk.multiplier.value))
    finally:
        sim.destroy()

    g = sc.geometry
    R_o, R_i = g.diameter / 2, g.diameter / 2 - g.thickness
    R_m = 0.5 * (R_o + R_i)
    mu, lm = NeoHookean.lame(sc.material.E, sc.material.nu)
    w = sc.active.rates[1] * tau  # omega_el of the ectoderm
    r_of, sigma_rr = axisymmetric_ring(w, R_i, R_o, mu, lm)

    R = np.linalg.norm(X, axis=1)
    apical, basal, mid = (np.abs(R - v) < 1e-6 * R_o for v in (R_o, R_i, R_m))
    assert apical.sum() > 20 and mid.sum() == apical.sum()  # Q2 with 3 layers: a node level at mid-thickness
    # the minimal pin holds the dorsal point, so the ring moves rigidly along y: measure radii
    # from the deformed centre, the midpoint of the ventral and dorsal apical points
    on_axis = apical & (np.abs(X[:, 0]) < 1e-9 * R_o)
    assert on_axis.sum() == 2
    centre = np.array([0.0, x[on_axis, 1].mean()])
    r = np.linalg.norm(x - centre, axis=1)
    r_o, r_m = r_of(R_o)[0], r_of(R_m)[0]

    # Q2, 3 layers, size 12, tau 1.9 (w = 0.285), measured: apical 2.0e-7, basal 1.6e-8,
    # mid-thickness u_r 2.8e-5 (of u_r = -1.42 um), spread 5.1e-8, pressure 4.7e-6
    assert np.max(np.abs(r[apical] - r_o)) / r_o < 1e-6
    assert np.max(np.abs(r[basal] - R_i)) / R_i < 1e-7
    assert np.max(np.abs(r[mid] - r_m)) / abs(r_m - R_m) < 1e-4
    assert np.ptp(r[apical]) / r_o < 3e-7  # the apical radius does not depend on theta
    # and every point stays on its radial line (no circumferential displacement)
    angle = np.arctan2(x[:, 0] - centre[0], -(x[:, 1] - centre[1])) - np.arctan2(X[:, 0], -X[:, 1])
    assert np.max(np.abs(np.angle(np.exp(1j * angle[R > 0])))) < 1e-12
    # the yolk pressure is the basal radial stress (negative: the ring pulls the yolk outward)
    assert pressure == pytest.approx(-sigma_rr, rel=3e-5)
    assert abs(r_o - R_o) > 1.0  # the check sees a real deformation (the ring thins by 3.3 um)
