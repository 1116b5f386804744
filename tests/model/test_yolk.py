"""The yolk: its volume functional, the exact and the penalty constraint."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from dolfinx.mesh import entities_to_geometry
from mpi4py import MPI
from petsc4py import PETSc

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.model.geometry import BASAL
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run


def _wobble(x):
    """A smooth displacement that keeps the mirror plane x = 0 in place."""
    return np.stack([0.2 * x[0] * np.sin(x[2] / 40.0), 8.0 * np.cos(x[0] / 30.0) + 0.05 * x[1], 0.1 * x[2]])


def _polyhedral_volume(sim):
    """Cone volume of the deformed basal quads from the origin: the average of the two
    diagonal triangulations equals the bilinear facet's volume exactly."""
    mesh = sim.mesh
    fdim = mesh.topology.dim - 1
    facets = sim.body.facet_tags.find(BASAL)
    facets = facets[facets < mesh.topology.index_map(fdim).size_local]
    nodes = entities_to_geometry(mesh, fdim, facets)
    X = mesh.geometry.x
    d = mesh.geometry.dim
    x = (X + _wobble(X.T).T)[:, :d]
    total = 0.0
    for f in nodes:
        P0 = X[f][:, :d]
        if d == 2:  # a segment: the triangle with the origin, oriented as in the reference
            cross = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
            total += np.sign(cross(P0[0], P0[1])) * 0.5 * cross(x[f[0]], x[f[1]])
            continue
        q = x[f]  # dolfinx quad order: 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1)
        n_ref = np.cross(P0[1] - P0[0], P0[2] - P0[0])
        sign = 1.0 if np.dot(n_ref, P0.mean(axis=0)) > 0 else -1.0
        tet = lambda a, b, c: np.dot(a, np.cross(b, c)) / 6.0  # noqa: E731
        cyc = [q[0], q[1], q[3], q[2]]
        total += sign * 0.5 * (tet(cyc[0], cyc[1], cyc[2]) + tet(cyc[0], cyc[2], cyc[3])
                               + tet(cyc[0], cyc[1], cyc[3]) + tet(cyc[1], cyc[2], cyc[3]))
    return mesh.comm.allreduce(total)


@pytest.mark.mpi
@pytest.mark.parametrize("base, symmetry", [(COARSE_3D, "full"), (COARSE_3D, "half"), (COARSE_2D, "full")])
@pytest.mark.slow
def test_volume_functional_is_the_polyhedral_volume(base, symmetry):
    sim = Simulation(scene(base, f"geometry.symmetry={symmetry}"), MPI.COMM_WORLD)
    d = sim.mesh.geometry.dim
    sim.u.interpolate(lambda x: _wobble(x)[:d])
    V_form = sim.yolk.volume()
    V_poly = _polyhedral_volume(sim)
    assert V_form == pytest.approx(V_poly, rel=1e-12)
    assert abs(V_form - sim.yolk.V0) > 1e-3 * sim.yolk.V0  # the wobble changed the volume
    sim.problem.destroy()


def _free_direction(sim, seed: int):
    """A random nodal displacement that the Dirichlet rows (the symmetry planes) leave free."""
    w = fem.Function(sim.V)
    w.x.array[:] = np.random.default_rng(seed + sim.comm.rank).uniform(-1.0, 1.0, w.x.array.size)
    w.x.scatter_forward()  # the owners' values on the ghosts: one field on every rank
    for bc in sim.problem.bcs:
        bc.set(w.x.array, alpha=0.0)
    return w


def _assembled_border(sim):
    b = fem_petsc.assemble_vector(fem.form(sim.yolk.dvolume_ufl))
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(b, sim.problem.bcs, alpha=0.0)
    return b


@pytest.mark.mpi
@pytest.mark.parametrize("base, extra", [(COARSE_3D, ["geometry.symmetry=quarter"]),
                                         (COARSE_3D, ["geometry.symmetry=full"]),
                                         (COARSE_2D, ["geometry.symmetry=half", "mesh.degree=2"])],
                         ids=["3d-quarter", "3d-full", "2d-half-Q2"])
