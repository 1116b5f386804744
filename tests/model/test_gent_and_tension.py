"""The crease's two remedies (issue 22, part 2): the Gent solid (model/material.py) and the basal
cortex's tension (model/tension.py). The Gent energy against its closed form, its
Neo-Hookean limit, its plane-strain out-of-plane stress against the 3D stress, its stiffening;
a basal tension on a passive ring against the Lame solution of a thick ring with the Laplace
traction gamma / a on its inner face."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from mpi4py import MPI

from conftest import passive_ring_radius, written_crossings
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.material import Gent, NeoHookean

MU, LMBDA = NeoHookean.lame(1.0, 0.3)
F2 = np.array([[1.2, 0.1], [-0.05, 0.85]])


def _value(expr, d=2):
    """A constant UFL expression's value (its integral over the unit square or cube)."""
    comm = MPI.COMM_WORLD
    mesh = (dmesh.create_unit_square(comm, 1, 1) if d == 2 else dmesh.create_unit_cube(comm, 1, 1, 1))
    return comm.allreduce(fem.assemble_scalar(fem.form(expr * ufl.dx(domain=mesh, metadata={"quadrature_degree": 0}))))


def _distortion(F):
    """The Neo-Hookean's distortional measure x = I1 - 3 - 2 ln J (plane strain)."""
    return np.sum(F * F) + 3 - len(F) - 3 - 2 * np.log(np.linalg.det(F))


def _gent_energy(F, jm):
    return -MU * jm / 2 * np.log(1 - _distortion(F) / jm) + LMBDA / 2 * np.log(np.linalg.det(F)) ** 2


def test_the_gent_energy_is_its_closed_form_and_tends_to_the_neo_hookean():
    F = ufl.as_matrix(F2.tolist())
    for jm in (0.5, 2.0):
        assert _value(Gent(MU, LMBDA, jm).strain_energy(F)) == pytest.approx(_gent_energy(F2, jm), rel=1e-13)
    neo = _value(NeoHookean(MU, LMBDA).strain_energy(F))
    # -Jm/2 ln(1 - x/Jm) = x/2 + x^2/(4 Jm) + ...: the Neo-Hookean with a correction of order 1/Jm
    x = _distortion(F2)
    for jm in (1e3, 1e6):
        assert _value(Gent(MU, LMBDA, jm).strain_energy(F)) - neo == pytest.approx(MU * x**2 / (4 * jm), rel=1e-2)


@pytest.mark.parametrize("material", [NeoHookean(MU, LMBDA), Gent(MU, LMBDA, 0.8)], ids=["neo_hookean", "gent"])
def test_the_plane_strain_out_of_plane_stress_is_that_of_the_3d_solid(material):
    F3 = np.eye(3)
    F3[:2, :2] = F2
    szz_3d = _value(material.cauchy_stress(ufl.as_matrix(F3.tolist()))[2, 2], 3)
    assert _value(material.cauchy_zz(ufl.as_matrix(F2.tolist()))) == pytest.approx(szz_3d, rel=1e-12)
    sigma_3d = [[_value(material.cauchy_stress(ufl.as_matrix(F3.tolist()))[i, j], 3) for j in range(2)] for i in range(2)]
    sigma_2d = [[_value(material.cauchy_stress(ufl.as_matrix(F2.tolist()))[i, j]) for j in range(2)] for i in range(2)]
    assert np.allclose(sigma_2d, sigma_3d, rtol=1e-12, atol=1e-14)


def test_a_gent_solid_stiffens_as_it_strains():
    def stress(material, stretch):  # the in-plane stress of a plane-strain stretch along x
        return _value(material.cauchy_stress(ufl.as_matrix([[stretch, 0.0], [0.0, 1.0]]))[0, 0])
    gent, neo = Gent(MU, LMBDA, 0.5), NeoHookean(MU, LMBDA)
    # the same small-strain limit: x is of second order in the strain
    assert stress(gent, 1.001) == pytest.approx(stress(neo, 1.001), rel=1e-5)
    # x = 0.44 at a stretch of 1.5 (the limit 0.5): the distortional part is 8.2 times the
    # Neo-Hookean's, the stress 5.8 times
    assert stress(gent, 1.5) == pytest.approx(5.84 * stress(neo, 1.5), rel=1e-2)


def _basal_radius(gamma: float) -> tuple[float, float, float]:
    """The mean basal radius of a passive 2D ring under a basal tension gamma, and its a, b."""
    return passive_ring_radius("basal", "load.tau_end=0.1", f"material.basal_tension={gamma}")


def test_a_basal_tension_pulls_a_passive_ring_in_as_the_lame_solution_says():
    E, gamma = 1000.0, 5.0  # gamma / (E T) = 1.6e-4: the linear regime
    r0, a, b = _basal_radius(0.0)
    assert r0 == pytest.approx(a, rel=1e-5)  # no tension, no activation: the reference ring
    r, _, _ = _basal_radius(gamma)
    mu, lmbda = MU * E, LMBDA * E
    # u = A r + B / r, plane strain, sigma_rr(a) = gamma / a (the Laplace traction), sigma_rr(b) = 0
    u_a = -gamma * a**2 / (2 * (lmbda + mu) * (b**2 - a**2)) - gamma * b**2 / (2 * mu * (b**2 - a**2))
    assert r - r0 == pytest.approx(u_a, rel=2e-3)


# Q2 with 4 layers at size 6 creases at tau 0.94 (tests/model/test_sections.py); 0.03 E T of basal
# tension or a Gent solid with jm 0.3 carry it past (bench/thickness/README.md: remedies)
LAYERED = ["preset=paper", "mesh.size=6", "mesh.degree=2", "mesh.layers=4", "geometry.border_width=8",
           "active.wedge=exponential", "load.tau_end=1.3", "load.steps=5"]


@pytest.mark.mpi
@pytest.mark.parametrize("remedy", [["material.basal_tension=960"], ["material.model=gent", "material.jm=0.3"]],
                         ids=["basal_tension", "gent"])
def test_a_layered_ring_goes_past_its_former_crease_without_crossing_itself(shared_path, remedy):
    from vfurrow_fenicsx.runs.runner import run

    world = MPI.COMM_WORLD
    folder = shared_path
    res = run(load_scene("configs/cross_section_2d.yaml", [*LAYERED, *remedy]), folder, world)
    assert res.ok, res.reason
    assert res.rows[-1]["tau"] == pytest.approx(1.3) and res.rows[-1]["h"] > 15.0
    assert all(r["basal_kink"] < 120 for r in res.rows)  # turned, not creased
    if world.rank == 0:  # from the written fields, every step, the mirror image included
        assert written_crossings(folder, "basal", True) == [0] * len(res.rows)


@pytest.mark.slow
def test_the_shipped_continuum_scene_runs_to_tau_1_9_without_a_crease(tmp_path):
    """configs/continuum_2d.yaml: the converged preset with the basal cortex (h 28.98 um, g 90.7 um
    at tau 1.9, docs/accuracy.md section 4b), neither surface crossing itself."""
    from vfurrow_fenicsx.runs.runner import run

    res = run(load_scene("configs/continuum_2d.yaml"), tmp_path, MPI.COMM_SELF)
    assert res.ok, res.reason
    last = res.rows[-1]
    assert last["tau"] == pytest.approx(1.9)
    assert last["h"] == pytest.approx(28.98, rel=2e-3) and last["g"] == pytest.approx(90.7, rel=2e-3)
    assert last["basal_kink"] < 120 and last["basal_crossings"] == 0 and last["apical_crossings"] == 0
    assert written_crossings(tmp_path, "basal", True) == [0] * len(res.rows)
