"""Errors that cannot hide: a bug in a SNES callback stops the run at once (no step cuts),
a numerical failure (NaN) still cuts the step, and PETSc options never outlive a problem."""

import json

import pytest
from mpi4py import MPI
from petsc4py import PETSc

from conftest import COARSE_2D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.model.active import ActiveStrain
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.model.yolk import YolkConstraint
from vfurrow_fenicsx.runs.runner import run
from vfurrow_fenicsx.solver.errors import SolverOptionsError


@pytest.fixture
def tau_now(monkeypatch):
    """The tau the model was last set to (patched into ActiveStrain.set_tau)."""
    state = {"tau": 0.0}
    original = ActiveStrain.set_tau

    def set_tau(self, schedule, tau):
        state["tau"] = tau
        original(self, schedule, tau)

    monkeypatch.setattr(ActiveStrain, "set_tau", set_tau)
    return state


def _break_residual(monkeypatch, tau_now, make_value):
    original = YolkConstraint.value

    def value(self, multiplier):
        broken = make_value(tau_now["tau"])
        return original(self, multiplier) if broken is None else broken()

    monkeypatch.setattr(YolkConstraint, "value", value)


@pytest.mark.slow
def test_a_bug_in_a_callback_stops_the_run_without_cuts(tmp_path, monkeypatch, tau_now):
    def raise_bug():
        raise KeyError("deliberate bug")

    # steps at tau = 0.2, 0.4, 0.6: the residual breaks from the second step on
    _break_residual(monkeypatch, tau_now, lambda tau: raise_bug if tau > 0.3 else None)
    res = run(scene(COARSE_2D), tmp_path, MPI.COMM_WORLD)
    assert res.status == "failed"
    assert res.reason.startswith("internal error: KeyError in the residual callback at test_failures.py:")
    assert "deliberate bug" in res.reason and "\n" not in res.reason
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "failed" and record["failed_attempts"] == []  # never taken for a hard step
    assert "deliberate bug" in record["traceback"] and "Traceback" in record["traceback"]
    assert record["converged_steps"] == 1 and len(res.rows) == 1  # the converged step is kept
    log = (tmp_path / "run.log").read_text()
    assert "internal error" in log and "raise_bug" in log  # the traceback is in the log


@pytest.mark.slow
def test_the_cli_says_where_in_one_line_and_exits_1(tmp_path, monkeypatch, tau_now, capsys):
    def raise_bug():
        raise ZeroDivisionError("deliberate")

    _break_residual(monkeypatch, tau_now, lambda tau: raise_bug if tau > 0.3 else None)
    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    if MPI.COMM_WORLD.rank == 0:
        assert len(err) == 1 and err[0].startswith("error: internal error: ZeroDivisionError in the residual callback")


@pytest.mark.slow
def test_a_nan_in_assembly_still_cuts_the_step(tmp_path, monkeypatch, tau_now):
    broken_once = {"done": False}

    def nan_once(tau):
        if tau > 0.3 and not broken_once["done"]:
            def nan():
                broken_once["done"] = True
                return float("nan")
            return nan
        return None

    _break_residual(monkeypatch, tau_now, nan_once)
    res = run(scene(COARSE_2D), tmp_path, MPI.COMM_WORLD)
    attempts = res.record["failed_attempts"]
    assert len(attempts) == 1 and attempts[0]["tau"] == pytest.approx(0.4)
    assert attempts[0]["reason"] == PETSc.SNES.ConvergedReason.DIVERGED_FUNCTION_NANORINF
    # cut to 0.3, then on to the nominal grid: 0.2, 0.3, 0.4, 0.6
    assert res.ok and [r["tau"] for r in res.rows] == pytest.approx([0.2, 0.3, 0.4, 0.6])


def _prefixed_options() -> list[str]:
    return [k for k in PETSc.Options().getAll() if k.startswith("vf")]


def test_options_are_removed_when_a_problem_cannot_be_built():
    before = _prefixed_options()
    with pytest.raises(SolverOptionsError):
        Simulation(scene(COARSE_2D, "solver.petsc_options.ksp_type=no_such_ksp"), MPI.COMM_SELF)
    assert _prefixed_options() == before


def test_options_live_only_while_petsc_reads_them():
    """As dolfinx's NonlinearProblem: the scene's options leave the global database right after
    setFromOptions; they are back only while the linear solver sets up (MUMPS reads its ICNTL
    there, so a solve still gets them), and freeing a problem twice is harmless."""
    before = _prefixed_options()
    sim = Simulation(scene(COARSE_2D, "solver.petsc_options.mat_mumps_icntl_14=123"), MPI.COMM_SELF)
    assert _prefixed_options() == before
    sim.apply_tau(0.2)
    assert sim.solve_step().converged
    assert _prefixed_options() == before
    assert sim.problem.ksp.getPC().getFactorMatrix().getMumpsIcntl(14) == 123  # the option reached MUMPS
    sim.destroy()
    sim.destroy()  # twice is harmless
    assert _prefixed_options() == before
