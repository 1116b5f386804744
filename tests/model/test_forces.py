"""The active forces (issue 24, part 1; model/forces.py): apical and basal surface tensions and
the lateral stress, each an energy. Their residual and Newton matrix against finite differences
and symmetric; a uniform apical tension pulls a passive ring in as the Lame solution of a thick
ring under the Laplace pressure T / b says; the equilibrium energy's slope in the tension is the
current apical length it acts on (the envelope theorem), which shrinks as the tension grows; a
force of magnitude 0 is no force at all; the shape depends on T / E only; 1 and 2 ranks agree."""

from __future__ import annotations

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, jacobian_mismatch, matrix_asymmetry, passive_ring_radius, scene
from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.model.geometry import APICAL
from vfurrow_fenicsx.model.material import NeoHookean
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.model.tension import current_area_ratio
from vfurrow_fenicsx.runs.runner import run

STRAINS_OFF = ["active.alpha=0", "active.rate_el=0", "active.ectoderm=false"]
# each force alone, at a magnitude that deforms the coarse ring by several um at tau 0.6
FORCES = {
    "apical_tension": ["forces.apical_tension.magnitude=20000"],
    "basal_relaxation": ["material.basal_tension=3000", "forces.basal_tension.magnitude=-2000",
                         "forces.basal_tension.profile=gaussian", "forces.basal_tension.width=40"],
    "lateral_stress": ["forces.lateral_stress.magnitude=1500", "forces.lateral_stress.region=trunk"],
}


def _settled(sc, comm=MPI.COMM_SELF) -> Simulation:
    """The scene's model after its load steps (a deformed state with the forces acting)."""
    sim = Simulation(sc, comm)
    assert sim.stepper().run() == pytest.approx(sc.load.tau_end)
    return sim


@pytest.mark.parametrize("name", list(FORCES))
@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
def test_the_jacobian_of_each_force_matches_finite_differences(base, name):
    sc = scene(base, *STRAINS_OFF, *FORCES[name], "yolk.enabled=true")
    sim = _settled(sc)
    p = sim.problem
    x = p.x
    p.snes_residual(None, x, p.F)
    p.snes_jacobian(None, x, p.J, p.J)
    rng = np.random.default_rng(1)
    a = rng.normal(size=x.getLocalSize())
    a[p.n_owned:] = 0.0  # the yolk's multiplier
    mismatch, scale = jacobian_mismatch(p, a, 1e-6)
    assert mismatch < 1e-6 * scale, (mismatch, scale)
    # the force is in what was checked: the matrix without it misses the residual's derivative
    magnitudes = {k: float(c.value) for k, c in sim.forces._magnitude.items()}
    for c in sim.forces._magnitude.values():
        c.value = 0.0
    p.snes_jacobian(None, x, p.J, p.J)
    for k, c in sim.forces._magnitude.items():
        c.value = magnitudes[k]
    assert jacobian_mismatch(p, a, 1e-6)[0] > 1e-3 * scale
    sim.destroy()


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
def test_the_newton_matrix_with_every_force_is_symmetric(base):
    """With the membrane's null-space reduction too: the forces keep K a Hessian (LDL^T stays valid)."""
    extra = [f for name in FORCES for f in FORCES[name]]
    sc = scene(base, *STRAINS_OFF, *extra, "vitelline.enabled=true")
    sim = _settled(sc)
    p = sim.problem
    p.snes_jacobian(p.snes, p.x, p.J, p.J)
    assert sim.contact.counts()[0] > 0
    assert matrix_asymmetry(p.Kr) < 1e-13
    sim.destroy()


def _apical_radius(tension: float) -> tuple[float, float, float]:
    """The mean apical radius of a passive 2D ring under a uniform apical tension all round, and its a, b."""
    return passive_ring_radius("apical", "load.tau_end=1", f"forces.apical_tension.magnitude={tension}",
                               "forces.apical_tension.region=all")


def test_a_uniform_apical_tension_pulls_a_passive_ring_in_as_the_lame_solution_says():
    E, T = 1000.0, 5.0  # T / (E t) = 1.6e-4: the linear regime
    r0, a, b = _apical_radius(0.0)
    assert r0 == pytest.approx(b, rel=1e-5)
    r, _, _ = _apical_radius(T)
    mu, lmbda = np.array(NeoHookean.lame(1.0, 0.3)) * E
    # u = A r + B / r, plane strain, sigma_rr(a) = 0, sigma_rr(b) = -T / b (the Laplace pressure)
    u_b = -T * b**2 / (2 * (lmbda + mu) * (b**2 - a**2)) - T * a**2 / (2 * mu * (b**2 - a**2))
    assert r - r0 == pytest.approx(u_b, rel=2e-3)


