"""Runner: one run of a scene, from its first step or resumed from its checkpoint.

Owns a run: the model it builds (:class:`~vfurrow_fenicsx.model.simulation.Simulation`),
the load stepper that steps it, the step observers it notifies after every converged step
(in order: the observables, the closure locator, the checks, the output, the checkpoint, the
progress line), the
run's record from start to finish (through its writer, ``output.RunWriter``), what the run
returns (:class:`RunResult`), :func:`run` and :func:`resume`, the statuses a run ends with and
their exit statuses (:data:`STATUSES`, :data:`EXIT_STATUS`), which exceptions are the
input's fault rather than a failed run (:data:`INPUT_ERRORS`), and the warnings before a run
(:func:`check_scene`: unread PETSc options, :data:`KNOWN_TO_FAIL`). A run holds its folder's lock
(``lock``) and ends on a signal where a failure would (``interrupts``): status
``interrupted``, the last converged step checkpointed and written. A run that reaches a located
limit of the model (a :class:`~vfurrow_fenicsx.solver.errors.ModelLimit`) ends ``stopped``,
told apart from ``failed`` by the exception's type, never by its text. The simulation does not know
its runner: the observers read the model, and the model is never written into.

Resuming is "load, then step on": the scene is run.json's (a resume may change ``load.*``
keys, nothing else), the model is built anew, the checkpoint's state is put into it and
the load stepper goes on from the checkpoint's tau, step size and cuts. What the run wrote
after its checkpoint (a row, a written time, a step's record of a step that was being
recorded when the run was killed) is cut back, so every file holds each step once. The
XDMF series goes on in ``solution.xdmf`` when its mesh is this run's (whatever the rank
count), else in ``solution_resumed_<n>.xdmf`` (``series``); run.json keeps the
earlier record and lists the resumptions under ``resumed``.
"""

from __future__ import annotations

import copy
import datetime
import logging
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from mpi4py import MPI

from ..config import ConfigError, Scene, apply_override, default_petsc_options, parse_scene
from ..model.geometry import MeshGenerationError
from ..model.simulation import Simulation
from ..solver.bordered import StepRecord, unread_options
from ..solver.errors import ModelLimit, SolverDivergedError, SolverOptionsError, internal_error_reason, reason_text
from ..solver.stepping import SteppingInterrupted, StopStepping
from . import checkpoint as ckpt
from . import checks, interrupts, lock
from .closure import ClosureLocator
from .collective import read_on_rank0
from .columns import NEGATIVE_DIRECTIONS
from .files import SOLUTION, RecordError, read_record, structure_name
from .memory import reset_peak_memory
from .observables import StepObservables
from .output import RunWriter, clear_earlier_run, versions
from .series import same_mesh, truncate_series
from .statuses import (  # noqa: F401 - EXIT_INPUT, STATUSES, study_exit_status: re-exported
    COMPLETED,
    EXIT_INPUT,
    EXIT_STATUS,
    FAILED,
    INTERRUPTED,
    RUNNING,
    STATUSES,
    STOPPED,
    exit_status,
    study_exit_status,
)

logger = logging.getLogger(__name__)

INPUT_ERRORS = (ConfigError, SolverOptionsError, MeshGenerationError)
"""What the input is to blame for (exit status 2), not a failed run: a bad scene or key, PETSc
options that PETSc refuses, a mesh that cannot be built. A resume that cannot be made
(:class:`ResumeError`), a folder another process writes into (``lock.FolderBusyError``) and
one that holds another scene's completed run (:class:`FolderTakenError`) are config errors."""


