"""The bordered Newton system: one facet pass for the residual and the border, the block elimination."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI
from petsc4py import PETSc

from conftest import COARSE_3D, scene
from vfurrow_fenicsx.model.simulation import Simulation


def _bent(x):
    """A smooth displacement that keeps the mirror planes x = 0 and z = 0 in place."""
    return np.stack([0.3 * x[0] * np.cos(x[1] / 50.0), 4.0 * np.sin(x[0] / 40.0) ** 2 + 0.02 * x[1],
                     0.1 * x[2] * np.cos(x[0] / 60.0)])


def _linearised(method):
    """A quarter-body simulation at a nonzero displacement, pressure and load (no membrane)."""
    sim = Simulation(scene(COARSE_3D, "geometry.symmetry=quarter", "vitelline.enabled=false",
                           f"yolk.method={method}"), MPI.COMM_WORLD)
    sim.apply_tau(0.3)
    sim.u.interpolate(_bent)
    sim.yolk.multiplier.value = 0.7
    p = sim.problem
    p.read_fields(p.x)
    return sim, p


@pytest.mark.mpi
@pytest.mark.parametrize("method", ["lagrange", "penalty"])
@pytest.mark.slow
def test_residual_and_border_come_from_one_facet_pass(method):
    """R = R|_(pi=0) + pi B, assembled once, is the full residual form (yolk term included),
    and B is the border form: the Jacobian may reuse the borders of the residual."""
    sim, p = _linearised(method)
    p.snes_residual(p.snes, p.x, p.F)
    assert set(p.F_form.integral_types) == {fem.IntegralType.cell}  # the facet term left the form

    v = ufl.TestFunction(sim.V)
    qdeg = sim.scene.mesh.quadrature_degree or 2 * sim.scene.mesh.degree
    dx = ufl.Measure("dx", domain=sim.mesh, metadata={"quadrature_degree": qdeg})
    energy = sim.active.det() * sim.material.strain_energy(sim.Fe) * dx
    full = fem.form(ufl.derivative(energy, sim.u, v) + sim.yolk.residual_term())
    ref = fem_petsc.assemble_vector(full)
    ref.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(ref, p.bcs, x0=sim.u.x.petsc_vec, alpha=-1.0)
    border = fem_petsc.assemble_vector(sim.yolk.border_form)
    border.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem_petsc.set_bc(border, p.bcs, alpha=0.0)
    assert (p.b_u - ref).norm() <= 1e-13 * ref.norm()
    assert (p.borders[0] - border).norm() <= 1e-13 * border.norm()
    # the Jacobian at the same point keeps these borders (it does not reassemble them)
    p.snes_jacobian(p.snes, p.x, p.J, p.J)
    assert (p.borders[0] - border).norm() <= 1e-13 * border.norm()
    for vec in (ref, border):
        vec.destroy()
    p.destroy()


@pytest.mark.mpi
@pytest.mark.slow
def test_bordered_update_solves_the_bordered_system():
    """The block elimination (one back-solve with K for r, one per border, cached per
    Jacobian) gives the update dx with J dx = F, and again from the cached K^-1 B."""
    sim, p = _linearised("lagrange")
    p.snes_residual(p.snes, p.x, p.F)
    p.snes_jacobian(p.snes, p.x, p.J, p.J)
    pc = p.snes.getKSP().getPC()
    dx, check = p.x.duplicate(), p.x.duplicate()
    for _ in range(2):  # the second apply reuses K^-1 B
        pc.getPythonContext().apply(pc, p.F, dx)
        p.J.mult(dx, check)
        assert dx.norm() > 0
        assert (check - p.F).norm() <= 1e-9 * p.F.norm()
    for vec in (dx, check):
        vec.destroy()
    p.destroy()


def test_snes_reasons_in_words():
    from vfurrow_fenicsx.solver.errors import ACTIVE_SET_UNSETTLED, reason_text

    assert reason_text(-4).startswith("SNES reason -4: a NaN or Inf in the residual")
    assert reason_text(-5) == "SNES reason -5: no convergence within snes_max_it iterations"
    assert reason_text(ACTIVE_SET_UNSETTLED) == "SNES reason -200: the contact active set did not settle"
    assert reason_text(-99) == "SNES reason -99"
