"""Studies: many cases of one scene from one YAML file, run, recorded and gathered.

Owns the study file (a base scene, a file or inline; overrides for every case; a sweep of
dotted keys as products, zips or explicit cases, or a list of such blocks; MPI ranks per
case), its expansion into cases validated by the schema with stable ids, the study folder

    DIR/study.yaml                 the study file as run (name explicit, base paths absolute)
    DIR/summary.csv                one row per case, rebuilt from the case folders
    DIR/cases/<case id>/           a run folder (run.json, observables.csv, ...) + scene.yaml

and running the cases: one after another in this process, or side by side as subprocesses
(``--jobs``, each ``[mpirun -n ranks] python -m vfurrow_fenicsx study STUDY --case K``),
skipping completed ones and going on with interrupted ones from their checkpoints
(``--resume``). A failed case is recorded and never stops a study.
The summary is rebuilt from the folders alone, so cases that ran elsewhere (a job array)
are gathered too.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import itertools
import json
import logging
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .config import ConfigError, Scene, apply_override, parse_scene, read_scene_data, read_yaml, resolve_base, set_key

logger = logging.getLogger(__name__)

STUDY_KEYS = ("name", "base", "scene", "set", "sweep", "ranks")
SWEEP_KINDS = ("product", "zip", "cases")
RESERVED = ("name", "output.dir")  # set by the study for every case
SUMMARY_HEAD = ("case", "folder")
RECORD_COLUMNS = ("dofs", "mpi_size", "peak_memory_mb", "peak_memory_total_mb")  # copied from run.json as they are
SUMMARY_RUN = ("status", "reason", "wall_time", "newton_iterations", "closure_tau", "tau_reached", *RECORD_COLUMNS)


# --------------------------------------------------------------------------- the study file
@dataclass(frozen=True)
class Case:
    """One case of a study: its index, id, own overrides (swept key -> value) and validated scene."""

    index: int
    id: str
    overrides: dict[str, Any]
    scene: Scene

    @property
    def assignments(self) -> list[str]:
        """The overrides in ``--set`` syntax."""
        return [f"{k}={format_value(v)}" for k, v in self.overrides.items()]


@dataclass(frozen=True)
class Study:
    """A study file read, expanded and validated."""

    name: str
    path: Path
    source: dict[str, Any]  # the study as run: name explicit, base paths absolute (DIR/study.yaml)
    cases: list[Case]
    keys: list[str]  # the swept keys of all cases, in order of first appearance
    ranks: int

    def case(self, key: str | int) -> Case:
        """A case by index (``3``, ``003``) or id; :class:`ConfigError` when there is none."""
        text = str(key).strip()
        for case in self.cases:
            if text == case.id:
                return case
        if text.isdigit() and int(text) < len(self.cases):
            return self.cases[int(text)]
        raise ConfigError(f"--case {text}: no such case in {self.path} (indices 0 to {len(self.cases) - 1}, "
                          "or an id from --list)")


def format_value(value: Any) -> str:
    """A swept value as written in ids, the summary and ``--list``: YAML spelling, floats to 12 digits."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return ("inf" if value > 0 else "-inf") if math.isinf(value) else "nan" if math.isnan(value) else f"{value:.12g}"
    if isinstance(value, (int, str)):
        return str(value)
    return yaml.safe_dump(value, default_flow_style=True, width=math.inf).strip()


def case_id(index: int, overrides: dict[str, Any], width: int = 3) -> str:
    """``<zero-padded index>_<key=value>_...``, filesystem-safe (``base`` for no overrides)."""
    slug = "_".join(f"{k}={format_value(v)}" for k, v in overrides.items())
    slug = re.sub(r"[^A-Za-z0-9._=+-]+", "-", slug).strip("-")[:100] or "base"
    return f"{index:0{width}d}_{slug}"


def _values(where: str, key: Any, values: Any) -> list[Any]:
    if not isinstance(key, str):
        raise ConfigError(f"{where}: {key!r}: keys are dotted scene keys, e.g. active.alpha")
    if not isinstance(values, list) or not values:
        raise ConfigError(f"{where}.{key}: a non-empty list of values, got {values!r}")
    return values