@dataclass
class RunResult:
    """What a run returns: its status (:data:`STATUSES`: ``completed``, ``stopped`` at the
    model's limit, ``failed``, or ``interrupted`` by ``signal``, its number), the reason of a
    stop, a failure or an interruption, its folder, every converged step's observables and the
    run's record (run.json; a stopped run's ``limit`` names the limit)."""

    status: str
    reason: str
    folder: Path
    rows: list[dict[str, float]]
    record: dict
    signal: int = 0

    @property
    def ok(self) -> bool:
        """The run reached load.tau_end (status ``completed``)."""
        return self.status == COMPLETED

    @property
    def completed(self) -> bool:
        return self.status == COMPLETED

    @property
    def stopped(self) -> bool:
        """The run ended at a located limit of the model (``limit`` in its record), not by a failure."""
        return self.status == STOPPED

    @property
    def failed(self) -> bool:
        return self.status == FAILED

    @property
    def interrupted(self) -> bool:
        return self.status == INTERRUPTED

    @property
    def exit_status(self) -> int:
        """The command line's exit status for this run (:data:`EXIT_STATUS`)."""
        return exit_status(self.status, self.signal)


@dataclass
class ConvergedStep:
    """One converged load step as the step observers see it; ``row`` is filled by the observables."""

    index: int          # 1, 2, ...: the step's number in the run
    tau: float
    record: StepRecord
    last: bool          # the run's last step: it reached load.tau_end, or the run stops here
    row: dict[str, float] = field(default_factory=dict)
    stop: str = ""      # why the run ends at this step although tau_end is not reached ("" = it goes on)


class StepObserver(Protocol):
    """What the runner notifies after every converged step (an exception stops the run)."""

    def on_step(self, step: ConvergedStep) -> None: ...


class ResumeError(ConfigError):
    """A folder that cannot be resumed, or a change a resume may not make (bad input: exit 2)."""


class FolderTakenError(ConfigError):
    """The output folder holds another scene's completed or stopped run (bad input: exit 2; ``overwrite`` replaces it)."""


@dataclass
class ResumePoint:
    """What a resumed run starts from: the earlier record, the checkpoint and the overrides."""

    record: dict[str, Any]
    checkpoint: ckpt.Checkpoint
    overrides: list[str]


