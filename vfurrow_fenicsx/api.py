"""The library: what the command line does, in a few Python calls.

Owns the public Python API, which the command line (``cli``) itself uses::

    import vfurrow_fenicsx as vf

    vf.log_to_console()                             # progress on the console, as the command line's
    scene = vf.load_scene("configs/smoke.yaml", ["active.alpha=6"], preset="fast")
    scene = vf.load_scene({"geometry": {"dimension": 2}, "active": {"alpha": 4}})  # a mapping
    result = vf.run(scene, "results/a6")            # RunResult: status, reason, rows, record
    result = vf.resume("results/a6", ["load.tau_end=2.2"])
    folder = vf.read_run("results/a6")              # RunFolder: observables, record, sections
    folder.observables["h_over_g"], folder.closure_tau, folder.section("apical")
    study = vf.run_study("configs/studies/alpha_2d.yaml", "results/alpha_2d")
    study.ok, study.summary()[0]["h_over_g"], study.runs()
    sens = vf.sensitivity("results/a6", ["active.alpha", "material.nu"])  # -> results/a6/sensitivities.csv
    sens.rows[0]["dJ_dp"], sens.rows[0]["normalised"], sens.rows[0]["differentiable"]
    fitted = vf.fit("configs/fits/alpha_2d.yaml", "results/fit_alpha_2d")  # -> fit.csv, fit.json, runs/<id>/
    fitted.ok, fitted.fitted["active.alpha"], fitted.std_error["active.alpha"], fitted.misfit, fitted.forward_runs

Every function raises :class:`ConfigError` (or another of ``INPUT_ERRORS``: also a folder
another process writes into, or one holding another scene's completed run unless
``run(..., overwrite=True)``) for input that cannot be run, and returns a result, never
raises, for a run that does not complete: status ``stopped`` at a located limit of the model
(``result.stopped``; its record's ``limit`` names it), ``failed`` (``result.failed``), or
``interrupted`` with ``signal`` when SIGTERM, SIGINT or SIGHUP stopped it (a script's loop
should stop on it); ``result.exit_status`` is the command line's (docs/guide/running.md, "Statuses
and exit codes"). Under MPI, call them on
every rank (``mpirun -n N python script.py``).

Reading needs no solver: ``read_run``, ``load_study``, ``load_scene`` and a ``StudyResult``'s
``summary`` and ``runs`` work with the reading set alone (numpy, h5py, matplotlib, pyyaml,
pydantic); ``run``, ``resume``, ``run_study`` (and ``RunResult``, ``ResumeError``,
``INPUT_ERRORS``) import ``runs.runner``, and with it dolfinx, on first use; ``sensitivity``
(and ``SensitivityResult``, ``SensitivityError``) import ``runs.sensitivity`` likewise, ``fit`` (and
``FitResult``, ``FitError``) ``fitting.runner``; ``load_fit`` reads a fit file without the solver.
"""

from __future__ import annotations

import copy
import csv
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .config import ConfigError, Scene, apply_override, parse_overridden, read_scene_data
from .fitting.file import Fit, load_fit
from .logs import setup_logging
from .results import ResultsError, RunFolder, read_run
from .runs.statuses import COMPLETED, EXIT_STATUS, STOPPED
from .study.file import Study, load_study
from .study.folder import SUMMARY, case_folder

if TYPE_CHECKING:  # at run time from __getattr__, on first use
    from .fitting.runner import FitError, FitResult, fit
    from .runs.runner import INPUT_ERRORS, ResumeError, RunResult, resume, run
    from .runs.sensitivity import SensitivityError, SensitivityResult, sensitivity

__all__ = ["ConfigError", "Fit", "FitError", "FitResult", "INPUT_ERRORS", "ResultsError", "ResumeError", "RunFolder",
           "RunResult", "Scene", "SensitivityError", "SensitivityResult", "Study", "StudyResult", "fit", "load_fit",
           "load_scene", "load_study", "log_to_console", "read_run", "resume", "run", "run_study", "sensitivity"]

RUNNER = ("INPUT_ERRORS", "ResumeError", "RunResult", "resume", "run")
"""``runs.runner``'s names the library gives as its own, imported on first use: reading a run or
a study (``read_run``, ``load_study``, ``StudyResult``) needs no solver."""

