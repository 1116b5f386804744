"""A measured outline as a fit's target: each point's distance from the computed section, its
adjoint derivative against full runs, a synthetic outline recovered, and bad outlines refused."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mpi4py import MPI

from vfurrow_fenicsx.config import ConfigError, load_scene
from vfurrow_fenicsx.fitting.figure import FIT_OUTLINE_PNG
from vfurrow_fenicsx.fitting.file import FIT_CSV, FIT_JSON, load_fit
from vfurrow_fenicsx.fitting.runner import fit
from vfurrow_fenicsx.model.sections import Section
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.sensitivity import outline_distances, outline_section, outline_sensitivities

SCENE = Path(__file__).resolve().parents[2] / "configs" / "cross_section_2d.yaml"
# the 2D reference ring, coarse, to tau 1.2 (before any fold or closure)
RING = ["preset=paper", "mesh.size=8", "output.xdmf=false", "load.tau_end=1.2", "load.steps=6"]


def _stepped(*overrides: str) -> Simulation:
    sim = Simulation(load_scene("configs/cross_section_2d.yaml", [*RING, *overrides]), MPI.COMM_WORLD)
    for tau in np.linspace(0.2, 1.2, 6):
        sim.apply_tau(tau)
        assert sim.solve_step().converged
    return sim


def test_a_points_distance_is_to_the_closest_segment_and_mirrored_for_a_half_body():
    square = Section(np.arange(4), np.array([[0.0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]]), np.zeros((4, 3)))
    points = np.array([[1.0, -1.0], [3.0, 1.0], [1.0, 1.0], [-3.0, 1.0]])
    # the polyline is open: (-3, 1)'s closest point is its end (0, 2)
    assert outline_distances(points, square, mirrored_body=False) == pytest.approx([1.0, 1.0, 1.0, np.sqrt(10.0)])
    # the other side of the midline is compared by its mirror image: (-3, 1) as (3, 1)
    assert outline_distances(points, square, mirrored_body=True)[3] == pytest.approx(1.0)


def _write_points(path: Path, points: np.ndarray) -> Path:
    if MPI.COMM_WORLD.rank == 0:
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["x", "y"])
            writer.writerows(points.tolist())
    return path


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """The apical and basal sections of alpha 4, rate_ac 0.6 at tau 1.2, every other point of the
    apical one and every fourth of the basal one: a synthetic outline of each (points, file)."""
    sim = _stepped()
    apical, basal = outline_section(sim)[::2], outline_section(sim, "basal")[::4]
    sim.destroy()
    folder = tmp_path_factory.mktemp("outline")
    return (apical, _write_points(folder / "outline.csv", apical), basal,
            _write_points(folder / "basal.csv", basal))


@pytest.mark.slow
def test_the_distances_derivatives_are_the_central_differences_of_full_runs(measured):
    points = measured[0]
    sim = _stepped("active.alpha=3.0", "active.rate_ac=0.7")
    values, derivatives = outline_sensitivities(sim, points, "apical", ["active.alpha", "active.rate_ac"])
    sim.destroy()
    assert values[0] > 5.0  # the furrow's bottom is several um off the target's
    for key, base, h in (("active.alpha", 3.0, 3e-3), ("active.rate_ac", 0.7, 7e-4)):
        ends = []
        for p in (base + h, base - h):
            other = "active.rate_ac=0.7" if key == "active.alpha" else "active.alpha=3.0"
            s = _stepped(f"{key}={p}", other)
            ends.append(outline_sensitivities(s, points, "apical")[0])
            s.destroy()
        fd = (ends[0] - ends[1]) / (2 * h)
        adjoint = np.array([d[key] for d in derivatives])
        # measured: within 1e-4 of the largest slope (a distance whose foot is a vertex kinks)
        assert np.max(np.abs(adjoint - fd)) <= 2e-4 * np.max(np.abs(fd)), (adjoint, fd)


@pytest.mark.slow
def test_a_synthetic_outline_is_recovered_and_drawn_beside_the_fitted_section(measured, tmp_path):
    """An apical and a basal outline at one tau, a row each: both sections' distances are residuals
    (the basal points' numbered on after the apical ones'), both drawn."""
    apical, path, basal, basal_path = measured
    start = {"active.alpha": 3.4, "active.rate_ac": 0.69}  # 15 % away from (4, 0.6)
    result = fit({"name": "outline", "base": "configs/cross_section_2d.yaml", "set": RING,
                  "parameters": {k: {"bounds": [b, t], "start": start[k]} for k, b, t in
                                 (("active.alpha", 1.0, 12.0), ("active.rate_ac", 0.2, 1.2))},
                  "target": [{"tau": 1.2, "outline": str(path)},
                             {"tau": 1.2, "outline": str(basal_path), "surface": "basal"}]},
                 tmp_path / "fit", MPI.COMM_WORLD)
    assert result.ok, result.message
    assert result.fitted["active.alpha"] == pytest.approx(4.0, rel=1e-3)
    assert result.fitted["active.rate_ac"] == pytest.approx(0.6, rel=1e-3)
    assert result.forward_runs <= 20  # measured: 8 (12 with the apical outline alone)
    if MPI.COMM_WORLD.rank == 0:
        record = json.loads((tmp_path / "fit" / FIT_JSON).read_text())
        assert max(record["fitted_observables"].values()) < 1e-3  # every point on the fitted section, um
        with open(tmp_path / "fit" / FIT_CSV, newline="") as f:
            header = next(csv.reader(f))
        assert "outline_0@1.2" in header and "residual_outline_0@1.2" in header
        assert f"outline_{len(apical) + len(basal) - 1}@1.2" in header
        best = tmp_path / "fit" / record["best_run"]
        basal_section = np.loadtxt(best / "outline_basal@1.2.csv", delimiter=",", skiprows=1)
        assert outline_distances(basal, Section(np.arange(len(basal_section)), np.c_[basal_section, 0 * basal_section[:, 0]],
                                                np.zeros((len(basal_section), 3))), True).max() < 1e-3
        assert (best / "outline@1.2.csv").is_file()
        assert (tmp_path / "fit" / FIT_OUTLINE_PNG).stat().st_size > 10_000


@pytest.mark.parametrize("row, message", [
    ({"tau": 1.2, "outline": "missing.csv"}, r"target\[0\].outline: missing.csv: cannot be read"),
    ({"tau": 1.2, "outline": "bad.csv"}, r"target\[0\].outline: bad.csv: a CSV file with columns x and y"),
    ({"tau": 1.2, "outline": [[0, 1], [2]]}, r"target\[0\].outline: a CSV file name or a list of \[x, y\]"),
    ({"tau": 1.2, "outline": []}, r"target\[0\].outline: at least one point"),
    ({"tau": 1.2, "outline": [[0, 1]], "surface": "lateral"}, r"target\[0\].surface: one of apical, basal"),
    ({"tau": 1.2, "h": 30.0, "surface": "basal"}, r"target\[0\].surface: the surface of an outline"),
    ({"tau": 1.2, "outline": [[0, 1]], "weight": {"g": 2}}, r"target\[0\].weight: g: no target value"),
    ({"tau": 1.2, "h": 30.0, "z": 100}, r"target\[0\].z: the section z of an outline, and this row has none"),
    ({"tau": 1.2, "outline": [[0, 1]], "z": 100}, r"target\[0\].z: a 3D body's section; a 2D ring has one section"),
    ({"tau": 1.2, "outline": [[0, 1]], "z": -1}, r"target\[0\].z: a section's z >= 0"),
])
def test_a_bad_outline_is_one_line_naming_its_row(tmp_path, row, message):
    (tmp_path / "bad.csv").write_text("u,v\n1,2\n")
    path = tmp_path / "fit.yaml"

    path.write_text(yaml.safe_dump({"base": str(SCENE), "set": RING, "parameters": {"active.alpha": [1.0, 12.0]},
                                    "target": [row]}))
    with pytest.raises(ConfigError, match=message) as err:
        load_fit(path)
    assert "\n" not in str(err.value)


def test_an_outline_with_its_weight_is_shared_out_among_its_points():
    f = load_fit({"base": "configs/cross_section_2d.yaml", "set": RING, "parameters": {"active.alpha": [1.0, 12.0]},
                  "target": [{"tau": 1.2, "h": 20.0, "outline": [[0, -60], [10, -62]], "weight": {"outline": 4.0}}]})
    entries = f.residual_entries()
    assert [e[1] for e in entries] == ["h", "outline_0", "outline_1"]
    assert [e[3] for e in entries] == [1.0, 2.0, 2.0]
    # a distance over the shell thickness (the scene's), times the square root of its weight
    assert f.residual_scale()[1] == pytest.approx(np.sqrt(2.0) / f.length)
    assert f.outlines()[1.2][0].surface == "apical" and f.wanted() == {1.2: ["h"]}


def test_a_taus_outlines_are_a_row_each_and_its_observables_one_row():
    rows = [{"tau": 1.2, "h": 20.0, "outline": [[0, -60], [10, -62]]},
            {"tau": 1.2, "outline": [[0, -90], [5, -91], [9, -92]], "surface": "basal"}]
    f = load_fit({"base": "configs/cross_section_2d.yaml", "set": RING, "parameters": {"active.alpha": [1.0, 12.0]},
                  "target": rows})
    assert [e[1] for e in f.residual_entries()] == ["h", *(f"outline_{k}" for k in range(5))]
    outlines = f.outlines()[1.2]
    assert [(o.surface, o.first, len(o.points)) for o in outlines] == [("apical", 0, 2), ("basal", 2, 3)]
    for more, message in (({"tau": 1.2, "outline": [[1, 2]], "surface": "basal"}, r"target\[2\]: tau 1.2 has a basal "
                                                                                  "outline already"),
                          ({"tau": 1.2, "g": 80.0}, r"target\[2\].tau: tau 1.2 has a target already")):
        with pytest.raises(ConfigError, match=message):
            load_fit({"base": "configs/cross_section_2d.yaml", "set": RING,
                      "parameters": {"active.alpha": [1.0, 12.0]}, "target": [*rows, more]})


def _stepped_3d(*overrides: str, comm=MPI.COMM_WORLD) -> Simulation:
    """The coarse 3D body at alpha 3, stepped to tau 0.4."""
    base = ["preset=paper", "geometry.dimension=3", "mesh.size=30", "output.xdmf=false", "active.alpha=3.0"]
    sim = Simulation(load_scene("configs/alpha4.yaml", [*base, *overrides]), comm)
    for tau in (0.2, 0.4):
        sim.apply_tau(tau)
        assert sim.solve_step().converged
    return sim


@pytest.mark.slow
def test_a_3d_bodys_outline_at_another_z_and_its_derivatives(tmp_path):
    """A basal outline of the coarse 3D body at z = 150 um (the scene's section is at 233): the
    section there is the one a scene with output.cross_section_z = 150 observes, and the distances'
    adjoint derivatives are the central differences of full runs."""
    stepped = _stepped_3d
    sim = stepped()
    there = outline_section(sim, "basal", 150.0)
    points = there[::2] + np.array([1.5, -2.0])  # off the section, so that the distances move
    assert not np.allclose(there, outline_section(sim, "basal"))
    values, derivatives = outline_sensitivities(sim, points, "basal", ["active.alpha"], 150.0)
    sim.destroy()
    observed = stepped("output.cross_section_z=150")
    assert outline_section(observed, "basal") == pytest.approx(there, abs=1e-12)
    observed.destroy()
    ends = []
    for p in (3.0 * (1 + 1e-3), 3.0 * (1 - 1e-3)):
        s = stepped(f"active.alpha={p!r}")
        ends.append(outline_sensitivities(s, points, "basal", z=150.0)[0])
        s.destroy()
    fd = (ends[0] - ends[1]) / (2 * 3e-3)
    adjoint = np.array([d["active.alpha"] for d in derivatives])
    assert np.max(np.abs(fd)) > 1e-3
    assert np.max(np.abs(adjoint - fd)) <= 2e-3 * np.max(np.abs(fd)), (adjoint, fd)


@pytest.mark.mpi
def test_two_ranks_give_the_serial_3d_outline_at_another_z():
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel outline with a serial one: run under mpirun -n 2")
    answers = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        sim = _stepped_3d(comm=comm)
        points = outline_section(sim, "basal", 150.0)[::2] + np.array([1.5, -2.0])
        answers.append((points, *outline_sensitivities(sim, points, "basal", ["active.alpha"], 150.0)))
        sim.destroy()
    (p_world, v_world, d_world), (p_self, v_self, d_self) = answers
    assert p_world == pytest.approx(p_self, abs=1e-10) and v_world == pytest.approx(v_self, abs=1e-10)
    assert [d["active.alpha"] for d in d_world] == pytest.approx([d["active.alpha"] for d in d_self], rel=1e-7,
                                                                 abs=1e-10)