class Runner:
    """One run of a scene into a folder: the model, the stepper, the step observers and the record.

    ``Runner(scene, folder, comm).run()`` runs from tau = 0; :func:`resume` builds one that
    goes on from a folder's checkpoint.
    """

    def __init__(self, scene: Scene, folder: str | Path | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
                 resume_from: ResumePoint | None = None, strict: bool = False, warnings: list[str] | None = None):
        self.scene, self.comm = scene, comm
        self.folder = Path(folder or scene.output.dir)
        self.t_start = time.perf_counter()
        reset_peak_memory()
        if warnings is None:  # the scene's warnings, unless the caller has checked it (run: before the lock)
            warnings = check_scene(scene, comm, strict)  # before anything is built or written
        self.sim = Simulation(scene, comm)
        self.observables = StepObservables(self.sim)
        self.elapsed_before = 0.0  # wall time of the run's earlier sessions (a resumed run)
        self.tau0, self._start = 0.0, {}
        self._opening: tuple = ()  # a resumed run's first log line
        try:
            self.writer = self._writer() if resume_from is None else self._resumed_writer(resume_from)
        except BaseException:
            self.sim.destroy()
            raise
        self.record = self.writer.record
        if warnings:
            self.record["warnings"] = warnings
        self.stepper = self.sim.stepper(self.on_step, self.on_attempt)
        self.stepper.interrupted = lambda: interrupts.pending(comm)
        if scene.load.check_node_det_F:
            # the fold located to load.closure_tolerance, not to the load step, and with it whether
            # the flanks close before a cell folds (docs/model.md, section 10)
            self.stepper.accept = self.refuse_a_fold
            self.stepper.locate_to = scene.load.closure_tolerance
            self.stepper.refused_as = checks.NODE_FOLD
        if resume_from is not None:
            self.stepper.earlier_failures = resume_from.checkpoint.failed_attempts
        self.observers: list[StepObserver] = [
            self.observables, ClosureLocator(self.sim, self.observables, self.record, self.tau0),
            _Stability(self.record), checks.StepChecks(scene), _StopAtClosure(scene), self.writer,
            ckpt.Checkpointer(self.folder, self.sim, self.stepper, self.writer, self.observables, self.elapsed),
            _Progress(self),
        ]

    @property
    def rows(self) -> list[dict[str, float]]:
        """The run's rows so far (the writer's: observables.csv holds them)."""
        return self.writer.rows

    # ------------------------------------------------------------------ set-up
    def _new_writer(self, **kwargs) -> RunWriter:
        scene, sim = self.scene, self.sim
        fields = sim.output_fields() if scene.output.xdmf else []
        return RunWriter(self.folder, self.comm, sim.mesh, fields, scene.output.xdmf, every=scene.output.every,
                         update_fields=sim.update_output_fields, **kwargs)

    def _writer(self) -> RunWriter:
        scene, sim, comm = self.scene, self.sim, self.comm
        if comm.rank == 0:  # nothing of an earlier run stays beside this one's files
            clear_earlier_run(self.folder, also=(ckpt.NAME,))
        writer = self._new_writer()
        if scene.output.xdmf:
            writer.write_structure(sim.body.structure)
        writer.record.update(status=RUNNING, reason="", scene=scene.to_dict(), versions=versions(),
                             body={"symmetry": scene.geometry.symmetry, "reason": scene.body_reason},
                             mpi_size=comm.size, dofs=sim.dofs,
                             cells=sim.mesh.topology.index_map(sim.mesh.topology.dim).size_global,
                             setup_time=sim.setup_time, snes_atol=sim.absolute_tolerance,
                             stiffness_scale=sim.stiffness_scale, steps=[], failed_attempts=[])
        logger.info("%s: %dD %s body, Q%d, %d dofs on %d rank(s); yolk %s; tau 0 -> %g in %d steps -> %s",
                    scene.name, scene.geometry.dimension, scene.geometry.symmetry, scene.mesh.degree, sim.dofs, comm.size,
                    "off" if not sim.yolk else scene.yolk.method, scene.load.tau_end, scene.load.steps, self.folder)
        logger.info("  body: %s", scene.body_reason)  # why this body, and a full 3D body's own preset keys
        return writer

    def _resumed_writer(self, resume: ResumePoint) -> RunWriter:
        scene, sim, comm, point = self.scene, self.sim, self.comm, resume.checkpoint
        try:
            ckpt.restore(point, sim)
        except ckpt.CheckpointError as err:
            raise ResumeError(f"{self.folder}: {err}") from None
        self.observables.restore(point.run_state)
        self.elapsed_before, self.tau0 = point.elapsed, point.tau
        # the next step: the checkpoint's, unless load.steps or tau_end changed the nominal step
        regular = point.dtau >= point.nominal * (1 - 1e-12)
        self._start = {"tau0": point.tau, "dtau": None if regular else point.dtau, "cuts": point.cuts}
        earlier = resume.record.get("resumed") or []
        xdmf, append = SOLUTION, False
        if scene.output.xdmf:  # the series of the last session goes on, or a new one starts
            last = next((e["xdmf"] for e in reversed(earlier) if e.get("xdmf")), SOLUTION)
            xdmf, append = self._series(last, point.tau, f"solution_resumed_{len(earlier) + 1}.xdmf")
        writer = self._new_writer(xdmf_name=xdmf, append_xdmf=append, append_log=True)
        if scene.output.xdmf and not append:  # a new file, its own mesh and node structure
            writer.write_structure(sim.body.structure, structure_name(xdmf))
        writer.rewrite_rows(point.rows)
        record = copy.deepcopy(resume.record)
        load_before = record.get("scene", {}).get("load")
        record.update(status=RUNNING, reason="", scene=scene.to_dict(), steps=record.get("steps", [])[: point.step],
                      failed_attempts=record.get("failed_attempts", [])[: point.failed_attempts])
        for key in ("traceback", "wall_time", "converged_steps", "tau_reached", "signal", "limit", "ended_before_tau_end"):
            record.pop(key, None)
        if record.get("unstable_from", {}).get("tau", 0.0) > point.tau:  # a step the resumed run makes again
            record.pop("unstable_from")
        record["branch_switches"] = [b for b in record.get("branch_switches", []) if b["tau"] <= point.tau]
        if not record["branch_switches"]:
            record.pop("branch_switches")
        entry = {"when": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
                 "from_step": point.step, "from_tau": point.tau, "set": list(resume.overrides),
                 "earlier_status": resume.record.get("status"), "earlier_reason": resume.record.get("reason", ""),
                 "mpi_size": comm.size, "xdmf": xdmf if scene.output.xdmf else None}
        if resume.overrides:
            entry["load_before"] = load_before
        now = versions()
        if now != record.get("versions"):
            entry["versions"] = now
        record["resumed"] = [*earlier, entry]
        writer.record.update(record)
        self._opening = ("%s: resuming at step %d (tau %.6g) of %s on %d rank(s)%s; tau -> %g in %d steps",
                         scene.name, point.step, point.tau, self.folder, comm.size,
                         f" with {' '.join(resume.overrides)}" if resume.overrides else "", scene.load.tau_end,
                         scene.load.steps)
        return writer

    def _series(self, name: str, tau: float, fresh: str) -> tuple[str, bool]:
        """Where the resumed XDMF series goes (collective): the series ``name``, cut back to
        ``tau``, if it is readable and of this run's mesh; else ``fresh``."""
        path = self.folder / name
        why = truncate_series(path, tau) if self.comm.rank == 0 else None
        why = self.comm.bcast(why, root=0)
        if why is None and not same_mesh(self.sim.mesh, path):
            why = "its mesh is not this run's"
        if why is None:
            return name, True
        logger.warning("%s cannot go on (%s): the resumed steps are written to %s", name, why, fresh)
        return fresh, False

    # ------------------------------------------------------------------ per step
    def elapsed(self) -> float:
        """Wall time of the run so far, earlier sessions included (s)."""
        return self.elapsed_before + time.perf_counter() - self.t_start

    def on_step(self, tau: float, rec: StepRecord) -> None:
        """After a converged step: every step observer, in order."""
        step = ConvergedStep(len(self.rows) + 1, tau, rec, abs(tau - self.scene.load.tau_end) < 1e-12)
        for observer in self.observers:
            observer.on_step(step)
        if step.stop:
            self.record["ended_before_tau_end"] = step.stop
            self.writer.write_record()
            logger.info("  stopping: %s", step.stop)
            raise StopStepping(step.stop)

    def refuse_a_fold(self, tau: float, rec: StepRecord) -> str | None:
        """The stepper's ``accept`` with ``load.check_node_det_F``: a converged step whose det F is
        <= 0 at an element node is refused (cut and bisected) rather than ending the run at the
        step before it, so that the fold is located and a closure before it inside that step is
        still found."""
        sim = self.sim
        value = sim.node_min(sim.det_F)
        if value > 0:
            return None
        row = {"tau": tau, "step": len(self.rows) + 1, "omega_ac": float(sim.active.omega_ac.value),
               "omega_el": float(sim.active.omega_el.value)}
        # the forces at the refused step, as its row would have them (the reason names them)
        row.update({name: sim.forces.nominal(name, tau) for name in sim.forces.acting})
        check = checks.node_check(self.scene, value, row)
        self.record["failed_attempts"].append({"tau": tau, "reason": "refused", "reason_text": check.message(row)})
        # info, not a warning: bisecting towards the fold is how its place is found, not a trouble
        logger.info("  step to tau %.4f folds a cell (min_det_F_nodes = %.3g); bisecting towards the fold", tau, value)
        return check.message(row)

    def on_attempt(self, tau: float, rec: StepRecord) -> None:
        if not rec.converged:
            self.record["failed_attempts"].append({"tau": tau, "reason": rec.reason, "reason_text": reason_text(rec.reason),
                                                   "residuals": rec.residuals})
            logger.warning("  step to tau %.4f failed (%s; %d its); cutting the step",
                           tau, reason_text(rec.reason), rec.iterations)

    # ------------------------------------------------------------------ the run
    def run(self) -> RunResult:
        """Step to load.tau_end; see :func:`run` for what it returns."""
        record, writer, rows = self.record, self.writer, self.rows
        status, reason, signum = COMPLETED, "", 0
        with interrupts.catching(), writer.log_file():
            if self._opening:
                logger.info(*self._opening)  # a resumed run says so in its run.log too
            try:
                self.stepper.run(**self._start)
            except SteppingInterrupted as err:  # a signal: the run ends at its last converged step
                signum = int(err.cause)
                status, reason = INTERRUPTED, (f"interrupted by {interrupts.name(signum)} at tau = {err.tau:.6g}; "
                                                 f"run --resume {self.folder} goes on from there")
                record["signal"] = interrupts.name(signum)
                writer.write_unwritten()
                logger.info("run %s", reason)
            except (SolverDivergedError, ModelLimit, checks.InvariantError) as err:
                if isinstance(err, SolverDivergedError):  # after a creasing step: the crease, then how Newton met it
                    err = checks.crease_limit(self.scene, rows[-1] if rows else None, err) or err
                if isinstance(err, ModelLimit):  # by its type, never by its text
                    status, reason = STOPPED, f"{err} {_closure_said(rows)}{_stability_said(rows)}"
                    record["limit"] = err.what
                else:  # the command line says it as its error line
                    status, reason = FAILED, f"{err}{_stability_said(rows)}"
                writer.write_unwritten()
                logger.info("run %s: %s", "stopped at the model's limit" if status == STOPPED else FAILED, reason)
            except Exception as err:  # a bug: stop at once, say where, keep the traceback
                status, reason = FAILED, internal_error_reason(err)
                record["traceback"] = getattr(err, "traceback", None) or traceback.format_exc()
                logger.info("run stopped: %s", reason)
                logger.error("%s\n%s", reason, record["traceback"], extra={"file_only": True})
            except BaseException as err:  # a KeyboardInterrupt raised by hand: record it, then let it go on
                status, reason = INTERRUPTED, f"interrupted ({type(err).__name__})"
                raise
            finally:
                record.update(status=status, reason=reason, wall_time=self.elapsed(),
                              converged_steps=len(rows), tau_reached=rows[-1]["tau"] if rows else 0.0)
                if self.stepper.switches:  # load.branch: stable: where the path left a saddle, and how
                    record["branch_switches"] = [*record.get("branch_switches", []), *self.stepper.switches]
                writer.write_record()
                writer.close()
                self.sim.destroy()
        logger.info("%s in %.1f s: %s", status, record["wall_time"], self.folder)
        return RunResult(status, reason, self.folder, rows, record, signum)