def _product(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, dict) or not body:
        raise ConfigError(f"{where}: a mapping of dotted keys to lists of values")
    lists = [_values(where, k, v) for k, v in body.items()]
    return [dict(zip(body, combo)) for combo in itertools.product(*lists)]


def _zip(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, dict) or not body:
        raise ConfigError(f"{where}: a mapping of dotted keys to lists of equal length")
    lists = [_values(where, k, v) for k, v in body.items()]
    if len({len(v) for v in lists}) > 1:
        lengths = ", ".join(f"{k} {len(v)}" for k, v in zip(body, lists))
        raise ConfigError(f"{where}: the lists must have equal lengths, got {lengths}")
    return [dict(zip(body, combo)) for combo in zip(*lists)]


def _cases(where: str, body: Any) -> list[dict[str, Any]]:
    if not isinstance(body, list) or not body:
        raise ConfigError(f"{where}: a non-empty list of mappings (dotted key: value), e.g. [{{active.alpha: 0}}]")
    out = []
    for i, case in enumerate(body):
        case = {} if case is None else case
        if not isinstance(case, dict) or not all(isinstance(k, str) for k in case):
            raise ConfigError(f"{where}[{i}]: a mapping of dotted keys to values, got {case!r}")
        out.append(dict(case))
    return out


_EXPAND = {"product": _product, "zip": _zip, "cases": _cases}


def expand_sweep(sweep: Any) -> list[dict[str, Any]]:
    """The cases of a ``sweep:`` (each a mapping of dotted keys to values), in order.

    A mapping is one block: ``{product: {...}}``, ``{zip: {...}}``, ``{cases: [...]}``, or plain
    ``{key: [values], ...}`` (a product). A list of blocks concatenates their cases. No sweep is
    one case, the base scene itself.
    """
    if sweep is None:
        return [{}]
    blocks = sweep if isinstance(sweep, list) else [sweep]
    if not blocks:
        raise ConfigError("sweep: an empty list of blocks")
    cases: list[dict[str, Any]] = []
    for i, block in enumerate(blocks):
        where = f"sweep[{i}]" if isinstance(sweep, list) else "sweep"
        if not isinstance(block, dict):
            raise ConfigError(f"{where}: a mapping (product, zip, cases, or dotted keys to lists), got {block!r}")
        kinds = [k for k in block if k in SWEEP_KINDS]
        if not kinds:
            cases += _product(where, block)
        elif len(block) > 1:
            raise ConfigError(f"{where}: one of product, zip or cases per block, got {', '.join(map(str, block))} "
                              "(combine blocks as a list: sweep: [{product: ...}, {cases: ...}])")
        else:
            cases += _EXPAND[kinds[0]](f"{where}.{kinds[0]}", block[kinds[0]])
    return cases


def _absolute_base(data: dict[str, Any], folder: Path) -> dict[str, Any]:
    out = dict(data)
    if isinstance(out.get("base"), str):
        out["base"] = str((folder / out["base"]).resolve())
    return out