def _apical_length(sim) -> float:
    """The current apical length the mesoderm's tension acts on (its weight times the current length)."""
    ds = sim.ds(APICAL, metadata={"quadrature_degree": 4})
    F = ufl.Identity(2) + ufl.grad(sim.u)
    form = fem.form(sim.body.chi_meso * current_area_ratio(F, ufl.FacetNormal(sim.mesh)) * ds)
    return sim.comm.allreduce(fem.assemble_scalar(form))


def test_a_mesoderm_s_apical_tension_shortens_it_and_the_energy_s_slope_is_that_length():
    """Pi*(T) = min_u Pi(u; T) has dPi*/dT = the current apical length it acts on (the envelope
    theorem: the constraints do not depend on T), so Pi* is concave and that length falls as T grows."""
    sc = scene(COARSE_2D, *STRAINS_OFF, "forces.apical_tension.magnitude=20000", "load.tau_end=1", "load.steps=8")
    sim = Simulation(sc, MPI.COMM_SELF)
    energy = fem.form(sim.energy)
    seen = []
    sim.stepper(on_step=lambda tau, rec: seen.append(
        (tau, 20000.0 * tau / 1000.0, fem.assemble_scalar(energy), _apical_length(sim)))).run()
    sim.destroy()
    tau, t, pi, length = (np.array(c) for c in zip(*seen))
    assert tau[-1] == pytest.approx(1.0) and len(tau) == 8
    assert np.all(np.diff(length) < 0) and length[-1] < 0.8 * length[0]  # about 30 % shorter
    slope = np.diff(pi) / np.diff(t)
    assert slope == pytest.approx(0.5 * (length[1:] + length[:-1]), rel=2e-3)  # the trapezoid's error


def test_a_force_of_magnitude_zero_gives_the_model_without_forces_exactly(tmp_path):
    base = scene(COARSE_2D, "output.xdmf=false")
    zero = scene(COARSE_2D, "output.xdmf=false", "forces.apical_tension.profile=gaussian",
                 "forces.lateral_stress.region=all", "forces.basal_tension.rate=3")
    sim = Simulation(zero, MPI.COMM_SELF)
    assert sim.forces.energy(None, None, None, None) is None and sim.forces.output_fields() == []
    sim.destroy()
    rows = [run(sc, tmp_path / name, MPI.COMM_SELF).rows for name, sc in (("base", base), ("zero", zero))]
    assert len(rows[0]) == len(rows[1]) == 3
    for a, b in zip(*rows):
        for key in ("h", "g", "yolk_pressure", "min_det_F", "residual", "newton_iterations"):
            assert a[key] == b[key], key


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
def test_the_shape_depends_on_the_forces_over_E_only(base, tmp_path):
    forces = {"apical_tension": 20000.0, "lateral_stress": 1000.0}
    rows = []
    for k, E in enumerate((1000.0, 4000.0)):
        s = E / 1000.0
        sc = scene(base, *STRAINS_OFF, "vitelline.enabled=true", "output.xdmf=false", f"material.E={E}",
                   f"material.basal_tension={500 * s}", f"forces.basal_tension.magnitude={-300 * s}",
                   *(f"forces.{n}.magnitude={v * s}" for n, v in forces.items()))
        rows.append(run(sc, tmp_path / str(k), MPI.COMM_SELF).rows)
    assert rows[0][-1]["h"] > 1.0
    for a, b in zip(*rows, strict=True):
        assert a["apical_tension"] * 4 == pytest.approx(b["apical_tension"])
        for key in ("h", "g", "min_det_F", "yolk_volume"):
            assert b[key] == pytest.approx(a[key], rel=1e-9, abs=1e-9), key
        assert b["yolk_pressure"] == pytest.approx(4 * a["yolk_pressure"], rel=1e-8)  # stresses scale with E


@pytest.mark.mpi
def test_ranks_agree_with_an_apical_tension(tmp_path_factory):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel run with serial ones: run under mpirun -n 2")
    sc = scene(COARSE_2D, *STRAINS_OFF, "vitelline.enabled=true", "output.xdmf=false",
               "forces.apical_tension.magnitude=20000", "forces.apical_tension.profile=sigmoid")
    world = MPI.COMM_WORLD
    folder = world.bcast(str(tmp_path_factory.mktemp("world")) if world.rank == 0 else None, root=0)
    parallel = run(sc, folder, world).rows
    serial = run(sc, tmp_path_factory.mktemp(f"self{world.rank}"), MPI.COMM_SELF).rows
    assert len(parallel) == len(serial) == 3 and parallel[-1]["h"] > 1.0
    for p, s in zip(parallel, serial):
        for key in ("h", "g", "yolk_pressure", "min_det_F", "newton_iterations"):
            assert p[key] == pytest.approx(s[key], rel=1e-8, abs=1e-10), key