def _closure_said(rows: list[dict[str, float]]) -> str:
    """Whether the flanks had closed before the run stopped at the model's limit, in one sentence."""
    closed = rows[-1].get("closure_tau", math.nan) if rows else math.nan
    if math.isfinite(closed):
        return f"The run stopped after the flanks closed (closure_tau {closed:.4g})."
    return "The run stopped before the flanks closed."


def _stability_said(rows: list[dict[str, float]]) -> str:
    """'' or, where the last converged state was a saddle, a sentence saying so (after a space): the
    state the run stopped from is not one the body would keep (past a bifurcation, or faceted
    flanks resting vertex on vertex), so its limit may not be the stable body's."""
    count = rows[-1].get(NEGATIVE_DIRECTIONS, math.nan) if rows else math.nan
    if not count > 0:
        return ""
    return (f" The last converged state (tau {rows[-1]['tau']:.4g}) was unstable: {count:.0f} direction(s) of "
            f"negative energy curvature ({NEGATIVE_DIRECTIONS}).")


class _Stability:
    """The step observer that says where the equilibrium first loses its stability: a warning and
    run.json's ``unstable_from`` (tau, negative_directions) at the first step with a direction of
    negative energy curvature. Newton converges to saddles as well as minima: past a bifurcation
    (a full body's symmetric furrow at alpha 1) or where faceted flanks rest vertex on vertex, the
    path it follows is one the body would leave (docs/model.md section 9)."""

    def __init__(self, record: dict[str, Any]):
        self.record = record

    def on_step(self, step: ConvergedStep) -> None:
        count = step.row.get(NEGATIVE_DIRECTIONS, math.nan)
        if count > 0 and "unstable_from" not in self.record:
            self.record["unstable_from"] = {"tau": step.tau, NEGATIVE_DIRECTIONS: int(count)}
            logger.warning("  the equilibrium at tau %.4f is unstable: %d direction(s) of negative energy curvature "
                           "(a saddle, which Newton converges to as to a minimum: docs/model.md section 9)",
                           step.tau, count)


