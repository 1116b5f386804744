"""Cells that keep their volume (issue 24, part 2): the volumetric energy on a reduced rule
(``material.volumetric: reduced``, model/simulation.py). A thick ring pulled in by a basal
tension at nu = 0.4999 against the Lame solution (incompressible: u = B / r), which the full rule
locks out of and the reduced one converges to at second order, and in 3D a pressurised thick
sphere (scripts/lame_sphere.py) the same way; the split energy equals the whole; the Newton matrix
stays a Hessian and matches finite differences, in 2D and 3D; Newton carries the reduced rule's
pressure, and the 3D Q2 reference at nu = 0.499 converges its first step."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import ufl
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, jacobian_mismatch, matrix_asymmetry, passive_ring_radius, scene
from vfurrow_fenicsx.model.material import Gent, NeoHookean
from vfurrow_fenicsx.model.simulation import Simulation

E, GAMMA = 1000.0, 5.0  # gamma / (E T) = 1.6e-4: the linear regime
_spec = importlib.util.spec_from_file_location("lame_sphere", Path(__file__).parents[2] / "scripts" / "lame_sphere.py")
lame_sphere = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lame_sphere)


def _lame_error(nu: float, volumetric: str, degree: int, size: float, layers: int) -> float:
    """The relative error of a passive ring's basal displacement under the basal tension GAMMA
    against the Lame solution of a thick ring with the Laplace traction GAMMA / a on its inner face."""
    setting = [f"mesh.degree={degree}", f"mesh.size={size}", f"mesh.layers={layers}", f"material.nu={nu}",
               f"material.volumetric={volumetric}", "load.tau_end=0.1"]
    r0, a, b = passive_ring_radius("basal", *setting)
    r, _, _ = passive_ring_radius("basal", *setting, f"material.basal_tension={GAMMA}")
    mu, lmbda = np.array(NeoHookean.lame(1.0, nu)) * E
    u_a = -GAMMA * a**2 / (2 * (lmbda + mu) * (b**2 - a**2)) - GAMMA * b**2 / (2 * mu * (b**2 - a**2))
    return (r - r0) / u_a - 1


def test_the_full_rule_locks_a_nearly_incompressible_ring_and_the_reduced_one_converges_at_second_order():
    levels = [(12, 1), (6, 2), (3, 4)]  # the element halved round the ring and through it
    full = [_lame_error(0.4999, "full", 1, size, layers) for size, layers in levels]
    reduced = [_lame_error(0.4999, "reduced", 1, size, layers) for size, layers in levels]
    # locked: 1 to 15 % of the displacement, whatever the mesh (-0.987, -0.956, -0.847)
    assert all(e < -0.8 for e in full)
    # unlocked: -3.0, -0.86, -0.23 %, the observed order about 1.9
    assert abs(reduced[0]) < 0.035
    orders = np.log2(np.abs(reduced[:-1]) / np.abs(reduced[1:]))
    assert np.all(orders > 1.7), orders
    # Q2: one layer locks by 69 %, unlocked within 0.11 % (the nonlinear regime's 1e-4 beyond)
    assert _lame_error(0.4999, "full", 2, 12, 1) < -0.6
    assert abs(_lame_error(0.4999, "reduced", 2, 12, 1)) < 1.5e-3


def test_the_full_rule_locks_a_nearly_incompressible_sphere_and_the_reduced_one_converges_at_second_order():
    """3D, no plane strain: an octant of the pressurised shell 60 <= r <= 90 um at nu = 0.4999, the
    cell halved round the sphere and through the wall (scripts/lame_sphere.md goes one level further)."""
    levels = [(3, 1), (6, 2), (12, 4)]
    full = [lame_sphere.lame_error(0.4999, "full", 1, n, layers) for n, layers in levels[:2]]
    reduced = [lame_sphere.lame_error(0.4999, "reduced", 1, n, layers) for n, layers in levels]
    # locked: 0.5 and 1.8 % of the displacement
    assert all(e < -0.95 for e in full), full
    # unlocked: -11.5, -3.2, -0.82 % (the faceted sphere's error too), the observed order 1.8 to 2
    assert -0.13 < reduced[0] < 0
    orders = np.log2(np.abs(reduced[:-1]) / np.abs(reduced[1:]))
    assert np.all(orders > 1.7), orders
    # Q2, one layer of 27 cells: locked by 89 %, unlocked within 0.84 %
    assert lame_sphere.lame_error(0.4999, "full", 2, 3, 1) < -0.85
    assert abs(lame_sphere.lame_error(0.4999, "reduced", 2, 3, 1)) < 0.01


def test_a_compressible_ring_is_unchanged_in_the_limit_of_refinement():
    """At nu = 0.3 the rule is a discretisation choice: both converge to the same Lame solution."""
    full, reduced = (_lame_error(0.3, v, 2, 6, 2) for v in ("full", "reduced"))
    assert abs(full) < 5e-4 and abs(reduced) < 5e-4


@pytest.mark.parametrize("material", [NeoHookean(0.4, 1.2), Gent(0.4, 1.2, 0.7)], ids=["neo_hookean", "gent"])
def test_the_energy_is_its_distortional_and_volumetric_parts(material):
    from dolfinx import fem
    from dolfinx import mesh as dmesh

    msh = dmesh.create_unit_square(MPI.COMM_WORLD, 1, 1)
    Fe = ufl.as_matrix([[1.2, 0.1], [-0.05, 0.85]])
    dx = ufl.dx(domain=msh, metadata={"quadrature_degree": 0})
    whole, parts = (MPI.COMM_WORLD.allreduce(fem.assemble_scalar(fem.form(e * dx))) for e in (
        material.strain_energy(Fe), material.distortional_energy(Fe) + material.volumetric_energy(Fe)))
    lnJ = np.log(np.linalg.det([[1.2, 0.1], [-0.05, 0.85]]))
    volumetric = MPI.COMM_WORLD.allreduce(fem.assemble_scalar(fem.form(material.volumetric_energy(Fe) * dx)))
    assert whole == pytest.approx(parts, rel=1e-14)
    assert volumetric == pytest.approx(1.2 / 2 * lnJ**2, rel=1e-14)


@pytest.mark.parametrize("base", [COARSE_2D, COARSE_3D], ids=["2d", "3d"])
def test_the_reduced_rule_keeps_the_newton_matrix_the_hessian(base):
    """Symmetric, and the derivative of the residual (finite differences), at a deformed state
    with the yolk's multiplier, at nu = 0.499."""
    sc = scene(base, "material.volumetric=reduced", "material.nu=0.499", "yolk.enabled=true")
    sim = Simulation(sc, MPI.COMM_SELF)
    assert sim.stepper().run() == pytest.approx(sc.load.tau_end)
    p = sim.problem
    p.snes_residual(None, p.x, p.F)
    p.snes_jacobian(None, p.x, p.J, p.J)
    assert matrix_asymmetry(p.K) < 1e-13
    a = np.random.default_rng(3).normal(size=p.x.getLocalSize())
    a[p.n_owned:] = 0.0  # the yolk's multiplier
    mismatch, scale = jacobian_mismatch(p, a, 1e-7)
    assert mismatch < 1e-6 * scale, (mismatch, scale)
    sim.destroy()


