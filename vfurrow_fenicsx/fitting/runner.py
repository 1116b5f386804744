"""Fitting: the scene's parameters that make its observables meet a target, by weighted least squares.

Owns one forward run of a fit (:func:`forward`: the scene at given parameter values, run into its
own folder under ``runs/`` to the last target tau with a load step ending at each target tau, and
at each of those steps the observables and, by ``runs.sensitivity``'s adjoint, their derivatives in
the parameters; a closure tau target's at the step where the flanks meet, from the state at the
closure bracket's open end that the run's closure locator keeps), the least-squares problem over
them (scipy's trust-region reflective method with the parameters' bounds,
``scipy.optimize.least_squares(method="trf")``), the record of every run in ``fit.csv``, the
fitted values with their confidence in ``fit.json`` (:class:`FitResult`), reusing
the finished runs of a folder (``resume``: each run's ``fit_run.json`` holds its numbers exactly)
and :func:`fit`.

The residual of each target value t of an observable J at a tau is r = sqrt(w) (J - t) / |t|, w its
weight (1 unless given): the misfit sum r^2 is a weighted sum of squared relative errors. Its
Jacobian dr/dp is sqrt(w) / |t| dJ/dp, each column from the adjoint: one back-solve per observable
and target tau in the forward run itself, so a fit costs one forward run per iterate
(``jacobian="2-point"``: scipy's forward differences of full runs instead, n more runs per Jacobian,
what bench/fit.py compares with). The confidence is the covariance of the linearised problem at the
fit, s^2 (J^T W J)^-1, J the observables' Jacobian, W the weights over t^2, s^2 = misfit / (m - n)
the residual variance of m residuals in n parameters; none where m <= n.

With ``minimise`` (an objective J_0 at a tau) the targets are equality constraints r = 0 and the fit
is the least J_0 that meets them (scipy's SLSQP, ``minimize(method="SLSQP")``, in the parameters
scaled to their bounds, J_0 over its value at the start): the objective's gradient and the
constraints' Jacobian are the same adjoint derivatives, so it too costs one forward run per
iterate. A constrained minimum has no confidence of the least-squares kind (none is given).

Imports ``runs`` (a forward run is a run; the sensitivities), ``config`` and the fit file
(``fitting.file``); scipy and the solver on import.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mpi4py import MPI
from scipy.optimize import least_squares, minimize

from ..config import ConfigError
from ..runs import interrupts, lock
from ..runs.closure import ClosureLocator
from ..runs.columns import CLOSURE_TAU
from ..runs.files import SENSITIVITIES_CSV, RecordError, read_record
from ..runs.runner import ConvergedStep, Runner, check_scene, scene_differences
from ..runs.sensitivity import (
    ClosureBracket,
    closure_sensitivities,
    differences_of_full_runs,
    geometric_keys,
    observable_value,
    outline_section,
    outline_sensitivities,
    resolve_keys,
    resolve_observables,
    sensitivities,
    write_csv,
)
from ..runs.statuses import COMPLETED
from ..solver.stepping import SolverState
from .figure import draw_outlines
from .file import (
    FIT_CSV,
    FIT_JSON,
    FIT_RUN,
    JACOBIANS,
    OUTLINE,
    RUNS,
    Fit,
    MeasuredOutline,
    checked_jacobian,
    entry_label,
    load_fit,
    outline_entry,
)

logger = logging.getLogger(__name__)

FD_STEP = 1e-6  # the relative step of jacobian="2-point"
OBJECTIVE_TOLERANCE = 1e-9  # SLSQP's ftol on the objective over its start value (minimise)
KKT_TOLERANCE = 1e-3  # the largest KKT residual (kkt_residual) of a minimise that converged
BOUND_TOUCH = 1e-9  # a scaled parameter this close to its bound is on it
MINIMISE_RESTARTS = 3  # the most starts of SLSQP again from an answer that is no KKT point (minimise)
FAILED_MERIT = 1e3  # a failed forward run's objective and constraints, over their start values (minimise)
TAU_MATCH = 1e-9  # a converged step at a target tau, relative (the stepper ends a step at each: load.stops)


class FitError(ConfigError):
    """A fit that cannot start: a parameter that cannot be differentiated, a start that does not run."""


class FitInterrupted(Exception):
    """A forward run ended by a signal (``signal``, its number): the fit ends there (run it again with
    resume to go on)."""

    def __init__(self, reason: str, signal: int):
        super().__init__(reason)
        self.signal = signal


@dataclass
class Evaluation:
    """One forward run at parameter values: its observables and derivatives at the target taus."""

    index: int
    values: dict[str, float]
    id: str
    status: str
    reason: str
    reused: bool
    observed: dict[tuple[float, str], float] = field(default_factory=dict)
    derivatives: dict[tuple[float, str], dict[str, float]] = field(default_factory=dict)

    def residuals(self, fit: Fit) -> np.ndarray:
        """r = sqrt(w) (J - t) / |t| per target value (NaN where the run did not reach the tau)."""
        return np.array([s * (self.observed.get((tau, name), math.nan) - t)
                         for (tau, name, t, _), s in zip(fit.residual_entries(), fit.residual_scale())])

    def jacobian(self, fit: Fit) -> np.ndarray:
        """dr/dp, a row per residual, a column per parameter, from the adjoint's dJ/dp."""
        return np.array([[s * self.derivatives.get((tau, name), {}).get(key, math.nan) for key in fit.keys]
                         for (tau, name, _, _), s in zip(fit.residual_entries(), fit.residual_scale())])

    def objective(self, fit: Fit) -> tuple[float, np.ndarray]:
        """The objective's value (``minimise``: its observables' sum) and its gradient in the
        parameters (NaN where the run did not reach its tau)."""
        tau, names = fit.objective
        value = sum(self.observed.get((tau, name), math.nan) for name in names)
        gradient = sum(np.array([self.derivatives.get((tau, name), {}).get(key, math.nan) for key in fit.keys])
                       for name in names)
        return value, gradient