def test_the_border_and_its_hessian_are_the_volumes_derivatives(base, extra):
    """dV[w] (the flux of w through the basal surface) and its derivative against central
    differences of V and of dV along free directions, at a wobbled state."""
    sim = Simulation(scene(base, *extra), MPI.COMM_WORLD)
    d, u = sim.mesh.geometry.dim, sim.u
    u.interpolate(lambda x: _wobble(x)[:d])
    for bc in sim.problem.bcs:
        bc.set(u.x.array, alpha=0.0)  # an admissible state: the planes' nodes stay on them
    u.x.scatter_forward()
    base_u = u.x.array.copy()
    w = _free_direction(sim, 1)
    eps = 1e-4

    def at(t):
        u.x.array[:] = base_u + t * w.x.array
        u.x.scatter_forward()

    at(eps)
    V_plus, B_plus = sim.yolk.volume(), _assembled_border(sim)
    at(-eps)
    V_minus, B_minus = sim.yolk.volume(), _assembled_border(sim)
    at(0.0)
    B = _assembled_border(sim)
    H = fem_petsc.assemble_matrix(fem.form(ufl.derivative(sim.yolk.dvolume_ufl, u)), bcs=sim.problem.bcs)
    H.assemble()
    slope = B.dot(w.x.petsc_vec)
    assert abs(slope) > 1e-3 * abs(sim.yolk.V0) / 100  # the direction changes the volume
    assert slope == pytest.approx((V_plus - V_minus) / (2 * eps), rel=1e-8)
    Hw, fd = B.duplicate(), B_plus.copy()
    H.mult(w.x.petsc_vec, Hw)
    fd.axpy(-1.0, B_minus)
    fd.scale(1.0 / (2 * eps))
    fem_petsc.set_bc(Hw, sim.problem.bcs, alpha=0.0)  # the Dirichlet rows' diagonal is not the volume's
    fd.axpy(-1.0, Hw)
    assert fd.norm() < 1e-8 * Hw.norm()
    assert Hw.norm() > 0
    for obj in (H, Hw, fd, B, B_plus, B_minus):
        obj.destroy()
    sim.problem.destroy()


@pytest.mark.slow
def test_lagrange_holds_the_volume_exactly(tmp_path):
    res = run(scene(COARSE_3D, "geometry.symmetry=quarter", "yolk.method=lagrange", "yolk.volume_fraction=0.025"),
              tmp_path, MPI.COMM_WORLD)
    assert res.ok
    target = res.rows[0]["yolk_volume_target"]
    for row in res.rows:
        assert abs(row["yolk_volume_error"]) < 1e-10
        assert row["yolk_volume"] == pytest.approx(target, rel=1e-10)
        assert row["yolk_volume_target"] == target


@pytest.mark.slow
def test_penalty_error_falls_as_the_factor_grows(tmp_path):
    errors, pressures = [], []
    for factor in (10.0, 100.0, 1000.0):
        res = run(scene(COARSE_2D, "yolk.method=penalty", f"yolk.penalty={factor}"), tmp_path / f"p{factor}",
                  MPI.COMM_WORLD)
        assert res.ok
        row = res.rows[-1]
        errors.append(abs(row["yolk_volume_error"]))
        # p_y = p (V_t - V) with p = factor E / V0
        V0 = row["yolk_volume_target"]
        expected = factor * 1000.0 / V0 * (row["yolk_volume_target"] - row["yolk_volume"])
        assert row["yolk_pressure"] == pytest.approx(expected, rel=1e-6)
        pressures.append(row["yolk_pressure"])
    assert errors[0] > 5 * errors[1] > 25 * errors[2] > 0
    lag = run(scene(COARSE_2D, "yolk.method=lagrange"), tmp_path / "lag", MPI.COMM_WORLD).rows[-1]
    assert pressures[-1] == pytest.approx(lag["yolk_pressure"], rel=2e-2)  # the penalty tends to the multiplier
