"""Running a study: its cases one after another in this process, or side by side as processes.

Owns running one case into its folder (from the start, or going on from its checkpoint),
recording a case whose set-up failed or whose process died, the case command line of
``--jobs`` (each ``[mpirun -n ranks] python -m vfurrow_fenicsx study STUDY --case K``), the
progress lines and the closing count of the cases by status, ``--strict``'s check of every
case's PETSc options before any case runs, and :func:`run_study`. A failed case (or one stopped
at the model's limit) is recorded and never stops a study; while a case runs, every
warning names it (``logs.naming_case``). A signal (``runs.interrupts``) does stop a study: the
running cases end ``interrupted`` (``--jobs``: each process is sent SIGTERM), ``--resume`` goes on
with them, and the exit status is 128 + its number. A whole study holds its folder's lock
(``runs.lock``), each case its case folder's.
"""

from __future__ import annotations

import logging
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from collections import deque
from pathlib import Path
from typing import Any

import yaml

from ..config import ConfigError, Scene
from ..logs import naming_case
from ..results import read_record
from ..runs import interrupts, lock
from ..runs.files import write_record
from ..runs.output import RunWriter, versions
from ..runs.runner import INPUT_ERRORS, ResumeError, petsc_option_warnings, run
from ..runs.runner import resume as resume_run
from ..runs.statuses import (  # noqa: F401 - count_statuses: re-exported
    COMPLETED,
    EXIT_STATUS,
    FAILED,
    MISSING,
    STATUSES,
    count_statuses,
    study_exit_status,
)
from ..solver.errors import SolverOptionsError, internal_error_reason
from .file import Case, Study
from .folder import SCENE_COPY, case_folder, case_scene, is_done, is_resumable, listed_study, prepare, write_summary, write_text

logger = logging.getLogger(__name__)


def run_case(case: Case, out: Path, comm=None, resume: bool = False) -> tuple[str, str]:
    """Run one case into its folder (emptied first) on ``comm``; (status, reason). With
    ``resume`` an interrupted run of the case (:func:`is_resumable`) goes on from its
    checkpoint instead (``run --resume``). Never raises for a failed case: a set-up that fails
    (PETSc options, mesh, a bug) is recorded as failed."""
    from mpi4py import MPI

    comm = comm or MPI.COMM_WORLD
    with lock.holding(case_folder(out, case), "study case", comm):
        return _run_case(case, out, comm, resume)


def _run_case(case: Case, out: Path, comm, resume: bool) -> tuple[str, str]:
    folder = case_folder(out, case)
    scene = case_scene(case, out)
    if resume and comm.bcast(is_resumable(case, out) if comm.rank == 0 else None, root=0):
        try:
            result = resume_run(folder, (), comm)
            return result.status, result.reason
        except ResumeError as err:  # e.g. a checkpoint of another mesh: from the start, then
            logger.warning("case %s cannot be resumed (%s); running it from the start", case.id, err)
        except Exception as err:  # the case fails, the study goes on
            return _record_setup_failure(folder, scene, comm, err, 0.0)
    if comm.rank == 0:
        for path in folder.iterdir():  # no stale files of an earlier attempt; the lock stays
            if path.name != lock.NAME:
                shutil.rmtree(path) if path.is_dir() else path.unlink()
        write_text(folder / SCENE_COPY, yaml.safe_dump(scene.to_dict(), sort_keys=False))
    comm.barrier()
    t0 = time.perf_counter()
    try:
        result = run(scene, folder, comm)
        return result.status, result.reason
    except Exception as err:  # the case fails, the study goes on
        return _record_setup_failure(folder, scene, comm, err, time.perf_counter() - t0)


def _record_setup_failure(folder: Path, scene: Scene, comm, err: Exception, wall: float) -> tuple[str, str]:
    """A case whose run could not be set up: its run.json and run.log say why; (status, reason)."""
    known = isinstance(err, INPUT_ERRORS)
    reason = str(err) if known else internal_error_reason(err)
    writer = RunWriter(folder, comm, write_xdmf=False)
    writer.record.update(status=FAILED, reason=reason, scene=scene.to_dict(), versions=versions(),
                         mpi_size=comm.size, wall_time=wall, converged_steps=0,
                         tau_reached=0.0, steps=[], failed_attempts=[])
    if not known:
        writer.record["traceback"] = traceback.format_exc()
    writer.write_record()
    with writer.log_file():
        logger.error("set-up failed: %s\n%s", reason, writer.record.get("traceback", ""), extra={"file_only": True})
    writer.close()
    return FAILED, reason