class _AtTargets:
    """The step observer of a forward run: at each target tau, the observables from the step's row
    and (``keys``) their adjoint derivatives in the parameters, without the differentiability
    checks (the fit's Jacobian is a number where they would say it kinks: a trust region copes);
    with ``closure``, at the step where the flanks first meet the located closure tau and its
    derivatives, taken at the closure bracket's open end (the closure locator's ``open_side``)."""

    def __init__(self, runner: Runner, wanted: dict[float, list[str]], keys: list[str] | None, closure: bool = False,
                 outlines: dict[float, list[MeasuredOutline]] | None = None):
        self.runner, self.wanted, self.keys, self.closure = runner, wanted, keys, closure
        self.outlines = outlines or {}
        self.observed: dict[tuple[float | None, str], float] = {}
        self.derivatives: dict[tuple[float | None, str], dict[str, float]] = {}
        self.rows: list[dict[str, Any]] = []
        self.steps: dict[float, int] = {}  # target tau -> its step's index

    def on_step(self, step: ConvergedStep) -> None:
        self._at_tau(step)
        if self.closure and (None, CLOSURE_TAU) not in self.observed and step.row.get("furrow_closed") == 1.0:
            self._at_closure(step)

    def _at_closure(self, step: ConvergedStep) -> None:
        located = float(step.row[CLOSURE_TAU])
        self.observed[(None, CLOSURE_TAU)] = located
        if self.keys is None:
            return
        opened = next(o for o in self.runner.observers if isinstance(o, ClosureLocator)).open_side
        bisection = self.runner.record.get("closure_bisection")
        bracket = ClosureBracket(located, opened.tau, float(bisection["bracket"][1]) if bisection else step.tau,
                                 step.index)
        sim = self.runner.sim
        after = SolverState.save(sim.problem, step.tau)
        try:
            opened.restore(sim.problem)
            sim.apply_tau(opened.tau)
            rows, meeting = closure_sensitivities(sim, self.keys, bracket, check=False)
        finally:  # the step's own state again, for the steps after it
            after.restore(sim.problem)
            sim.apply_tau(step.tau)
        # the located tau moves in steps of the bisection's resolution as the parameters move (a
        # misfit with a floor, flat between them); where the gap's linearisation at the open end
        # meets 0 is smooth in them and, within the bracket, as close to the meeting
        if math.isfinite(meeting) and opened.tau <= meeting <= bracket.closed:
            self.observed[(None, CLOSURE_TAU)] = meeting
        for row in rows:
            self.derivatives.setdefault((None, CLOSURE_TAU), {})[row["key"]] = float(row["dJ_dp"])
            self.rows.append({**row, "step": step.index, "tau": opened.tau})

    def _at_tau(self, step: ConvergedStep) -> None:
        tau = next((t for t in self.wanted if abs(step.tau - t) <= TAU_MATCH * max(1.0, t)), None)
        if tau is None:
            return
        self.steps[tau] = step.index
        for name in self.wanted[tau]:  # the activation totals are no row's columns: the model's own
            self.observed[(tau, name)] = float(step.row[name] if name in step.row else
                                               observable_value(self.runner.sim, name))
        if tau in self.outlines:
            self._at_outline(tau)
        if self.keys is None or not self.wanted[tau]:
            return
        rows, _ = sensitivities(self.runner.sim, self.keys, self.wanted[tau], check=False)
        for row in rows:
            self.derivatives.setdefault((tau, row["observable"]), {})[row["key"]] = float(row["dJ_dp"])
            self.rows.append({**row, "step": step.index, "tau": step.tau})

    def _at_outline(self, tau: float) -> None:
        """Each measured outline's distances from its computed section (and their derivatives), and
        the computed section written beside the run (:func:`outline_file`: x, y in um) for the
        figure of the fit."""
        sim = self.runner.sim
        for measured in self.outlines[tau]:
            distances, derivatives = outline_sensitivities(sim, measured.points, measured.surface, self.keys,
                                                           measured.z)
            for k, d in enumerate(distances, start=measured.first):
                self.observed[(tau, outline_entry(k))] = float(d)
                if derivatives is not None:
                    self.derivatives[(tau, outline_entry(k))] = derivatives[k - measured.first]
            section = outline_section(sim, measured.surface, measured.z)
            if sim.comm.rank == 0:
                np.savetxt(Path(self.runner.folder) / outline_file(tau, measured), section, delimiter=",",
                           header="x,y", comments="")