def load_study(path: str | Path) -> Study:
    """Read a study file, expand its sweep and validate every case; :class:`ConfigError` names
    the offending key (and the case)."""
    p = Path(path)
    data = read_yaml(p, "a study")
    unknown = [k for k in data if k not in STUDY_KEYS]
    if unknown:
        raise ConfigError(f"{p}: {unknown[0]}: unknown key (a study has {', '.join(STUDY_KEYS)})")
    name = data.get("name", p.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9._+-]+", name):
        raise ConfigError(f"{p}: name: letters, digits and . _ + - only, got {name!r}")
    if ("base" in data) == ("scene" in data):
        raise ConfigError(f"{p}: a study names its scene: either base: FILE (relative to the study) or scene: {{...}}")
    if "base" in data:
        if not isinstance(data["base"], str):
            raise ConfigError(f"{p}: base: the file name of a scene, got {data['base']!r}")
        base = p.parent / data["base"]
        if not base.is_file():
            raise ConfigError(f"{p}: base: {data['base']}: config file not found: {base}")
        scene_data = read_scene_data(base)
    else:
        if not isinstance(data["scene"], dict):
            raise ConfigError(f"{p}: scene: a mapping of scene sections (it may say base: FILE)")
        scene_data = resolve_base(data["scene"], p.parent, f"{p}: scene")
    common = data.get("set", [])
    common = [common] if isinstance(common, str) else common
    if not isinstance(common, list) or not all(isinstance(a, str) for a in common):
        raise ConfigError(f"{p}: set: a list of KEY=VALUE strings, e.g. [load.steps=19]")
    ranks = data.get("ranks", 1)
    if isinstance(ranks, bool) or not isinstance(ranks, int) or ranks < 1:
        raise ConfigError(f"{p}: ranks: a whole number of MPI ranks per case, at least 1, got {ranks!r}")
    try:
        sweeps = expand_sweep(data.get("sweep"))
    except ConfigError as err:
        raise ConfigError(f"{p}: {err}") from None

    for a in common:
        try:
            apply_override({}, a)
        except ConfigError as err:
            raise ConfigError(f"{p}: set: {err}") from None
        if a.split("=", 1)[0].strip() in RESERVED:
            raise ConfigError(f"{p}: set: {a.split('=', 1)[0].strip()}: set by the study for every case")
    width = max(3, len(str(len(sweeps) - 1)))
    cases, keys = [], []
    for index, overrides in enumerate(sweeps):
        cid = case_id(index, overrides, width)
        case_data = copy.deepcopy(scene_data)
        for a in common:
            apply_override(case_data, a)
        try:
            for key, value in overrides.items():
                if key.strip() in RESERVED:
                    raise ConfigError(f"{key}: set by the study for every case")
                set_key(case_data, key, value)
            case_data["name"] = f"{name}/{cid}"
            scene = parse_scene(case_data)
        except ConfigError as err:
            raise ConfigError(f"case {cid}: {err}") from None
        cases.append(Case(index, cid, dict(overrides), scene))
        keys += [k for k in overrides if k not in keys]

    source = _absolute_base(data, p.parent)
    if isinstance(source.get("scene"), dict):
        source["scene"] = _absolute_base(source["scene"], p.parent)
    source = {"name": name, **{k: v for k, v in source.items() if k != "name"}}
    return Study(name, p, source, cases, keys, ranks)


# --------------------------------------------------------------------------- the folder
def case_folder(out: Path, case: Case) -> Path:
    return Path(out) / "cases" / case.id


def case_scene(case: Case, out: Path) -> Scene:
    """The case's scene with ``output.dir`` its folder."""
    scene = case.scene.model_copy(deep=True)
    scene.output.dir = str(case_folder(out, case))
    return scene