class _StopAtClosure:
    """The step observer of ``load.stop_at_closure``: the run ends at the step where the flanks meet
    (before the output, so that the step is written as the run's last)."""

    def __init__(self, scene: Scene):
        self.on = scene.load.stop_at_closure

    def on_step(self, step: ConvergedStep) -> None:
        if self.on and step.row.get("furrow_closed") == 1.0 and not step.last:
            step.last = True
            step.stop = f"the flanks closed (closure_tau {step.row.get('closure_tau', step.tau):.4g}); load.stop_at_closure"


class _Progress:
    """The step observer of the console's progress line (last: after the step is saved)."""

    def __init__(self, runner: Runner):
        self.runner = runner

    def on_step(self, step: ConvergedStep) -> None:
        r, rec, row = self.runner, step.record, step.row
        session = time.perf_counter() - r.t_start
        tau_end = r.scene.load.tau_end
        left = session / (step.tau - r.tau0) * (tau_end - step.tau) if step.tau > r.tau0 else math.nan
        logger.info("  step %3d  tau %7.4f  newton %2d  |R| %9.2e  dV/V %9.2e  h %6.2f  %6.2f s  (about %.0f s left)",
                    step.index, step.tau, rec.iterations, rec.residuals[-1] if rec.residuals else 0.0,
                    row["yolk_volume_error"], row["h"], rec.wall, left)