def outline_file(tau: float, measured: MeasuredOutline) -> str:
    """A forward run's computed section at a measured outline (x, y in um), in its folder:
    ``outline@<tau>.csv`` for an apical one at the scene's section, else with its surface and z
    (``outline_basal_z120@1.5.csv``)."""
    surface = "" if measured.surface == "apical" else f"_{measured.surface}"
    z = "" if measured.z is None else f"_z{measured.z:g}"
    return f"{OUTLINE}{surface}{z}@{tau:g}.csv"


def forward(fit: Fit, values: dict[str, float], folder: Path, comm: MPI.Comm, adjoint: bool = True,
            index: int = 0, resume: bool = False) -> Evaluation:
    """The forward run at ``values`` into ``folder/runs/<id>`` (collective): its observables at the
    target taus and (``adjoint``) their derivatives, written beside its files (sensitivities.csv, and
    fit_run.json exactly). With ``resume``, a completed run of the same scene there (with its
    fit_run.json) is read back instead of run again."""
    scene, rid = fit.scene_at(values)
    out = folder / RUNS / rid
    scene.output.dir = str(out)
    if resume:
        reused = comm.bcast(_read_back(fit, values, out, scene, rid, adjoint, index) if comm.rank == 0 else None)
        if reused is not None:
            return reused
    try:
        geometric = geometric_keys(scene, fit.keys) if adjoint else []
    except ConfigError as err:
        raise FitError(f"{fit.path}: {err}") from None
    if geometric and (fit.closure or fit.outlines()):
        raise FitError(f"{fit.path}: {geometric[0]} moves the reference body: its derivative is a difference of "
                       f"full runs of the target taus' observables, not of {CLOSURE_TAU} or an outline (use "
                       "jacobian: 2-point)")
    adjoint_keys = [k for k in fit.keys if k not in geometric]
    with lock.holding(out, "fit run", comm):
        runner = Runner(scene, out, comm, warnings=check_scene(scene, comm))
        if adjoint:
            try:
                if adjoint_keys:
                    resolve_keys(runner.sim, adjoint_keys)
                resolve_observables(runner.sim, fit.observables)
            except ConfigError as err:
                runner.writer.close()
                runner.sim.destroy()
                raise FitError(f"{fit.path}: {err}") from None
        at = _AtTargets(runner, fit.wanted(), adjoint_keys if adjoint else None, fit.closure, fit.outlines())
        runner.observers.append(at)
        result = runner.run()
        if geometric and result.status == COMPLETED:
            # no shape derivative: two full runs of the scene per key, to every target tau
            wanted = {tau: names for tau, names in fit.wanted().items() if names}
            for row in differences_of_full_runs(scene, geometric, wanted, at.observed, comm=comm):
                at.derivatives.setdefault((row["tau"], row["observable"]), {})[row["key"]] = float(row["dJ_dp"])
                at.rows.append({**row, "step": at.steps.get(row["tau"], math.nan)})
        if adjoint and comm.rank == 0:
            write_csv(out / SENSITIVITIES_CSV, at.rows)
    if result.interrupted:
        raise FitInterrupted(result.reason, result.signal)
    # rank 0's numbers on every rank, so that every rank's least squares takes the same path
    observed, derivatives = comm.bcast((at.observed, at.derivatives), root=0)
    ev = Evaluation(index, dict(values), rid, result.status, result.reason, False, observed, derivatives)
    if result.status == COMPLETED and comm.rank == 0:
        _save_run(out, ev)
    return ev


