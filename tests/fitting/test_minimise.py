"""The least activation that gives a target furrow (issue 25, part 4): the active strains' totals
(their values against the ring's geometry, their derivatives against differences of the model),
a fit's ``minimise`` (the targets met exactly, the least total at the optimum, checked off the
optimum along the constraint by a second fit), and its file's errors in one line."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.config import ConfigError
from vfurrow_fenicsx.fitting.file import FIT_CSV, FIT_JSON, load_fit
from vfurrow_fenicsx.fitting.runner import fit, kkt_residual
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.runs import sensitivity as sens
from vfurrow_fenicsx.runs.columns import ACTIVATION_TOTALS
from vfurrow_fenicsx.runs.runner import run

QUIET = ["output.xdmf=false"]
SIGMOID = ["activation.constriction.profile=sigmoid", "activation.constriction.half_width=40",
           "activation.constriction.steepness=0.2"]


def _totals(overrides, tau: float, comm=MPI.COMM_SELF) -> dict[str, float]:
    sim = Simulation(scene(COARSE_2D, *QUIET, *overrides), comm)
    try:
        sim.apply_tau(tau)
        return {name: sim.activation_total(name) for name in ACTIVATION_TOTALS}
    finally:
        sim.destroy()


def test_the_totals_are_the_strains_times_their_regions_apical_length():
    """Uniform strains and sharp borders: omega times the region's apical arc (R = 90 um; the mesoderm
    40 deg of the half ring, the ectoderm the rest), to the chords' length of a 12 um mesh; the full
    ring twice the half ring's."""
    tau, rate_ac, rate_el = 0.6, 0.6, 0.15  # alpha 4
    half = _totals([], tau)
    R, meso = 90.0, math.radians(40.0)
    assert half["omega_ac_total"] == pytest.approx(rate_ac * tau * R * meso, rel=2e-3)
    assert half["omega_el_total"] == pytest.approx(rate_el * tau * R * meso, rel=2e-3)
    assert half["omega_sh_total"] == pytest.approx(rate_el * tau * R * (math.pi - meso), rel=2e-3)
    full = _totals(["geometry.symmetry=full"], tau)
    for name in ACTIVATION_TOTALS:
        assert full[name] == pytest.approx(2 * half[name], rel=1e-9), name
    assert _totals(["active.ectoderm=false"], tau)["omega_sh_total"] == 0.0


@pytest.mark.slow
def test_the_totals_derivatives_match_differences_of_the_model(tmp_path):
    res = run(scene(COARSE_2D, *QUIET, *SIGMOID), tmp_path / "run", MPI.COMM_SELF)
    assert res.ok, res.reason
    result = sens.sensitivity(tmp_path / "run", observables=list(ACTIVATION_TOTALS), comm=MPI.COMM_SELF, write=False)
    by = {(r["observable"], r["key"]): r for r in result.rows}
    keys = ["activation.constriction.half_width", "activation.constriction.steepness", "active.rate_ac",
            "active.alpha"]
    for key in keys:
        p = by[("omega_ac_total", key)]["value"]
        plus, minus = (_totals([*SIGMOID, f"{key}={p * (1 + s * 1e-4)!r}"], 0.6) for s in (1, -1))
        for name in ACTIVATION_TOTALS:
            row = by[(name, key)]
            assert row["differentiable"], row
            fd = (plus[name] - minus[name]) / (2e-4 * p)
            assert row["dJ_dp"] == pytest.approx(fd, rel=1e-6, abs=1e-9), (name, key)
    # a narrower constriction is less of it; the constriction's key does not move elongation
    assert by[("omega_ac_total", keys[0])]["dJ_dp"] > 0
    assert by[("omega_el_total", keys[0])]["dJ_dp"] == 0.0
    # the totals are asked for by name: a run's default sensitivities do not list them
    assert not set(ACTIVATION_TOTALS) & set(sens.DEFAULT_OBSERVABLES)


def _least(tmp_path, name, resume=False):
    data = {"name": name, "scene": {}, "set": [*COARSE_2D, *QUIET, *SIGMOID],
            "parameters": {"active.rate_ac": [0.3, 1.5], "activation.constriction.half_width": [15, 60]},
            "target": [{"tau": 0.6, "h_over_g": 0.08}], "minimise": "omega_ac_total"}
    return fit(data, tmp_path / name, MPI.COMM_SELF, resume=resume)