SENSITIVITY = ("SensitivityError", "SensitivityResult", "sensitivity")
"""``runs.sensitivity``'s names the library gives as its own, imported on first use (the solver)."""

FIT = ("FitError", "FitResult", "fit")
"""``fitting.runner``'s names the library gives as its own, imported on first use (the solver, scipy)."""


def __getattr__(name: str):
    if name in RUNNER:
        from .runs import runner

        return getattr(runner, name)
    if name in SENSITIVITY:
        from .runs import sensitivity

        return getattr(sensitivity, name)
    if name in FIT:
        from .fitting import runner as fit_runner

        return getattr(fit_runner, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(RUNNER) | set(SENSITIVITY) | set(FIT))


def log_to_console(verbosity: int = 0) -> None:
    """Show the package's log on the console, as the command line does (rank 0 only): its
    progress (each load step, the closure, the ending; 0), Newton's iterations too (1) or only
    warnings and errors (-1). A library leaves logging to its caller, so without this call (or
    a logging configuration of the caller's own) a run is silent but for its warnings."""
    setup_logging(verbosity)


def load_scene(source: str | Path | dict[str, Any] | None = None, overrides: list[str] | tuple[str, ...] = (),
               preset: str | None = None) -> Scene:
    """A validated scene from a YAML file (its ``base:`` scenes merged), a mapping of sections,
    or the defaults (None), with ``--set``-style overrides and a preset (``fast``, ``default``,
    ``accurate``, ``converged``, ``paper``: ``config.presets.PRESETS``; keys the scene sets itself
    win over the preset's). :class:`ConfigError` names the offending key."""
    if source is None:
        data: dict[str, Any] = {}
    elif isinstance(source, dict):
        data = copy.deepcopy(source)
    else:
        data = read_scene_data(source)
    if preset is not None:
        apply_override(data, f"preset={preset}")
    return parse_overridden(data, overrides)


@dataclass
class StudyResult:
    """A study's outcome: its exit status (0 when every case completed, 3 when every case completed
    or stopped at the model's limit, 1 when any failed, 128 + N for signal N), the study and its folder."""

    status: int
    study: Study
    folder: Path

    @property
    def ok(self) -> bool:
        """Every case completed."""
        return self.status == EXIT_STATUS[COMPLETED]

    @property
    def finished(self) -> bool:
        """Every case completed or stopped at the model's limit: none failed, none was interrupted."""
        return self.status in (EXIT_STATUS[COMPLETED], EXIT_STATUS[STOPPED])

    def statuses(self) -> dict[str, str]:
        """The status of each case of :attr:`study` by case id, as summary.csv says it (``completed``,
        ``stopped``, ``failed``, ``interrupted``, or ``missing`` for a case not run)."""
        ids = {case.id for case in self.study.cases}
        return {row["case"]: row["status"] for row in self.summary() if row["case"] in ids}

    def summary(self) -> list[dict[str, str]]:
        """summary.csv: one row per case (text, as written; numbers through ``results.number``); for a
        study of some of its file's cases, a row for every case of the file."""
        with open(self.folder / SUMMARY, newline="") as f:
            return list(csv.DictReader(f))

    def runs(self) -> dict[str, RunFolder]:
        """Each case's run folder read back, by case id (cases that wrote nothing are left out)."""
        out = {}
        for case in self.study.cases:
            try:
                out[case.id] = read_run(case_folder(self.folder, case))
            except ResultsError:
                continue
        return out


def run_study(study: str | Path | Study, output: str | Path | None = None, jobs: int | None = None,
              resume: bool = False, case: str | int | None = None, strict: bool = False) -> StudyResult:
    """Run a study file (or a loaded :class:`Study`, which may hold only some of its cases:
    ``dataclasses.replace(study, cases=study.cases[3:5])``) into ``output`` (default
    ``results/<study name>``): every case, or only ``case`` (index or id); ``jobs`` cases side
    by side as processes; ``resume`` skips completed cases and goes on with interrupted ones;
    ``strict``: PETSc options that PETSc does not read stop the study before any case runs."""
    from .study.runner import run_study as run_cases  # the solver, only when cases are run

    if not isinstance(study, Study):
        study = load_study(study)
    folder = Path(output or f"results/{study.name}")
    status = run_cases(study, folder, jobs, resume, None if case is None else str(case), strict)
    return StudyResult(status, study, folder)