def _read_back(fit: Fit, values: dict[str, float], out: Path, scene, rid: str, adjoint: bool,
               index: int) -> Evaluation | None:
    """A finished forward run of this scene in ``out`` read back (rank 0) from its run.json and
    fit_run.json (the numbers exactly as the run gave them), or None to run it again."""
    try:
        record = read_record(out)
        saved = json.loads((out / FIT_RUN).read_text())
        observed = {(_tau(t), str(n)): float(v) for t, n, v in saved["observed"]}
        derivatives: dict[tuple[float | None, str], dict[str, float]] = {}
        for t, n, k, v in saved["derivatives"]:
            derivatives.setdefault((_tau(t), str(n)), {})[str(k)] = float(v)
    except (RecordError, OSError, ValueError, KeyError, TypeError):
        return None
    if record.get("status") != COMPLETED or scene_differences(record.get("scene") or {}, scene.to_dict()):
        return None
    wanted = [(tau, name) for tau, name, _, _ in fit.residual_entries()]
    wanted += [(fit.objective[0], name) for name in fit.objective[1]] if fit.objective else []
    if any(w not in observed for w in wanted) or (adjoint and any(set(fit.keys) - set(derivatives.get(w, {}))
                                                                  for w in wanted)):
        return None
    return Evaluation(index, dict(values), rid, COMPLETED, "", True, observed, derivatives)


def _tau(t: Any) -> float | None:
    return None if t is None else float(t)  # None: the closure tau's entry


def _save_run(out: Path, ev: Evaluation) -> None:
    """fit_run.json: a forward run's numbers at the target taus, for a resumed fit to read back exactly."""
    (out / FIT_RUN).write_text(json.dumps({
        "values": ev.values, "observed": [[t, n, v] for (t, n), v in ev.observed.items()],
        "derivatives": [[t, n, k, v] for (t, n), d in ev.derivatives.items() for k, v in d.items()]}))


@dataclass
class FitResult:
    """What :func:`fit` returns (and ``fit.json`` holds): the fitted values, their standard errors
    and covariance (s^2 (J^T W J)^-1, NaN without residual degrees of freedom), the misfit (the sum
    of squared weighted relative residuals), how the fit ended and every forward run."""

    status: str          # converged, max_runs (the budget spent first), failed (a start that does not run)
    message: str
    folder: Path
    keys: list[str]
    fitted: dict[str, float]
    std_error: dict[str, float]
    covariance: list[list[float]]
    misfit: float  # with ``minimise``: the constraints' violation, sum r^2
    residual_variance: float
    forward_runs: int    # runs made by this call (a resumed fit's earlier ones not counted)
    reused_runs: int     # finished runs read back (resume)
    jacobian: str
    evaluations: list[Evaluation]
    objective: float | None = None  # ``minimise``'s observable at the fitted values

    @property
    def ok(self) -> bool:
        return self.status == "converged"

    @property
    def exit_status(self) -> int:
        return 0 if self.ok else 1