def _write_text(path: Path, text: str) -> None:
    """Atomically (a reader sees the old file or the new one), safe with other writers."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _read_json(path: Path) -> dict[str, Any] | None:
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def _read_rows(path: Path) -> list[dict[str, str]]:
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def prepare(study: Study, out: Path) -> None:
    """``DIR/study.yaml`` and ``DIR/cases/`` (rank 0 only). Rewritten only when it changes."""
    (Path(out) / "cases").mkdir(parents=True, exist_ok=True)
    text = (f"# the study as run: a copy of {study.path.resolve()} (name explicit, base paths absolute)\n"
            + yaml.safe_dump(study.source, sort_keys=False, default_flow_style=None))
    target = Path(out) / "study.yaml"
    if not target.is_file() or target.read_text() != text:
        _write_text(target, text)


@contextlib.contextmanager
def _locked(folder: Path):
    """An exclusive lock on the study folder while the summary is rebuilt (processes of a job array).
    Where the file system has no such locks (some NFS mounts) it goes on without: the last
    rebuild (``--resume``) puts a summary right."""
    import fcntl

    fd = os.open(folder, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError as err:
            logger.debug("no lock on %s (%s); rebuilding the summary without", folder, err)
        yield
    finally:
        os.close(fd)


def _number(value: Any) -> str:
    return "" if value is None else f"{value:.6g}" if isinstance(value, float) else str(value)


def summary_rows(study: Study, out: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The summary's columns and one row per case, in case order, from the case folders alone."""
    columns = [*SUMMARY_HEAD, *study.keys, *SUMMARY_RUN]
    own = set(columns)
    rows = []
    for case in study.cases:
        folder = case_folder(out, case)
        record = _read_json(folder / "run.json")
        observed = _read_rows(folder / "observables.csv")
        row = {"case": case.id, "folder": str(folder.relative_to(out))}
        row.update({k: format_value(case.overrides[k]) for k in study.keys if k in case.overrides})
        if record is None:
            row["status"] = "missing"
        else:
            row.update(status=str(record.get("status", "unknown")),
                       reason=" ".join(str(record.get("reason") or "").split()),
                       wall_time=_number(record.get("wall_time")),
                       newton_iterations=str(sum(int(s.get("iterations", 0)) for s in record.get("steps", []))))
            row.update({k: _number(record.get(k)) for k in RECORD_COLUMNS})
        closed = [r["tau"] for r in observed if _is_one(r.get("furrow_closed"))]
        row["closure_tau"] = closed[0] if closed else ""
        if record is not None and record.get("tau_reached") is not None:
            row["tau_reached"] = _number(record["tau_reached"])
        elif observed:
            row["tau_reached"] = observed[-1].get("tau", "")
        if observed:  # the final row's observables; newton_iterations is the summary's own (the sum)
            final = {k: v for k, v in observed[-1].items() if k != "step" and k not in own}
            for k in final:
                if k not in columns:
                    columns.append(k)
            row.update(final)
        rows.append(row)
    return columns, rows


def _is_one(value: str | None) -> bool:
    try:
        return float(value) == 1.0
    except (TypeError, ValueError):
        return False


def write_summary(study: Study, out: Path) -> list[str]:
    """Rebuild ``DIR/summary.csv`` from the case folders (rank 0 only); the cases' statuses."""
    out = Path(out)
    with _locked(out):
        columns, rows = summary_rows(study, out)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        _write_text(out / "summary.csv", buffer.getvalue())
    return [r["status"] for r in rows]


def _scene_of_record(record: dict[str, Any]) -> dict[str, Any]:
    scene = copy.deepcopy(record.get("scene") or {})
    scene.get("output", {}).pop("dir", None)
    return json.loads(json.dumps(scene, default=str))


def is_done(case: Case, out: Path) -> bool:
    """Whether the case folder holds a completed run of this case's scene (``--resume``)."""
    record = _read_json(case_folder(out, case) / "run.json")
    if record is None or record.get("status") != "completed":
        return False
    expected = {"scene": case_scene(case, out).to_dict()}
    if _scene_of_record(record) != _scene_of_record(json.loads(json.dumps(expected, default=str))):
        logger.warning("case %s: completed with another scene (the study changed); running it again", case.id)
        return False
    return True


INTERRUPTED = ("interrupted", "the case's process exited")  # reasons of a run stopped from outside


def is_resumable(case: Case, out: Path) -> bool:
    """Whether the case folder holds an interrupted run of this case's scene with a checkpoint
    (``--resume`` goes on with it): status ``running`` (killed), or failed because it was
    interrupted (Ctrl-C, or its process died); a run that failed for the model or the solver
    runs again from the start."""
    folder = case_folder(out, case)
    record = _read_json(folder / "run.json")
    if record is None or not (folder / "checkpoint.h5").is_file():
        return False
    status, reason = record.get("status"), str(record.get("reason") or "")
    if not (status == "running" or (status == "failed" and reason.startswith(INTERRUPTED))):
        return False
    expected = {"scene": case_scene(case, out).to_dict()}
    return _scene_of_record(record) == _scene_of_record(json.loads(json.dumps(expected, default=str)))