def _progress(k: int, n: int, case: Case, status: str, seconds: float, started: float) -> None:
    elapsed = time.perf_counter() - started
    logger.info("[%d/%d] %s %s in %.1f s; about %.0f s left", k, n, case.id, status, seconds, elapsed / k * (n - k))


def _run_here(listed: Study | None, todo: list[Case], out: Path, comm, resume: bool = False) -> None:
    started = time.perf_counter()
    for k, case in enumerate(todo, 1):
        if interrupts.pending(comm):
            return
        t0 = time.perf_counter()
        with naming_case(case.id):
            status, reason = run_case(case, out, comm, resume)
        if comm.rank == 0:
            write_summary(listed, out)
        comm.barrier()
        _progress(k, len(todo), case, status, time.perf_counter() - t0, started)
        if status != COMPLETED:
            logger.warning("case %s %s: %s", case.id, status, reason)


def case_command(study: Study, out: Path, case: Case) -> list[str]:
    """The command line that runs one case as its own process (with mpirun beside the Python
    interpreter when the study asks for more than one rank)."""
    cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", str(study.path), "--case", case.id, "--output", str(out), "-q"]
    if study.ranks == 1:
        return cmd
    mpirun = Path(sys.executable).parent / "mpirun"
    found = str(mpirun) if mpirun.is_file() else shutil.which("mpirun")
    if found is None:
        raise ConfigError(f"ranks: {study.ranks} needs mpirun; none beside {sys.executable} or on PATH")
    return [found, "-n", str(study.ranks), *cmd]


def _record_crash(case: Case, out: Path, returncode: int, output: str) -> str:
    """A case process that died without finishing its record: say so in its run.json."""
    folder = case_folder(out, case)
    record = read_record(folder) or {"scene": case_scene(case, out).to_dict(), "steps": [], "failed_attempts": []}
    if record.get("status") in STATUSES:
        return record["status"]
    last = next((line for line in reversed(output.strip().splitlines()) if line.strip()), "no output")
    record.update(status=FAILED, reason=f"the case's process exited with status {returncode}: {last.strip()}")
    folder.mkdir(parents=True, exist_ok=True)
    write_record(folder, record)
    return FAILED


def _run_processes(study: Study, listed: Study, todo: list[Case], out: Path, jobs: int, resume: bool = False) -> None:
    started = time.perf_counter()
    pending: deque[Case] = deque(todo)
    running: dict[subprocess.Popen, tuple[Case, float, Any]] = {}
    finished = 0
    try:
        while (pending or running) and not interrupts.received():
            while pending and len(running) < jobs:
                case = pending.popleft()
                log = tempfile.TemporaryFile(mode="w+")
                cmd = case_command(study, out, case) + (["--resume"] if resume else [])  # --resume: go on too
                logger.debug("starting %s", " ".join(cmd))
                proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, text=True)
                running[proc] = (case, time.perf_counter(), log)
            time.sleep(0.05)
            for proc in [p for p in running if p.poll() is not None]:
                case, t0, log = running.pop(proc)
                log.seek(0)
                output = log.read()
                log.close()
                if output.strip():
                    logger.debug("case %s said:\n%s", case.id, output.rstrip())
                if proc.returncode not in EXIT_STATUS.values():  # a run's own: its record says how it ended
                    _record_crash(case, out, proc.returncode, output)
                record = read_record(case_folder(out, case))
                status = str(record.get("status", MISSING))
                write_summary(listed, out)
                finished += 1
                _progress(finished, len(todo), case, status, time.perf_counter() - t0, started)
                if status != COMPLETED:
                    logger.warning("case %s %s: %s", case.id, status, record.get("reason", ""))
    finally:
        # interrupted: SIGTERM ends each case still running at its last converged step
        # (run.json "interrupted"), which --resume goes on from
        for proc in running:
            proc.terminate()
        for proc, (_, _, log) in running.items():
            proc.wait()
            log.close()


def check_options_strictly(cases: list[Case], comm) -> None:
    """``--strict``: a :class:`SolverOptionsError` naming the case for every PETSc option of any
    case that PETSc does not read, before any case runs (each set of options probed once)."""
    lines: list[str] = []
    probed: dict[str, list[str]] = {}
    for case in cases:
        key = repr(sorted(case.scene.solver.petsc_options.items()))
        if key not in probed:
            try:
                probed[key] = petsc_option_warnings(case.scene, comm)
            except SolverOptionsError as err:
                raise SolverOptionsError(f"case {case.id}: {err}") from None
        lines += [f"case {case.id}: {line} (--strict)" for line in probed[key]]
    if lines:
        raise SolverOptionsError("\n".join(lines))