def _objective_column(fit: Fit) -> list[str]:
    return [f"objective_{fit.objective_label}"] if fit.objective else []


def _columns(fit: Fit) -> list[str]:
    entries = [entry_label(tau, name) for tau, name, _, _ in fit.residual_entries()]
    return (["run", "id", "status", "reused", *fit.keys, "misfit", *_objective_column(fit), *entries,
             *(f"residual_{e}" for e in entries), "reason"])


def _row(fit: Fit, ev: Evaluation) -> dict[str, Any]:
    r = ev.residuals(fit)
    entries = [entry_label(tau, name) for tau, name, _, _ in fit.residual_entries()]
    row = {"run": ev.index, "id": ev.id, "status": ev.status, "reused": ev.reused, **ev.values,
           "misfit": float(np.sum(r * r)), "reason": ev.reason}
    for column in _objective_column(fit):
        row[column] = ev.objective(fit)[0]
    for e, (tau, name, _, _), ri in zip(entries, fit.residual_entries(), r):
        row[e] = ev.observed.get((tau, name), math.nan)
        row[f"residual_{e}"] = float(ri)
    return {k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()}


def _write(fit: Fit, folder: Path, evaluations: list[Evaluation], result: dict[str, Any] | None) -> None:
    """fit.csv (every run so far) and, at the end, fit.json (rank 0)."""
    with open(folder / FIT_CSV, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=_columns(fit))
        writer.writeheader()
        for ev in evaluations:
            writer.writerow(_row(fit, ev))
    if result is not None:
        (folder / FIT_JSON).write_text(json.dumps(result, indent=2, default=str))


def confidence(jac: np.ndarray, residuals: np.ndarray) -> tuple[np.ndarray, float]:
    """The covariance s^2 (J^T J)^-1 of the weighted residuals' Jacobian ``jac`` at the fit, and s^2 =
    sum r^2 / (m - n); NaN for both where m <= n (no residual variance) or J^T J is singular."""
    m, n = jac.shape
    if m <= n or not np.all(np.isfinite(jac)):
        return np.full((n, n), math.nan), math.nan
    s2 = float(residuals @ residuals) / (m - n)
    try:
        return s2 * np.linalg.inv(jac.T @ jac), s2
    except np.linalg.LinAlgError:
        return np.full((n, n), math.nan), s2