def test_cells_and_yolk_that_keep_their_volume_cannot_invaginate_inside_a_tight_membrane():
    """2D: the apical curve encloses the tissue and the yolk, of constant area when det F = 1 and
    the yolk is exact, and starts on the vitelline circle of that area, which it cannot cross: it
    stays the circle. Without the membrane the same apical tension makes a furrow at every nu."""
    from vfurrow_fenicsx.config import load_scene

    def furthest_in(nu, *overrides):
        """How far the apical surface has moved in from its circle at the end (um)."""
        sc = load_scene("configs/force_2d.yaml", ["preset=paper", "mesh.size=12", "load.tau_end=0.4",
                                                  "load.steps=4", f"material.nu={nu}", "material.volumetric=reduced",
                                                  *overrides])
        sim = Simulation(sc, MPI.COMM_SELF)
        assert sim.stepper().run() == pytest.approx(0.4)
        x = sim.apical.X[:, :2] + sim.apical.displacement()[:, :2]
        inward = sc.geometry.diameter / 2 - np.hypot(*x.T).min()
        sim.destroy()
        return inward

    assert furthest_in(0.4999) < 1e-6  # the circle, to round-off (the null-space membrane): 1e-14
    assert furthest_in(0.3) > 5.0  # compressible: the same tension makes a furrow
    assert furthest_in(0.4999, "vitelline.enabled=false") > 5.0


def test_newton_carries_the_reduced_rules_pressure_where_the_condensed_one_inverts_cells():
    """3D Q2 at nu = 0.499 (the alpha = 4 body without its membrane), one load step from u = 0 to
    tau 0.02: Newton with the pressure linearised from iterate to iterate (model/pressure.py) converges
    in 5 iterations; with the matrix of lambda ln Je at each iterate (the condensed energy's Hessian)
    its second iterate inverts cells (NaN). The residual is the same; at convergence p = lambda ln Je."""
    from dolfinx import fem

    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.model.material import elastic_energy_parts

    def first_step(carried: bool):
        sc = load_scene("configs/alpha4.yaml", ["mesh.size=30", "mesh.degree=2", "material.nu=0.499",
                                                "material.volumetric=reduced", "vitelline.enabled=false"])
        sim = Simulation(sc, MPI.COMM_WORLD)
        p = sim.problem
        if not carried:  # the condensed energy's own Hessian in place of the carried pressure's
            dx = ufl.Measure("dx", domain=sim.mesh, metadata={"quadrature_degree": 4})
            _, volumetric = elastic_energy_parts(sim.material, sim.Fe, sim.active.det(), dx, 2, "reduced")
            v, du = ufl.TestFunction(sim.V), ufl.TrialFunction(sim.V)
            p.J_forms[1] = fem.form(ufl.derivative(ufl.derivative(volumetric, sim.u, v), sim.u, du))
            p.states = []
        sim.apply_tau(0.02)
        record = p.solve()
        gap = None
        if carried and record.converged:
            at_state = fem.Function(sim.pressure.Q)
            at_state.interpolate(fem.Expression(sim.material.lmbda * ufl.ln(ufl.det(sim.Fe)),
                                                sim.pressure.Q.element.interpolation_points))
            gap = np.abs(sim.pressure.p.x.array - at_state.x.array).max() / np.abs(at_state.x.array).max()
        sim.destroy()
        return record, gap

    carried, gap = first_step(True)
    assert carried.converged and carried.iterations <= 6, carried
    assert gap < 1e-6
    condensed, _ = first_step(False)
    assert condensed.reason == -4, condensed  # a NaN: an inverted iterate
