"""Shared helpers: coarse scenes that run in seconds; checks that a figure is ready for a talk; a
matrix's asymmetry; a passive ring's radius under a load (the Lame checks)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.image import imread
from mpi4py import MPI

import vfurrow_fenicsx.solver  # noqa: F401 - the gate: dolfinx_solver ahead of the dolfinx the tests import
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation

# the paper's discretisation (the schema's own keys: 19 steps unless set, the null-space membrane),
# coarse; the default preset's penalty membrane is tested where a test names it
COARSE_3D = ["preset=paper", "geometry.dimension=3", "mesh.size=30", "load.tau_end=0.4", "load.steps=2"]
COARSE_2D = ["preset=paper", "geometry.dimension=2", "mesh.size=12", "load.tau_end=0.6", "load.steps=3"]


def scene(base: list[str], *overrides: str):
    return load_scene(None, [*base, *overrides])


def pytest_configure(config):
    """Under mpirun every rank is its own pytest: give each its own temporary root."""
    import tempfile
    from pathlib import Path

    from mpi4py import MPI

    world = MPI.COMM_WORLD
    if world.size > 1 and not config.option.basetemp:
        # one fresh folder per run, made by rank 0: a fixed name was shared (and wiped) by concurrent runs
        root = tempfile.mkdtemp(prefix="pytest-vfurrow-") if world.rank == 0 else None
        config.option.basetemp = str(Path(world.bcast(root, root=0)) / f"rank{world.rank}")


@pytest.fixture
def shared_path(tmp_path_factory):
    """A temporary folder that every rank of COMM_WORLD writes to (rank 0's), for collective output."""
    from pathlib import Path

    from mpi4py import MPI

    world = MPI.COMM_WORLD
    folder = str(tmp_path_factory.mktemp("shared")) if world.rank == 0 else None
    return Path(world.bcast(folder, root=0))


@pytest.fixture
def saved(monkeypatch) -> dict[str, Figure]:
    """PNG file name -> the Figure saved there, for every PNG saved while the test runs."""
    figures: dict[str, Figure] = {}
    savefig = Figure.savefig

    def record(fig, fname, *args, **kwargs):
        if str(fname).endswith(".png"):
            figures[Path(fname).name] = fig
        return savefig(fig, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    return figures


def assert_talk_ready(fig: Figure, png: Path, min_pixels: int = 400, min_bytes: int = 20_000) -> None:
    """The PNG is written, at least ``min_pixels`` on its short side, not blank, and the figure's tight
    bounding box (every title, label, legend and colourbar) lies inside its canvas."""
    assert png.is_file() and png.stat().st_size > min_bytes, png
    image = imread(png)
    assert image.ndim == 3 and min(image.shape[:2]) >= min_pixels, (png.name, image.shape)
    rgb = image[..., :3].reshape(-1, 3)
    drawn = np.abs(rgb - rgb[0]).sum(axis=1) > 0.05  # pixels off the background (the corner's colour)
    assert drawn.mean() > 0.03, f"{png.name}: only {100 * drawn.mean():.1f} % of the pixels drawn"
    box = fig.get_tightbbox(fig.canvas.get_renderer())  # inches
    width, height = fig.get_size_inches()
    tol = 0.02
    assert box.x0 >= -tol and box.y0 >= -tol and box.x1 <= width + tol and box.y1 <= height + tol, (
        f"{png.name}: labels leave the canvas: {box.bounds} in a {width:g} x {height:g} in figure")


def jacobian_mismatch(problem, direction: np.ndarray, eps: float) -> tuple[float, float]:
    """At the problem's current state: the largest gap between J dx and the central difference of
    the residual along ``direction`` (its Dirichlet rows zeroed), and the scale |J dx|_max."""
    x = problem.x
    a = direction.copy()
    for bc in problem.bcs:
        dofs = bc.dof_indices()[0]
        a[dofs[dofs < problem.n_owned]] = 0.0
    dx = x.duplicate()
    dx.setArray(a)
    Jdx = x.duplicate()
    problem.J.mult(dx, Jdx)
    plus, minus = x.copy(), x.copy()
    plus.axpy(eps, dx)
    minus.axpy(-eps, dx)
    Fp, Fm = x.duplicate(), x.duplicate()
    problem.snes_residual(None, plus, Fp)
    problem.snes_residual(None, minus, Fm)
    fd = (Fp.getArray() - Fm.getArray()) / (2 * eps)
    return float(np.max(np.abs(fd - Jdx.getArray()))), float(np.max(np.abs(Jdx.getArray())))


def matrix_asymmetry(K) -> float:
    """|K^T - K| / |K| (Frobenius) of an assembled PETSc matrix."""
    T = K.copy()
    T.transpose()
    T.axpy(-1.0, K)
    ratio = T.norm() / K.norm()
    T.destroy()
    return ratio


# a passive 2D ring (no mesoderm, no yolk) of two Q2 layers, loaded in one step
PASSIVE_RING = ["preset=paper", "mesh.degree=2", "mesh.layers=2", "mesh.size=12", "active.ectoderm=false",
                "yolk.enabled=false", "load.steps=1"]


def passive_ring_radius(surface: str, *overrides: str) -> tuple[float, float, float]:
    """The mean current radius of the ``surface`` ("apical" or "basal") of PASSIVE_RING with
    ``overrides``, solved at its load.tau_end, and the ring's inner and outer radii a, b."""
    sc = load_scene("configs/no_mesoderm_2d.yaml", [*PASSIVE_RING, *overrides])
    sim = Simulation(sc, MPI.COMM_WORLD)
    try:
        sim.apply_tau(sc.load.tau_end)
        assert sim.solve_step().converged
        probe = sim.apical if surface == "apical" else sim.basal
        x = probe.X[:, :2] + probe.displacement()[:, :2]
        b = sc.geometry.diameter / 2
        return float(np.mean(np.hypot(*x.T))), b - sc.geometry.thickness, b
    finally:
        sim.destroy()


def written_crossings(folder, surface: str, mirror: bool) -> list[int]:
    """For every written step of a run folder: how many pairs of segments of ``surface``'s section
    cross, on the closed curve (``mirror``: a half body's image added). From the files, not from
    the contact's own state."""
    from vfurrow_fenicsx.model.sections import closed_order, segment_crossings
    from vfurrow_fenicsx.results import read_run

    written = read_run(folder)
    counts = []
    for i in range(len(written.solution.times())):
        x = closed_order(written.section(surface, i), mirror).x[:, :2]
        closed = np.vstack([x, x[:1]])
        counts.append(segment_crossings(closed[:-1], closed[1:]))
    return counts


def solve_with_term(term, options: dict):
    """One ``EquilibriumProblem.solve`` of a linear problem on the unit square (Q1 vectors: the
    energy |grad u|^2 / 2 + |u|^2 / 2 - f . u) with ``term`` as its one energy term: how the solver
    treats a term's step limit and choices, apart from any model."""
    import ufl
    from dolfinx import fem
    from dolfinx import mesh as dmesh

    from vfurrow_fenicsx.solver.bordered import EquilibriumProblem

    mesh = dmesh.create_unit_square(MPI.COMM_WORLD, 4, 4, dmesh.CellType.quadrilateral)
    V = fem.functionspace(mesh, ("Lagrange", 1, (2,)))
    u, v = fem.Function(V), ufl.TestFunction(V)
    f = ufl.as_vector([1.0, -2.0])
    energy = (0.5 * ufl.inner(ufl.grad(u), ufl.grad(u)) + 0.5 * ufl.inner(u, u) - ufl.inner(f, u)) * ufl.dx
    R = ufl.derivative(energy, u, v)
    problem = EquilibriumProblem(u, R, ufl.derivative(R, u, ufl.TrialFunction(V)), [], [], options, terms=[term])
    record = problem.solve()
    problem.destroy()
    return record