@pytest.mark.slow
def test_the_least_constriction_that_gives_a_furrow(tmp_path):
    """h/g = 0.08 at tau 0.6 from the constriction's rate and half width: the least omega_ac in all
    is the narrowest constriction allowed (15 deg) at the rate that gives h/g exactly; wider, along
    the constraint (a second fit of the rate alone at 16 deg), it takes more."""
    result = _least(tmp_path, "least")
    assert result.ok, result.message
    best = result.evaluations[-1]
    assert best.observed[(0.6, "h_over_g")] == pytest.approx(0.08, rel=1e-7)
    hw = result.fitted["activation.constriction.half_width"]
    assert hw == pytest.approx(15.0, abs=1e-6)
    # the reduced gradient along the constraint, off the bound into the bounds: positive (KKT)
    d = best.derivatives
    rate, width = "active.rate_ac", "activation.constriction.half_width"
    dc, df = d[(0.6, "h_over_g")], d[(0.6, "omega_ac_total")]
    reduced = df[width] - df[rate] * dc[width] / dc[rate]
    assert reduced > 0
    wider = fit({"name": "wider", "scene": {}, "set": [*COARSE_2D, *QUIET, *SIGMOID, f"{width}=16"],
                 "parameters": {rate: [0.3, 1.5]}, "target": [{"tau": 0.6, "h_over_g": 0.08}]},
                tmp_path / "wider", MPI.COMM_SELF)
    assert wider.ok and wider.misfit < 1e-12
    total_wider = _totals([*SIGMOID, f"{width}=16", f"{rate}={wider.fitted[rate]!r}"], 0.6)["omega_ac_total"]
    assert total_wider > result.objective
    # by the reduced gradient's first-order prediction of the difference (to its second-order term)
    assert total_wider - result.objective == pytest.approx(reduced * 1.0, rel=0.04)
    # the record: the objective's column in fit.csv, its value and method in fit.json
    with open(tmp_path / "least" / FIT_CSV) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == result.forward_runs and "objective_omega_ac_total@0.6" in rows[0]
    record = json.loads((tmp_path / "least" / FIT_JSON).read_text())
    assert record["objective"]["observables"] == ["omega_ac_total"]
    assert record["objective"]["fitted"] == pytest.approx(result.objective, rel=1e-12)
    assert all(math.isnan(v) for v in result.std_error.values())  # a constrained minimum: no confidence
    # resumed: every run read back with its objective, none made, the same answer
    again = _least(tmp_path, "least", resume=True)
    assert again.forward_runs == 0 and again.reused_runs == result.forward_runs
    assert again.fitted == result.fitted and again.objective == result.objective
    # a run of the same scene from a least-squares fit has no objective to read back: it is run again
    plain = {"name": "plain", "scene": {}, "set": [*COARSE_2D, *QUIET, *SIGMOID],
             "parameters": {"active.rate_ac": [0.3, 1.5], "activation.constriction.half_width": [15, 60]},
             "target": [{"tau": 0.6, "h_over_g": 0.08}], "max_runs": 1}
    fit(plain, tmp_path / "plain", MPI.COMM_SELF)
    start = fit({**plain, "minimise": "omega_ac_total", "max_runs": 1}, tmp_path / "plain", MPI.COMM_SELF, resume=True)
    assert not start.evaluations[0].reused and math.isfinite(start.evaluations[0].objective(load_fit(
        {**plain, "minimise": "omega_ac_total"}))[0])


@pytest.mark.parametrize("extra, message", [
    ({"minimise": "omega_ac"}, r"minimise: omega_ac: not an observable a fit can minimise"),
    ({"minimise": ["omega_ac_total", "omega_ac_total"]}, r"minimise: each observable once"),
    ({"minimise": {"observable": "h", "when": 1}}, r"minimise: an observable's name or a list of them"),
    ({"minimise": "omega_ac_total", "target": [{"closure_tau": 1.4}]}, r"minimise: the target has no tau"),
    ({"minimise": {"observable": "omega_ac_total", "tau": -1}}, r"minimise.tau: a tau > 0"),
    ({"minimise": "omega_ac_total", "target": [{"tau": 0.6, "outline": [[0, 90], [10, 89]]}]},
     r"minimise: an outline is fitted by least squares"),
])
def test_a_bad_objective_is_one_line(extra, message):
    data = {"scene": {}, "set": [*COARSE_2D, *QUIET], "parameters": {"active.rate_ac": [0.3, 1.2]},
            "target": [{"tau": 0.6, "h_over_g": 0.08}], **extra}
    with pytest.raises(ConfigError, match=message) as info:
        load_fit(data)
    assert "\n" not in str(info.value)