def test_quarter_and_half_bodies_agree_under_forces(tmp_path):
    """The mirror planes' facets carry no tension: the quarter body is the half body's half."""
    rows = {}
    for sym in ("quarter", "half"):
        sc = scene(COARSE_3D, *STRAINS_OFF, "output.xdmf=false", f"geometry.symmetry={sym}",
                   "forces.apical_tension.magnitude=20000", "forces.lateral_stress.magnitude=1000")
        rows[sym] = run(sc, tmp_path / sym, MPI.COMM_SELF).rows
    assert rows["half"][-1]["yolk_pressure"] > 5.0 and rows["half"][-1]["min_det_F"] < 0.7  # the forces act
    for q, h in zip(rows["quarter"], rows["half"], strict=True):
        for key in ("yolk_volume_error", "yolk_pressure", "min_det_F", "min_det_Fe"):
            assert q[key] == pytest.approx(h[key], rel=1e-7, abs=1e-8), key


def test_the_forces_schema_refuses_what_has_no_energy_minimum_and_keys_without_meaning():
    def error(*keys):
        with pytest.raises(ConfigError) as err:
            load_scene(None, list(keys))
        return str(err.value)

    assert "contractile force is >= 0" in error("forces.apical_tension.magnitude=-1")
    assert "contractile force is >= 0" in error("forces.lateral_stress.magnitude=-1")
    msg = error("material.basal_tension=100", "forces.basal_tension.magnitude=-150")
    assert msg.startswith("forces.basal_tension.magnitude:") and "below zero" in msg
    load_scene(None, ["material.basal_tension=100", "forces.basal_tension.magnitude=-100"])  # to zero: allowed
    msg = error("material.basal_tension=100", "forces.basal_tension.magnitude=-60", "forces.basal_tension.profile=table",
                "forces.basal_tension.table=[[0, 2], [50, 0]]")
    assert "largest factor 2" in msg
    assert error("geometry.dimension=2", "forces.apical_tension.magnitude=5",
                 "forces.apical_tension.axial_to=0.6").startswith("forces.apical_tension: a 2D ring has no axis")
    # an off-centre extent of an acting force makes z = 0 no mirror plane
    sc = load_scene(None, ["forces.apical_tension.magnitude=5", "forces.apical_tension.axial_to=0.6"])
    assert sc.geometry.symmetry == "half" and "forces.apical_tension" in sc.body_reason
    assert load_scene(None, ["forces.apical_tension.axial_to=0.6"]).geometry.symmetry == "quarter"  # not acting


@pytest.mark.slow
def test_the_shipped_force_driven_scene_gives_its_documented_furrow(tmp_path):
    """configs/force_2d.yaml: an open furrow h 18.4 um, g 101.1 um at tau 1 (docs/guide/scenes.md)."""
    res = run(load_scene("configs/force_2d.yaml", ["output.xdmf=false"]), tmp_path, MPI.COMM_SELF)
    assert res.ok, res.reason
    last = res.rows[-1]
    assert last["tau"] == pytest.approx(1.0) and last["apical_tension"] == pytest.approx(30000.0)
    assert last["h"] == pytest.approx(18.45, abs=0.05) and last["g"] == pytest.approx(101.1, abs=0.1)
    assert last["furrow_closed"] == 0.0 and last["omega_ac"] == last["omega_el"] == 0.0


@pytest.mark.slow
def test_a_fold_under_a_graded_tension_names_the_tension_it_folded_at(tmp_path):
    """The reason of a run stopped at a located node fold says the forces at the refused step
    (it said 'apical_tension = nan Pa um': the refused step's row had no force columns)."""
    sc = load_scene("configs/force_2d.yaml", ["load.steps=20", "forces.apical_tension.profile=gaussian",
                                               "forces.apical_tension.width=20", "forces.apical_tension.magnitude=301302"])
    res = run(sc, tmp_path / "run", MPI.COMM_SELF)
    assert res.stopped, res.reason
    reached = float(res.reason.split("apical_tension = ")[1].split(" Pa um")[0])
    assert 0 < reached <= 301302 * sc.load.tau_end