KNOWN_TO_FAIL = [
    (lambda scene: scene.vitelline.enabled and scene.vitelline.surface == "faceted",
     "vitelline.surface: faceted fails at the first step in 2D and 3D (held nodes chatter on the kinks of the "
     "polyline: bench/README.md, section 2 (a); the README's Limitations); use vitelline.surface: bspline"),
    (lambda scene: bool(scene.self_contact_surfaces) and scene.solver.petsc_options.get("snes_type") != "newtonls",
     "solver.petsc_options.snes_type: only newtonls calls the line search's pre-check, where the self-contact's step "
     "limit keeps every Newton iterate from taking a surface through itself (docs/model.md section 9): with another "
     "type a crossing is caught only at convergence, and the step cut"),
]
"""Combinations a scene may ask for that are known to fail, or to lose a guarantee: (the test, the warning
naming where it is measured or why)."""


def petsc_option_warnings(scene: Scene, comm: MPI.Comm) -> list[str]:
    """One line per PETSc option the scene gives that PETSc does not read (misspelt, or of a solver
    not in use), with the closest name PETSc did read; the defaults' own are not named (e.g.
    MUMPS's with another linear solver). Raises :class:`SolverOptionsError` for a value PETSc
    refuses."""
    import difflib

    options = scene.solver.petsc_options
    defaults = default_petsc_options()
    unread = [k for k in unread_options(options, comm) if k not in defaults]
    known = [k for k in options if k not in unread] + list(defaults)
    lines = []
    for key in unread:  # a name of the same family (snes_, ksp_, ...): another family's is no help
        family = [k for k in known if k.split("_", 1)[0] == key.split("_", 1)[0]]
        close = difflib.get_close_matches(key, family, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]}?" if close else ""
        lines.append(f"solver.petsc_options.{key}: PETSc does not read this option, it has no effect{hint}")
    return lines