def test_the_objectives_tau_is_a_step_of_every_forward_run():
    data = {"scene": {}, "set": [*COARSE_2D, *QUIET], "parameters": {"active.rate_ac": [0.3, 1.2]},
            "target": [{"tau": 0.5, "h": 9.0}], "minimise": {"observable": "omega_ac_total", "tau": 0.3}}
    f = load_fit(data)
    assert f.objective == (0.3, ("omega_ac_total",)) and f.objective_label == "omega_ac_total@0.3"
    assert f.wanted() == {0.3: ["omega_ac_total"], 0.5: ["h"]}
    load = f.scene_at({"active.rate_ac": 0.6})[0].load
    assert load.tau_end == pytest.approx(0.5) and load.stops == [0.3]
    with pytest.raises(ConfigError, match="minimise takes its gradients from the adjoint"):
        fit(data, jacobian="2-point")
    # the fit file's own key, refused as it is read
    with pytest.raises(ConfigError, match="fit: jacobian: minimise takes its gradients from the adjoint"):
        load_fit({**data, "jacobian": "2-point"})
    with pytest.raises(ConfigError, match=r"fit: jacobian: 'central': one of adjoint, 2-point"):
        load_fit({**data, "jacobian": "central"})


@pytest.mark.mpi
def test_two_ranks_give_the_serial_totals():
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares parallel totals with serial ones: run under mpirun -n 2")
    for overrides in ([], SIGMOID):
        parallel, serial = _totals(overrides, 0.6, MPI.COMM_WORLD), _totals(overrides, 0.6)
        for name in ACTIVATION_TOTALS:
            assert parallel[name] == pytest.approx(serial[name], rel=1e-12), name


@pytest.mark.slow
def test_the_least_activation_in_all_is_an_interior_optimum_of_the_rates(tmp_path):
    """h/g = 0.08 at tau 0.6 from rate_ac and alpha (rate_el = rate_ac / alpha), the least omega_ac +
    omega_el in all: an optimum inside the bounds, where the objective's gradient is parallel to
    the constraint's (the KKT condition, from the adjoint derivatives at it), and which the
    constraint's points at alpha 10 % either side, each found by a fit of the rate alone, exceed."""
    rate, alpha = "active.rate_ac", "active.alpha"
    result = fit({"name": "sum", "scene": {}, "set": [*COARSE_2D, *QUIET],
                  "parameters": {rate: [0.5, 1.2], alpha: [1.5, 6.0]},
                  "target": [{"tau": 0.6, "h_over_g": 0.08}],
                  "minimise": ["omega_ac_total", "omega_el_total"]}, tmp_path / "sum", MPI.COMM_SELF)
    assert result.ok and result.forward_runs <= 12, (result.message, result.forward_runs)
    best = result.evaluations[-1]
    assert best.observed[(0.6, "h_over_g")] == pytest.approx(0.08, rel=1e-7)
    assert 0.55 < result.fitted[rate] < 1.15 and 1.6 < result.fitted[alpha] < 5.5  # not at a bound
    value, gradient = best.objective(load_fit({"scene": {}, "set": [*COARSE_2D, *QUIET],
                                              "parameters": {rate: [0.5, 1.2], alpha: [1.5, 6.0]},
                                              "target": [{"tau": 0.6, "h_over_g": 0.08}],
                                              "minimise": ["omega_ac_total", "omega_el_total"]}))
    assert value == pytest.approx(result.objective, rel=1e-12)
    dc = best.derivatives[(0.6, "h_over_g")]
    constraint = [dc[rate], dc[alpha]]
    sine = (gradient[0] * constraint[1] - gradient[1] * constraint[0]) / (math.hypot(*gradient) * math.hypot(*constraint))
    assert abs(sine) < 1e-3
    for factor in (0.9, 1.1):
        aside = fit({"name": f"aside{factor:g}", "scene": {}, "set": [*COARSE_2D, *QUIET,
                                                                      f"{alpha}={result.fitted[alpha] * factor!r}"],
                     "parameters": {rate: [0.5, 1.2]}, "target": [{"tau": 0.6, "h_over_g": 0.08}]},
                    tmp_path / f"aside{factor:g}", MPI.COMM_SELF)
        assert aside.ok and aside.misfit < 1e-12
        totals = _totals([f"{alpha}={result.fitted[alpha] * factor!r}", f"{rate}={aside.fitted[rate]!r}"], 0.6)
        assert totals["omega_ac_total"] + totals["omega_el_total"] > result.objective


