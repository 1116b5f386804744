"""Activation fields: the profiles round the body, the axial extent, the onset, and what they do
to the model (a field of factor 1 is the uniform model; the local strain is factor * omega)."""

from __future__ import annotations

import numpy as np
import pytest
from dolfinx import fem
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.config import ActivationField, ConfigError, Geometry
from vfurrow_fenicsx.model.activation import axial_extent, onset, profile
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs.runner import run


def test_sigmoid_is_one_on_the_midline_and_half_at_its_half_width():
    f = ActivationField(profile="sigmoid", half_width=40.0, steepness=0.2)
    v = profile(f, np.array([0.0, 40.0, 400.0]))
    assert v[0] == pytest.approx(1.0, abs=1e-15)
    assert v[1] == pytest.approx((1 + np.exp(-8.0)) / 2, rel=1e-12)
    assert v[2] < 1e-30
    # the slope at the half width is -k/4 (times the normalisation)
    ds = 1e-4
    slope = (profile(f, np.array([40 + ds])) - profile(f, np.array([40 - ds])))[0] / (2 * ds)
    assert slope == pytest.approx(-0.2 / 4 * (1 + np.exp(-8.0)), rel=1e-6)


def test_cells_are_cell_widths():
    in_um = ActivationField(profile="gaussian", width=30.0)
    in_cells = ActivationField(profile="gaussian", width=5.0, unit="cells", cell_width=6.0)
    s = np.linspace(0, 100, 11)
    assert np.allclose(profile(in_um, s), profile(in_cells, s), rtol=1e-14)
    assert profile(in_um, np.array([30.0]))[0] == pytest.approx(np.exp(-0.5))


def test_table_passes_through_its_points_without_overshoot():
    f = ActivationField(profile="table", table=[(0, 1), (20, 1), (40, 0.2), (60, 0)])
    assert np.allclose(profile(f, np.array([0.0, 20, 40, 60])), [1, 1, 0.2, 0], atol=1e-14)
    s = np.linspace(0, 100, 1001)
    v = profile(f, s)
    assert np.all(np.diff(v) <= 1e-14) and v.min() >= 0 and v.max() <= 1  # monotone data, monotone curve
    assert np.all(np.abs(v[s >= 60]) < 1e-15)  # constant beyond the last point


def test_axial_extent_and_onset():
    geo = Geometry()  # 500 um long
    f = ActivationField(axial_from=0.2, axial_to=0.7, axial_edge=20.0, onset_position=0.45, onset_speed=0.5)
    z = np.array([0.2, 0.45, 0.7, 0.0, 1.0]) * geo.length - geo.length / 2  # foot z of those fractions
    ext = axial_extent(f, geo, z)
    assert ext == pytest.approx([0.5, 1.0, 0.5, 0.0, 0.0], abs=1e-14)
    assert onset(f, geo, z) == pytest.approx([0.5, 0.0, 0.5, 0.9, 1.1], abs=1e-12)
    assert not f.z_symmetric and ActivationField(axial_from=0.1, axial_to=0.9).z_symmetric


@pytest.mark.parametrize("overrides, message", [
    (["activation.constriction.unit=cells"], "activation.constriction.cell_width: unit = cells needs"),
    (["activation.elongation.profile=table"], "activation.elongation.table: profile = table needs"),
    (["activation.constriction.profile=table", "activation.constriction.table=[[0, 1], [0, 2]]"],
     "activation.constriction.table: the distances must increase"),
    (["activation.shortening.axial_from=0.6", "activation.shortening.axial_to=0.5"],
     "activation.shortening.axial_to: must exceed axial_from = 0.6"),
    ([*COARSE_2D, "activation.constriction.onset_speed=1"], "activation.constriction: a 2D ring has no axis"),
])
def test_bad_fields_name_their_key(overrides, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace("[", r"\[")):
        scene([], *overrides)


def test_a_uniform_field_is_no_field():
    sim = Simulation(scene(COARSE_2D), MPI.COMM_SELF)
    assert sim.activation is None and sim.active.w_ac is sim.active.omega_ac and sim.active.w_sh is sim.active.omega_el
    sim.destroy()