# --------------------------------------------------------------------------- running
def run_case(case: Case, out: Path, comm=None, resume: bool = False) -> tuple[str, str]:
    """Run one case into its folder (emptied first) on ``comm``; (status, reason). With
    ``resume`` an interrupted run of the case (:func:`is_resumable`) goes on from its
    checkpoint instead (``run --resume``). Never raises for a failed case: a set-up that fails
    (PETSc options, mesh, a bug) is recorded as failed."""
    from mpi4py import MPI

    from .simulation import run

    comm = comm or MPI.COMM_WORLD
    folder = case_folder(out, case)
    scene = case_scene(case, out)
    if resume and comm.bcast(is_resumable(case, out) if comm.rank == 0 else None, root=0):
        from .runner import ResumeError
        from .runner import resume as resume_run

        try:
            result = resume_run(folder, (), comm)
            return result.status, result.reason
        except ResumeError as err:  # e.g. a checkpoint of another mesh: from the start, then
            logger.warning("case %s cannot be resumed (%s); running it from the start", case.id, err)
        except Exception as err:  # the case fails, the study goes on
            return _record_setup_failure(folder, scene, comm, err, 0.0)
    if comm.rank == 0:
        shutil.rmtree(folder, ignore_errors=True)  # no stale files of an earlier attempt
        folder.mkdir(parents=True)
        _write_text(folder / "scene.yaml", yaml.safe_dump(scene.to_dict(), sort_keys=False))
    comm.barrier()
    t0 = time.perf_counter()
    try:
        result = run(scene, folder, comm)
        return result.status, result.reason
    except Exception as err:  # the case fails, the study goes on
        return _record_setup_failure(folder, scene, comm, err, time.perf_counter() - t0)


def _record_setup_failure(folder: Path, scene: Scene, comm, err: Exception, wall: float) -> tuple[str, str]:
    """A case whose run could not be set up: its run.json and run.log say why; (status, reason)."""
    from .geometry import MeshGenerationError
    from .output import RunWriter, versions
    from .solver import SolverOptionsError, internal_error_reason

    known = isinstance(err, (SolverOptionsError, MeshGenerationError, ConfigError))
    reason = str(err) if known else internal_error_reason(err)
    writer = RunWriter(folder, comm, write_xdmf=False)
    writer.record.update(status="failed", reason=reason, scene=scene.to_dict(), versions=versions(),
                         mpi_size=comm.size, wall_time=wall, converged_steps=0,
                         tau_reached=0.0, steps=[], failed_attempts=[])
    if not known:
        writer.record["traceback"] = traceback.format_exc()
    writer.write_record()
    with writer.log_file():
        logger.error("set-up failed: %s\n%s", reason, writer.record.get("traceback", ""), extra={"file_only": True})
    writer.close()
    return "failed", reason


def _progress(k: int, n: int, case: Case, status: str, seconds: float, started: float) -> None:
    elapsed = time.perf_counter() - started
    logger.info("[%d/%d] %s %s in %.1f s; about %.0f s left", k, n, case.id, status, seconds, elapsed / k * (n - k))


def _run_here(study: Study, todo: list[Case], out: Path, comm, resume: bool = False) -> None:
    started = time.perf_counter()
    for k, case in enumerate(todo, 1):
        t0 = time.perf_counter()
        status, reason = run_case(case, out, comm, resume)
        if comm.rank == 0:
            write_summary(study, out)
        comm.barrier()
        _progress(k, len(todo), case, status, time.perf_counter() - t0, started)
        if status != "completed":
            logger.warning("case %s failed: %s", case.id, reason)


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
    path = case_folder(out, case) / "run.json"
    record = _read_json(path) or {"scene": case_scene(case, out).to_dict(), "steps": [], "failed_attempts": []}
    if record.get("status") in ("completed", "failed"):
        return record["status"]
    last = next((line for line in reversed(output.strip().splitlines()) if line.strip()), "no output")
    record.update(status="failed", reason=f"the case's process exited with status {returncode}: {last.strip()}")
    path.parent.mkdir(parents=True, exist_ok=True)
    _write_text(path, json.dumps(record, indent=2))
    return "failed"