def test_the_kkt_residual_tells_a_constrained_minimum_from_a_stray_point():
    # f = z0 + z1 on the line z0 - z1 = 0 (c's gradient (1, -1)): no interior minimum
    g, A = np.array([1.0, 1.0]), np.array([[1.0, -1.0]])
    assert kkt_residual(g, A, np.array([0.5, 0.5])) == pytest.approx(1.0)
    # at the lower bounds, the gradient pointing into the bounds: a minimum
    assert kkt_residual(g, A, np.array([0.0, 0.0])) == 0.0
    # at the upper bounds it is not: the objective falls into the bounds
    assert kkt_residual(g, A, np.array([1.0, 1.0])) > 0.5
    # an interior minimum: the gradient parallel to the constraint's
    assert kkt_residual(np.array([2.0, -2.0]), A, np.array([0.3, 0.7])) == pytest.approx(0.0, abs=1e-15)
    # off it by (0.05, 0.05) once the best multiplier (-1.95) is taken
    expected = math.hypot(0.05, 0.05) / math.hypot(2.0, 1.9)
    assert kkt_residual(np.array([2.0, -1.9]), A, np.array([0.3, 0.7])) == pytest.approx(expected, rel=1e-9)


@pytest.mark.slow
def test_a_minimise_steps_back_from_runs_that_fail_and_starts_again_off_a_stray_answer(tmp_path):
    """The interior optimum above with bounds that reach runs that stop before tau 0.6 (at alpha
    0.5) and runs without a furrow (h = 0): SLSQP's line search steps back from the failures
    (a merit far above any run's), strays to a point on the constraint that is no minimum (KKT
    residual 0.026), starts again there and ends at the optimum of the narrow bounds."""
    rate, alpha = "active.rate_ac", "active.alpha"
    result = fit({"name": "wide", "scene": {}, "set": [*COARSE_2D, *QUIET],
                  "parameters": {rate: [0.2, 1.5], alpha: [0.5, 12.0]},
                  "target": [{"tau": 0.6, "h_over_g": 0.08}],
                  "minimise": ["omega_ac_total", "omega_el_total"], "max_runs": 60}, tmp_path / "wide", MPI.COMM_SELF)
    assert result.ok and result.status == "converged", result.message
    failed = sum(e.status != "completed" for e in result.evaluations)
    assert failed > 0 and f"stepped back from {failed} forward run" in result.message, result.message
    assert result.forward_runs <= 50
    assert result.fitted[rate] == pytest.approx(0.83390, rel=1e-4)  # the narrow bounds' optimum
    assert result.fitted[alpha] == pytest.approx(2.6205, rel=1e-4)
    with open(tmp_path / "wide" / FIT_CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == result.forward_runs and sum(r["status"] != "completed" for r in rows) == failed
    # max_runs is the most forward runs: the same fit with 20 ends there, at its last iterate
    short = fit({"name": "short", "scene": {}, "set": [*COARSE_2D, *QUIET],
                 "parameters": {rate: [0.2, 1.5], alpha: [0.5, 12.0]}, "target": [{"tau": 0.6, "h_over_g": 0.08}],
                 "minimise": ["omega_ac_total", "omega_el_total"], "max_runs": 20}, tmp_path / "short", MPI.COMM_SELF)
    assert short.status == "max_runs" and short.forward_runs == 20, (short.status, short.forward_runs)
    assert [e.status for e in short.evaluations if e.values == short.fitted] == ["completed"]  # a usable iterate