def run_study(study: Study, out: Path, jobs: int | None = None, resume: bool = False, case: str | None = None,
              strict: bool = False) -> int:
    """Run a study (or one case of it) into ``out``; the exit status
    (``runs.runner.study_exit_status``): 0 when every case (the one case) completed, 3 when every
    case completed or stopped at the model's limit, 1 when any failed (or was interrupted on its
    own, or is missing), 128 + N when signal N stopped it. ``study`` may hold only some of its
    file's cases (``dataclasses.replace(study, cases=...)``): those run, the exit status is
    theirs, and summary.csv lists every case of the file (:func:`listed_study`). Raises
    :class:`ConfigError` for bad input (``lock.FolderBusyError`` for a study folder another
    study writes into; with ``strict``, :class:`SolverOptionsError` for PETSc options PETSc does
    not read)."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    out = Path(out)
    one = study.case(case) if case is not None else None
    if strict:
        check_options_strictly([one] if one is not None else study.cases, comm)
    if one is None and jobs is not None and comm.size > 1:
        raise ConfigError("--jobs starts its own processes (each with the study's ranks); run it without mpirun")
    if one is None and jobs is not None and jobs < 1:
        raise ConfigError(f"--jobs {jobs}: at least 1")
    with interrupts.catching():
        if one is not None:  # one case of a study that others may run side by side (a job array): its folder's lock
            return _run_one(study, one, out, comm, resume)
        with lock.holding(out, "study", comm):
            status = _run_all(study, out, comm, jobs, resume)
    return status


def _signal(comm) -> int:
    """The signal that stopped the study (0: none), said as a warning; collective."""
    signum = interrupts.pending(comm)
    if signum:
        logger.warning("study interrupted by %s; run it again with --resume to go on", interrupts.name(signum))
    return signum


def _run_one(study: Study, one: Case, out: Path, comm, resume: bool) -> int:
    if comm.rank == 0:
        prepare(study, out)
        listed = listed_study(study, out)
    comm.barrier()
    done = comm.bcast(is_done(one, out) if resume and comm.rank == 0 else False, root=0)
    t0 = time.perf_counter()
    if done:
        status = done
        logger.info("%s %s before: skipped", one.id, status)
    else:
        with naming_case(one.id):
            status, reason = run_case(one, out, comm, resume)
        logger.info("%s %s in %.1f s", one.id, status, time.perf_counter() - t0)
        if status != COMPLETED:
            logger.warning("case %s %s: %s", one.id, status, reason)
    if comm.rank == 0:
        write_summary(listed, out)
    comm.barrier()
    return study_exit_status([status], _signal(comm))


def _run_all(study: Study, out: Path, comm, jobs: int | None, resume: bool) -> int:
    listed = None
    if comm.rank == 0:
        prepare(study, out)
        listed = listed_study(study, out)
    comm.barrier()
    # by id: a study of some of its file's cases holds them at other positions than their indices
    ids = set(comm.bcast([c.id for c in study.cases if not (resume and is_done(c, out))] if comm.rank == 0 else None,
                         root=0))
    todo = [c for c in study.cases if c.id in ids]
    skipped = len(study.cases) - len(todo)
    going_on = comm.bcast(sum(is_resumable(c, out) for c in todo) if resume and comm.rank == 0 else 0, root=0)
    subprocesses = jobs is not None or (study.ranks > 1 and comm.size == 1)
    how = (f"{jobs or 1} at a time as processes of {study.ranks} rank(s)" if subprocesses
           else f"one after another in this process on {comm.size} rank(s)")
    some = comm.bcast(f" of {len(listed.cases)}" if comm.rank == 0 and listed is not study else "", root=0)
    logger.info("study %s: %d%s cases%s; running %d%s, %s -> %s", study.name, len(study.cases), some,
                f" ({skipped} completed or stopped before, skipped)" if skipped else "", len(todo),
                f" ({going_on} interrupted: resumed from their checkpoints)" if going_on else "", how, out)
    t0 = time.perf_counter()
    if comm.rank == 0:
        write_summary(listed, out)
    statuses = None
    try:
        if subprocesses:
            _run_processes(study, listed, todo, out, jobs or 1, resume)
        else:
            _run_here(listed, todo, out, comm, resume)
    finally:  # interrupted too: the summary says what there is
        if comm.rank == 0:
            by_id = dict(zip([c.id for c in listed.cases], write_summary(listed, out)))
            statuses = [by_id[c.id] for c in study.cases]  # this study's cases only, not the others listed
    statuses = comm.bcast(statuses, root=0)
    logger.info("study %s: %d cases: %s, in %.1f s -> %s", study.name, len(statuses), count_statuses(statuses),
                time.perf_counter() - t0, out / "summary.csv")
    return study_exit_status(statuses, _signal(comm))