def _run_processes(study: Study, todo: list[Case], out: Path, jobs: int, resume: bool = False) -> None:
    started = time.perf_counter()
    pending: deque[Case] = deque(todo)
    running: dict[subprocess.Popen, tuple[Case, float, Any]] = {}
    finished = 0
    try:
        while pending or running:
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
                if proc.returncode not in (0, 1):
                    _record_crash(case, out, proc.returncode, output)
                record = _read_json(case_folder(out, case) / "run.json") or {}
                status = str(record.get("status", "missing"))
                write_summary(study, out)
                finished += 1
                _progress(finished, len(todo), case, status, time.perf_counter() - t0, started)
                if status != "completed":
                    logger.warning("case %s failed: %s", case.id, record.get("reason", ""))
    finally:
        for proc, (_, _, log) in running.items():  # interrupted: stop the cases still running
            proc.terminate()
            proc.wait()
            log.close()


def run_study(study: Study, out: Path, jobs: int | None = None, resume: bool = False, case: str | None = None) -> int:
    """Run a study (or one case of it) into ``out``; the exit status: 0 when every case (the one
    case) completed, 1 when any failed. Raises :class:`ConfigError` for bad input."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    out = Path(out)
    one = study.case(case) if case is not None else None
    if one is None and jobs is not None and comm.size > 1:
        raise ConfigError("--jobs starts its own processes (each with the study's ranks); run it without mpirun")
    if one is None and jobs is not None and jobs < 1:
        raise ConfigError(f"--jobs {jobs}: at least 1")
    if comm.rank == 0:
        prepare(study, out)
    comm.barrier()
    if one is not None:
        done = comm.bcast(is_done(one, out) if resume and comm.rank == 0 else False, root=0)
        t0 = time.perf_counter()
        if done:
            status = "completed"
            logger.info("%s completed before: skipped", one.id)
        else:
            status, reason = run_case(one, out, comm, resume)
            logger.info("%s %s in %.1f s", one.id, status, time.perf_counter() - t0)
            if status != "completed":
                logger.warning("case %s failed: %s", one.id, reason)
        if comm.rank == 0:
            write_summary(study, out)
        comm.barrier()
        return 0 if status == "completed" else 1

    indices = [c.index for c in study.cases if not (resume and is_done(c, out))] if comm.rank == 0 else None
    todo = [study.cases[i] for i in comm.bcast(indices, root=0)]
    skipped = len(study.cases) - len(todo)
    going_on = comm.bcast(sum(is_resumable(c, out) for c in todo) if resume and comm.rank == 0 else 0, root=0)
    subprocesses = jobs is not None or (study.ranks > 1 and comm.size == 1)
    how = (f"{jobs or 1} at a time as processes of {study.ranks} rank(s)" if subprocesses
           else f"one after another in this process on {comm.size} rank(s)")
    logger.info("study %s: %d cases%s; running %d%s, %s -> %s", study.name, len(study.cases),
                f" ({skipped} completed before, skipped)" if skipped else "", len(todo),
                f" ({going_on} interrupted: resumed from their checkpoints)" if going_on else "", how, out)
    t0 = time.perf_counter()
    if comm.rank == 0:
        write_summary(study, out)
    statuses = None
    try:
        if subprocesses:
            _run_processes(study, todo, out, jobs or 1, resume)
        else:
            _run_here(study, todo, out, comm, resume)
    finally:  # interrupted too: the summary says what there is
        if comm.rank == 0:
            statuses = write_summary(study, out)
    statuses = comm.bcast(statuses, root=0)
    failed = sum(s != "completed" for s in statuses)
    logger.info("study %s: %d of %d cases completed, %d not, in %.1f s -> %s", study.name,
                len(statuses) - failed, len(statuses), failed, time.perf_counter() - t0, out / "summary.csv")
    return 0 if failed == 0 else 1