def fit(source: str | Path | Mapping[str, Any] | Fit, output: str | Path | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
        resume: bool = False, jacobian: str | None = None) -> FitResult:
    """Fit the parameters of a fit file (or a mapping of its keys, or a loaded :class:`Fit`) to its target, into ``output``
    (default ``results/<fit name>``; collective): every forward run in ``runs/<id>``, one row each in
    ``fit.csv``, the result in ``fit.json``. ``resume``: a finished run of the same parameter
    values there is read back, not run again (a fit run again with its start retraces its iterates).
    ``jacobian``: ``adjoint`` (the sensitivities, no extra run) or ``2-point`` (scipy's forward
    differences of full runs); default the fit file's ``jacobian`` (``adjoint`` unless it says).
    Raises :class:`ConfigError` (bad input, :class:`FitError` for a parameter that cannot be
    differentiated or a start whose run fails)."""
    if jacobian is not None and jacobian not in JACOBIANS:  # before the file is read: the argument's own error
        raise ConfigError(f"jacobian: {jacobian!r}: one of {', '.join(JACOBIANS)}")
    fit_ = source if isinstance(source, Fit) else load_fit(source)
    jacobian = fit_.jacobian if jacobian is None else checked_jacobian(fit_.path, jacobian, fit_.objective)
    folder = Path(output or f"results/{fit_.name}")
    keys = fit_.keys
    adjoint = jacobian == "adjoint"
    evaluations: list[Evaluation] = []
    cache: dict[bytes, Evaluation] = {}

    def evaluate(x: np.ndarray) -> Evaluation:
        x = comm.bcast(np.asarray(x, dtype=float), root=0)  # every rank on rank 0's path
        if x.tobytes() in cache:
            return cache[x.tobytes()]
        values = dict(zip(keys, (float(v) for v in x)))
        ev = forward(fit_, values, folder, comm, adjoint, len(evaluations) + 1, resume)
        cache[x.tobytes()] = ev
        evaluations.append(ev)
        misfit = float(np.nansum(ev.residuals(fit_) ** 2)) if ev.status == COMPLETED else math.nan
        logger.info("run %2d%s: %s -> %s, misfit %.6g", ev.index, " (reused)" if ev.reused else "",
                    ", ".join(f"{k} = {v:.8g}" for k, v in values.items()), ev.status, misfit)
        if comm.rank == 0:
            _write(fit_, folder, evaluations, None)
        return ev

    def residuals(x: np.ndarray) -> np.ndarray:
        ev = evaluate(x)
        return ev.residuals(fit_) if ev.status == COMPLETED else np.full(len(fit_.residual_entries()), math.nan)

    def jac(x: np.ndarray, *args) -> np.ndarray:
        return evaluate(x).jacobian(fit_)

    lower = np.array([q.lower for q in fit_.parameters])
    upper = np.array([q.upper for q in fit_.parameters])
    x0 = np.array([q.start for q in fit_.parameters])
    where = [*(f"tau {t:g}" for t in fit_.taus), *([CLOSURE_TAU] if fit_.closure else [])]
    logger.info("fit %s: %s to %d target values (%s); %s Jacobian -> %s", fit_.name, ", ".join(keys),
                len(fit_.residual_entries()), ", ".join(where), jacobian, folder)
    with interrupts.catching(), lock.holding(folder, "fit", comm):
        if comm.rank == 0 and not resume and (folder / RUNS).is_dir():
            shutil.rmtree(folder / RUNS)  # no earlier fit's runs beside this one's
        comm.barrier()
        first = evaluate(x0)
        if first.status != COMPLETED:
            raise FitError(f"{fit_.path}: the forward run at the start values ({first.id}) ended {first.status}: "
                           f"{first.reason}")
        if fit_.closure and (None, CLOSURE_TAU) not in first.observed:
            raise FitError(f"{fit_.path}: the forward run at the start values ({first.id}) does not close by tau "
                           f"{fit_.scene_at(dict(zip(keys, x0)))[0].load.tau_end:g}: {CLOSURE_TAU} has no value to fit "
                           "(raise load.tau_end, or start nearer)")
        if fit_.objective:
            x, status, message = _least_objective(fit_, evaluate, lambda: len(evaluations), x0, lower, upper, comm)
        else:
            # 2-point: a relative step of 1e-6, far above the runs' Newton tolerance (scipy's default, 1.5e-8,
            # would difference the solver's round-off)
            solution = least_squares(residuals, x0, jac=jac if adjoint else "2-point", bounds=(lower, upper),
                                     method="trf", x_scale=upper - lower, max_nfev=fit_.max_runs,
                                     diff_step=None if adjoint else FD_STEP)
            x, message = solution.x, str(solution.message)
            status = "converged" if solution.status > 0 else "max_runs" if solution.status == 0 else "failed"
        best = evaluate(x)
        r = best.residuals(fit_)
        if fit_.objective:  # a constrained minimum has no residual variance to speak of
            covariance, s2 = np.full((len(keys),) * 2, math.nan), math.nan
        else:
            covariance, s2 = confidence(best.jacobian(fit_) if adjoint else solution.jac, r)
        result = FitResult(status, message, folder, keys, dict(zip(keys, map(float, x))),
                           dict(zip(keys, (float(math.sqrt(c)) if c >= 0 else math.nan for c in np.diag(covariance)))),
                           covariance.tolist(), float(r @ r), s2, sum(not e.reused for e in evaluations),
                           sum(e.reused for e in evaluations), jacobian, evaluations,
                           best.objective(fit_)[0] if fit_.objective else None)
        if comm.rank == 0:
            _write(fit_, folder, evaluations, _record(fit_, result, best))
            if fit_.outlines():
                mirrored = fit_.scene_at(result.fitted)[0].geometry.symmetry != "full"
                draw_outlines(fit_.outlines(), folder / RUNS / best.id, mirrored, folder, outline_file)
        comm.barrier()
    said = (", ".join(f"{k} = {v:.6g} +- {result.std_error[k]:.2g}" for k, v in result.fitted.items())
            if math.isfinite(s2) else ", ".join(f"{k} = {v:.6g}" for k, v in result.fitted.items())
            + (f"; {fit_.objective_label} {result.objective:.6g}" if fit_.objective else
               f" (no confidence: {len(r)} residuals in {len(keys)} parameters leave no residual variance)"))
    logger.info("fit %s %s after %d forward runs (%d reused): %s; misfit %.3g", fit_.name, status,
                result.forward_runs, result.reused_runs, said, result.misfit)
    return result