def check_scene(scene: Scene, comm: MPI.Comm, strict: bool = False) -> list[str]:
    """Before a run: a warning for each PETSc option PETSc does not read (``strict``: a
    :class:`SolverOptionsError` with them all), for each combination known to fail and for the
    keys the scene sets that nothing reads; the warnings given (run.json keeps them)."""
    unread = petsc_option_warnings(scene, comm)
    if unread and strict:
        raise SolverOptionsError("\n".join(f"{line} (--strict)" for line in unread))
    warnings = unread + [warning for applies, warning in KNOWN_TO_FAIL if applies(scene)]
    for reason, unused in scene.unused_by_reason().items():
        warnings.append(f"{', '.join(unused)}: set, but unused: the scene has {reason}")
    for line in warnings:
        logger.warning("%s", line)
    return warnings


def run(scene: Scene, output_dir: str | Path | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
        overwrite: bool = False, strict: bool = False) -> RunResult:
    """Run a scene to load.tau_end; results go to ``output_dir`` (default ``output.dir``).

    Returns a :class:`RunResult` with status ``completed``, ``stopped`` (a located limit of the
    model: the reason says which, where, and whether the flanks had closed; run.json's ``limit``
    names it), ``failed`` (and the reason) or ``interrupted`` (SIGTERM, SIGINT, SIGHUP:
    ``interrupts``); a stopped, failed or interrupted run keeps everything up to its last
    converged step, its fields included. A bug (an exception that
    is not a solver failure or the model's limit) also fails the run at once, with a
    one-line reason naming where it happened and the traceback in ``run.json`` and
    ``run.log``. Progress goes to the ``vfurrow_fenicsx`` logger (and to ``run.log``). After
    every converged step the folder's ``checkpoint.h5`` holds what :func:`resume` needs
    to go on from there. Raises one of :data:`INPUT_ERRORS` for input that cannot be run.

    The run holds the folder's lock (``lock``) from start to end: a folder another process
    writes into raises ``lock.FolderBusyError``; one that holds a completed run of another
    scene (any key of the resolved scene that changes results, ``name`` included:
    :func:`scene_differences`) raises :class:`FolderTakenError` unless ``overwrite``; the same
    scene again reruns. What an
    earlier run left there is removed before the first step. PETSc options that PETSc does not
    read are a warning before the first step (``strict``: an input error, before anything is
    written).
    """
    folder = Path(output_dir or scene.output.dir)
    warnings = check_scene(scene, comm, strict)  # refused (strict) before the folder is made or locked
    with interrupts.catching(), lock.holding(folder, "run", comm):
        if not overwrite:
            _refuse_another_scene(folder, scene, comm)
        return Runner(scene, folder, comm, warnings=warnings).run()


#: scene keys that say where and how much of the same results are written, not what is computed:
#: a rerun that changes only these (e.g. another ``--output`` folder named in the scene, or no
#: XDMF series, another mesh cache folder: study.file.scene_hash ignores it too) is the same run
#: again, as a rerun of the same scene is
RESULT_NEUTRAL_KEYS = ("output.dir", "output.xdmf", "output.every", "mesh.cache_dir")


def scene_differences(earlier: dict[str, Any], scene: dict[str, Any], limit: int | None = None) -> list[str]:
    """The dotted keys whose values differ between two resolved scenes (run.json's ``scene``, a
    :meth:`Scene.to_dict`), as ``key: old -> new`` in the schema's order (``name`` included: the
    record's label), the :data:`RESULT_NEUTRAL_KEYS` left out; a key one of them lacks (a record
    written before the key existed) is ``(not recorded)``."""
    from ..config import flatten

    old, new = flatten(earlier), flatten(scene)
    missing = "(not recorded)"
    out = []
    for key in dict.fromkeys([*new, *old]):
        if key in RESULT_NEUTRAL_KEYS or old.get(key, missing) == new.get(key, missing):
            continue
        out.append(f"{key}: {old.get(key, missing)!r} -> {new.get(key, missing)!r}")
    return out[:limit] if limit else out


