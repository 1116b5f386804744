"""The yolk: its volume functional, the exact and the penalty constraint."""

import numpy as np
import pytest
from dolfinx.mesh import entities_to_geometry
from mpi4py import MPI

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