class _OutOfRuns(Exception):
    """A ``minimise`` asked for a new forward run with ``max_runs`` made."""


def _least_objective(fit_: Fit, evaluate, runs_made, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                     comm: MPI.Comm) -> tuple[np.ndarray, str, str]:
    """The least objective that meets the targets (SLSQP): (the parameters, status, message).

    A forward run that fails, or whose objective, constraints or derivatives are not all numbers
    (a closure target it does not reach), is given a merit far above any run's (``FAILED_MERIT``:
    the objective and each constraint that, over their start values), so that SLSQP's line search
    steps back from it, towards its last iterate, as from any poor step. At most ``max_runs``
    forward runs are made (a new one asked for beyond them ends the fit at the last iterate)."""
    span = upper - lower
    start = evaluate(x0)
    scale = abs(start.objective(fit_)[0]) or 1.0
    seen: dict[bytes, Evaluation | None] = {}  # scaled point -> its run, None where it is of no use

    def usable(ev: Evaluation) -> bool:
        if ev.status != COMPLETED:
            return False
        value, gradient = ev.objective(fit_)
        return bool(np.isfinite(value) and np.all(np.isfinite(gradient)) and np.all(np.isfinite(ev.residuals(fit_)))
                    and np.all(np.isfinite(ev.jacobian(fit_))))

    def at(z: np.ndarray) -> Evaluation | None:
        z = comm.bcast(np.clip(z, 0.0, 1.0), root=0)  # every rank decides on rank 0's point
        key = z.tobytes()
        if key not in seen:
            if runs_made() >= fit_.max_runs:
                raise _OutOfRuns
            ev = evaluate(lower + span * z)
            seen[key] = ev if usable(ev) else None
        return seen[key]

    def objective(z: np.ndarray) -> tuple[float, np.ndarray]:
        ev = at(z)
        if ev is None:
            return FAILED_MERIT, np.zeros(len(z))
        value, gradient = ev.objective(fit_)
        return value / scale, gradient * span / scale

    def constraints(z: np.ndarray) -> np.ndarray:
        ev = at(z)
        return ev.residuals(fit_) if ev is not None else np.full(len(fit_.residual_entries()), FAILED_MERIT)

    def constraint_jacobian(z: np.ndarray) -> np.ndarray:
        ev = at(z)
        if ev is None:
            return np.zeros((len(fit_.residual_entries()), len(z)))
        accepted[:] = np.clip(z, 0.0, 1.0)  # SLSQP asks the constraints' gradient at its iterates
        return ev.jacobian(fit_) * span

    z = (x0 - lower) / span
    accepted = z.copy()
    status, message = "failed", "no start of SLSQP"
    for restart in range(MINIMISE_RESTARTS + 1):
        try:
            solution = minimize(objective, z, jac=True, method="SLSQP", bounds=[(0.0, 1.0)] * len(x0),
                                constraints=[{"type": "eq", "fun": constraints, "jac": constraint_jacobian}],
                                options={"maxiter": fit_.max_runs, "ftol": OBJECTIVE_TOLERANCE})
        except _OutOfRuns:
            status, message, z = "max_runs", f"{fit_.max_runs} forward runs made (max_runs)", accepted.copy()
            break
        status = "converged" if solution.success else "max_runs" if solution.status == 9 else "failed"
        message = str(solution.message)
        z = np.clip(solution.x, 0.0, 1.0)
        ev = at(z)
        if ev is None:  # SLSQP ended on a run of no use: the fit ends at its last iterate instead
            status, message = "failed", f"{message}, but the forward run there failed"
            z = accepted.copy()
            break
        if status != "converged":
            break
        # SLSQP may say it converged where it is not a minimum (its quasi-Newton Hessian spoilt by runs
        # that failed or have no furrow): the KKT condition at its answer, from the adjoint
        # derivatives, decides; if it does not hold, SLSQP starts again there with a fresh Hessian
        stationarity = kkt_residual(objective(z)[1], ev.jacobian(fit_) * span, z)
        if stationarity <= KKT_TOLERANCE:
            break
        status = "failed"
        message = (f"{message}, but its answer is no constrained minimum: the KKT residual there is "
                   f"{stationarity:.3g} (> {KKT_TOLERANCE:g}) after {restart + 1} start{'s' if restart else ''} of "
                   "SLSQP; bound the parameters to where the scene runs")
        logger.info("minimise: no constrained minimum (KKT residual %.3g); SLSQP again from there", stationarity)
    failed = sum(ev is None for ev in seen.values())
    if failed:
        message = f"{message} (stepped back from {failed} forward run{'s' if failed > 1 else ''} of no use)"
    return lower + span * z, status, message