def _refuse_another_scene(folder: Path, scene: Scene, comm) -> None:
    """A completed or stopped run of another resolved scene (any key that changes results, its
    name included) is not replaced without ``overwrite``; the same scene again reruns as it is."""
    why = None
    if comm.rank == 0:
        try:
            earlier = read_record(folder)
        except RecordError:
            earlier = {}
        if earlier.get("status") in (COMPLETED, STOPPED):
            differ = scene_differences(earlier.get("scene") or {}, scene.to_dict())
            if differ:
                more = f" and {len(differ) - 3} more" if len(differ) > 3 else ""
                why = (f"{folder} holds a {earlier['status']} run of another scene ({'; '.join(differ[:3])}{more}); "
                       "pass --overwrite to replace it, or another --output folder")
    why = comm.bcast(why, root=0)
    if why:
        raise FolderTakenError(why)


# --------------------------------------------------------------------------- resuming
def _read_record(folder: Path, comm) -> dict[str, Any]:
    """The run's record, read on rank 0 and given to every rank; :class:`ResumeError` on every rank if it cannot."""
    return read_on_rank0(comm, lambda: read_record(folder), RecordError, ResumeError)


def resumed_scene(record: dict[str, Any], overrides: list[str] | tuple[str, ...] = ()) -> Scene:
    """The scene of a run's record with ``load.*`` overrides; :class:`ResumeError` for any other key."""
    data = copy.deepcopy(record["scene"])
    for assignment in overrides:
        key = assignment.split("=", 1)[0].strip()
        if not key.startswith("load."):
            raise ResumeError(f"{key}: only load.* keys may change on resume")
        apply_override(data, assignment)
    return parse_scene(data)


def resume(folder: str | Path, overrides: list[str] | tuple[str, ...] = (), comm: MPI.Comm = MPI.COMM_WORLD,
           strict: bool = False) -> RunResult:
    """Go on with the run in ``folder`` from its last converged step (``checkpoint.h5``), to
    load.tau_end, with the scene of its run.json and ``load.*`` overrides (more steps, a smaller
    min_step, a later tau_end); on any number of ranks. A completed run at its tau_end, and a
    stopped one without overrides, have nothing to resume: their result is returned as it is.
    Returns the whole run's
    :class:`~vfurrow_fenicsx.simulation.RunResult` (the earlier rows included); raises
    :class:`ResumeError` (a :class:`~vfurrow_fenicsx.config.ConfigError`) for a folder that
    cannot be resumed or an override that is not a load key."""
    folder = Path(folder)
    lock.refuse_if_held(folder, comm)  # a run still writing it may not have its record yet
    _read_record(folder, comm)  # not a run's folder: refused before it is locked (or made)
    with interrupts.catching(), lock.holding(folder, "run", comm):
        record = _read_record(folder, comm)
        scene = resumed_scene(record, overrides)
        try:
            point = ckpt.load(folder, comm)
        except ckpt.CheckpointError as err:
            raise ResumeError(str(err)) from None
        if point.step > len(record.get("steps", [])):
            raise ResumeError(f"{folder}: checkpoint.h5 is at step {point.step}, run.json records "
                              f"{len(record.get('steps', []))}")
        if scene.load.tau_end < point.tau * (1 - 1e-12):
            raise ResumeError(f"load.tau_end = {scene.load.tau_end:g}: the run has already reached tau = {point.tau:.6g}")
        if record.get("status") == COMPLETED and point.tau >= scene.load.tau_end * (1 - 1e-12):
            # a later tau_end (load.tau_end=...) goes on; the same one has nothing left to do
            logger.info("%s: the run completed at tau %.6g in %d steps: nothing to resume (a later load.tau_end "
                        "goes on from there)", folder, point.tau, point.step)
            return RunResult(COMPLETED, "", folder, list(point.rows), record)
        if record.get("status") == STOPPED and not overrides:
            # the same scene stops at the same limit again; a load.* override may not
            logger.info("%s: the run stopped at the model's limit (%s) at tau %.6g: nothing to resume (the same scene "
                        "stops there again; a load.* override, e.g. load.check_node_det_F=false, goes on from its "
                        "last converged step)", folder, record.get("limit", "?"), point.tau)
            return RunResult(STOPPED, str(record.get("reason") or ""), folder, list(point.rows), record)
        return Runner(scene, folder, comm, resume_from=ResumePoint(record, point, list(overrides)),
                      strict=strict).run()