def _omega_ac(sim, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The written omega_ac field, the factor and the mesoderm weight at the cell midpoints."""
    fields = {f.name: f for f in sim.output_fields()}
    sim.apply_tau(tau)
    sim.update_output_fields()
    D0 = fields["omega_ac"].function_space
    mid = D0.element.interpolation_points
    n = sim.mesh.topology.index_map(sim.mesh.topology.dim).size_local
    cells = np.arange(n, dtype=np.int32)
    factor = fem.Expression(sim.activation.factor["constriction"], mid).eval(sim.mesh, cells).ravel()
    chi = fem.Expression(sim.active.chi_meso, mid).eval(sim.mesh, cells).ravel()
    return fields["omega_ac"].x.array[:n], factor, chi


def test_the_local_constriction_is_factor_times_omega():
    sim = Simulation(scene(COARSE_2D, "activation.constriction.profile=gaussian", "activation.constriction.width=25"),
                     MPI.COMM_SELF)
    omega, factor, chi = _omega_ac(sim, 1.0)
    assert np.allclose(omega, chi * factor * sim.schedule.omegas(1.0)[0], rtol=1e-12, atol=1e-14)
    assert factor.max() > 0.9 and factor[chi > 0].min() < 0.5  # it varies across the mesoderm
    sim.destroy()


def test_onset_holds_the_strain_back_until_it_arrives():
    sim = Simulation(scene(COARSE_3D, "geometry.symmetry=quarter", "activation.constriction.onset_position=0.5",
                           "activation.constriction.onset_speed=2"), MPI.COMM_SELF)
    onset_field = sim.activation.onset["constriction"]
    mid = fem.functionspace(sim.mesh, ("DG", 0)).element.interpolation_points
    tau = 0.1  # the onset has reached 0.2 egg lengths from the middle
    omega, factor, chi = _omega_ac(sim, tau)
    n = len(omega)
    t_on = fem.Expression(onset_field, mid).eval(sim.mesh, np.arange(n, dtype=np.int32)).ravel()
    expected = chi * factor * sim.schedule.rate_ac * np.maximum(tau - t_on, 0)
    assert np.allclose(omega, expected, rtol=1e-12, atol=1e-14)
    assert np.any((chi > 0) & (t_on > tau) & (omega == 0)) and np.any((chi > 0) & (omega > 0))
    sim.destroy()


@pytest.mark.slow
def test_a_field_of_factor_one_is_the_uniform_model(tmp_path):
    """The field's path through the forms (a Lagrange factor times the Constant) gives the same
    run as the Constant alone, to the solver's tolerance."""
    uniform = run(scene(COARSE_2D), tmp_path / "u", MPI.COMM_WORLD).rows[-1]
    table = run(scene(COARSE_2D, "activation.constriction.profile=table",
                      "activation.constriction.table=[[0, 1], [500, 1]]",
                      "activation.shortening.profile=gaussian", "activation.shortening.width=1e9"),
                tmp_path / "t", MPI.COMM_WORLD).rows[-1]
    for key in ("h", "g", "yolk_pressure", "min_det_F"):
        assert table[key] == pytest.approx(uniform[key], rel=1e-7), key


@pytest.mark.slow
def test_a_field_of_factor_zero_switches_its_strain_off(tmp_path):
    """Constriction of factor 0 at alpha = 4 is the elongation-only scene alpha = 0 at the same rate_el."""
    off = run(scene(COARSE_2D, "activation.constriction.profile=table", "activation.constriction.table=[[0, 0], [1, 0]]"),
              tmp_path / "off", MPI.COMM_WORLD).rows[-1]
    elongation = run(scene(COARSE_2D, "active.alpha=0", "active.rate_el=0.15"), tmp_path / "el", MPI.COMM_WORLD).rows[-1]
    for key in ("h", "g", "yolk_pressure", "min_det_F"):
        assert off[key] == pytest.approx(elongation[key], rel=1e-7, abs=1e-9), key


@pytest.mark.parametrize("overrides, body, why", [
    (COARSE_3D, "quarter", "auto: the quarter body"),
    ([*COARSE_3D, "activation.constriction.axial_from=0.1", "activation.constriction.axial_to=0.9"], "quarter",
     "auto: the quarter body"),  # an extent centred on the middle keeps the mirror plane z = 0
    ([*COARSE_3D, "activation.elongation.axial_to=0.7"], "half", "auto: the half body (activation.elongation:"),
    ([*COARSE_3D, "activation.constriction.onset_speed=1", "activation.constriction.onset_position=0.4"], "half",
     "auto: the half body (activation.constriction:"),
    ([*COARSE_3D, "geometry.symmetry=full"], "full", "given by the scene: geometry.symmetry = full"),
    (COARSE_2D, "half", "auto: the half ring"),
])
def test_auto_symmetry_picks_the_smallest_body(overrides, body, why):
    sc = scene(overrides)
    assert sc.geometry.symmetry == body and sc.body_reason.startswith(why)


@pytest.mark.slow
def test_a_spreading_furrow_lags_most_far_from_where_it_started(tmp_path):
    """A constriction that starts at 0.45 of the egg length and spreads at 1 egg length per unit
    tau: at tau 1 the section at 220 um (0.44) has constricted almost from the start, the one at
    140 um (0.28) for 0.83; against the uniform run the furrow is shallower everywhere, and the
    more so the later its onset. The body is the half one (the onset is off-centre)."""
    coarse = [*COARSE_3D, "load.tau_end=1.0", "load.steps=4"]
    uniform = run(scene(coarse, "geometry.symmetry=half"), tmp_path / "u", MPI.COMM_WORLD)
    spreading = run(scene(coarse, "activation.constriction.onset_position=0.45", "activation.constriction.onset_speed=1",
                          "activation.constriction.axial_from=0.06", "activation.constriction.axial_to=0.85"),
                    tmp_path / "s", MPI.COMM_WORLD)
    assert spreading.ok and spreading.record["body"]["symmetry"] == "half"
    u, s = uniform.rows[-1], spreading.rows[-1]
    ratio = {z: s[f"h_{z}"] / u[f"h_{z}"] for z in (140, 180, 220)}
    assert ratio[140] < ratio[180] < ratio[220] < 1.0, ratio