def kkt_residual(gradient: np.ndarray, jacobian: np.ndarray, z: np.ndarray) -> float:
    """How far parameters ``z`` (scaled to their bounds, [0, 1]) are from a KKT point of the least
    objective with equality constraints: with the multipliers that best fit the free parameters'
    stationarity (least squares), the Lagrangian's gradient over the objective gradient's size, its
    free components and, at a bound, its component pointing into the bounds (a bound that holds
    the objective up, wrongly)."""
    free = (z > BOUND_TOUCH) & (z < 1 - BOUND_TOUCH)
    multipliers = (np.linalg.lstsq(jacobian[:, free].T, -gradient[free], rcond=None)[0] if free.any()
                   else np.zeros(len(jacobian)))
    lagrangian = gradient + jacobian.T @ multipliers
    wrong = np.where(free, lagrangian, np.where(z <= BOUND_TOUCH, np.minimum(lagrangian, 0.0),
                                                np.maximum(lagrangian, 0.0)))
    return float(np.linalg.norm(wrong) / max(np.linalg.norm(gradient), 1e-300))


def _record(fit_: Fit, result: FitResult, best: Evaluation) -> dict[str, Any]:
    return {
        "name": fit_.name, "status": result.status, "message": result.message, "jacobian": result.jacobian,
        "parameters": {q.key: {"start": q.start, "lower": q.lower, "upper": q.upper, "fitted": result.fitted[q.key],
                               "std_error": result.std_error[q.key]} for q in fit_.parameters},
        "covariance": result.covariance,
        "confidence": "the covariance s^2 (J^T W J)^-1 of the problem linearised at the fit: J the observables' "
                      "Jacobian in the parameters (adjoint), W the weights over the targets squared, s^2 = misfit / "
                      "(m - n) the residual variance of m residuals in n parameters (null where m <= n)",
        "misfit": result.misfit, "residual_variance": result.residual_variance,
        "residuals": len(fit_.residual_entries()), "forward_runs": result.forward_runs,
        "reused_runs": result.reused_runs, "best_run": f"{RUNS}/{best.id}",
        "target": [{"tau": t.tau, **t.values, "weight": t.weights} for t in fit_.targets],
        "objective": {"observables": list(fit_.objective[1]), "tau": fit_.objective[0], "fitted": result.objective,
                      "method": "SLSQP: the least sum of the observables with the targets as equality constraints"}
        if fit_.objective else None,
        "fitted_observables": {entry_label(tau, name): best.observed.get((tau, name)) for tau, name, _, _ in
                               fit_.residual_entries()},
    }
