"""The study folder: the study as run, the case folders and the summary rebuilt from them.

Owns the layout

    DIR/study.yaml                 the study file as run (name explicit, base paths absolute)
    DIR/summary.csv                one row per case, rebuilt from the case folders
    DIR/cases/<case id>/           a run folder (run.json, observables.csv, ...) + scene.yaml

the summary's columns, and which cases are done or can be resumed (``--resume``). The summary
is rebuilt from the folders alone (read by ``results``), so cases that ran elsewhere (a job
array) are gathered too. A folder written with the ids of earlier versions (the index first) is
adopted: its completed cases are renamed to their ids of today (:func:`adopt_legacy_cases`).
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import logging
import os
from pathlib import Path
from typing import Any

import yaml

from ..config import ConfigError, Scene
from ..results import closure_tau, read_record, read_rows, unstable_tau
from ..runs.statuses import COMPLETED, FAILED, INTERRUPTED, MISSING, RUNNING, STOPPED
from .file import LEGACY_ID, Case, Study, expand_sweep, format_value, load_study

logger = logging.getLogger(__name__)

SUMMARY = "summary.csv"
SCENE_COPY = "scene.yaml"
SUMMARY_HEAD = ("case", "folder")
RECORD_COLUMNS = ("dofs", "mpi_size", "peak_memory_mb", "peak_memory_total_mb")  # copied from run.json as they are
SUMMARY_RUN = ("status", "reason", "wall_time", "newton_iterations", "closure_tau", "unstable_tau", "tau_reached",
               *RECORD_COLUMNS)


def case_folder(out: Path, case: Case) -> Path:
    return Path(out) / "cases" / case.id


def case_scene(case: Case, out: Path) -> Scene:
    """The case's scene with ``output.dir`` its folder."""
    scene = case.scene.model_copy(deep=True)
    scene.output.dir = str(case_folder(out, case))
    return scene


def write_text(path: Path, text: str) -> None:
    """Atomically (a reader sees the old file or the new one), safe with other writers."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def prepare(study: Study, out: Path) -> None:
    """``DIR/study.yaml`` and ``DIR/cases/`` (rank 0 only), legacy case folders adopted. Rewritten
    only when it changes."""
    (Path(out) / "cases").mkdir(parents=True, exist_ok=True)
    adopt_legacy_cases(study, out)
    text = (f"# the study as run: a copy of {study.path.resolve()} (name explicit, base paths absolute)\n"
            + yaml.safe_dump(study.source, sort_keys=False, default_flow_style=None))
    target = Path(out) / "study.yaml"
    if not target.is_file() or target.read_text() != text:
        write_text(target, text)


def listed_study(study: Study, out: Path) -> Study:
    """The study whose cases summary.csv lists: ``study`` itself, or, when it holds only some of the
    cases of its study file (``dataclasses.replace(study, cases=study.cases[3:5])``), the whole
    study of ``DIR/study.yaml`` (written by :func:`prepare`), so that the other cases keep their rows
    (``missing`` where they never ran), as with ``--case``. A study with a case its file does not
    make (a case changed in memory) lists its own cases."""
    if len(expand_sweep(study.source.get("sweep"))) == len(study.cases):
        return study
    try:
        whole = load_study(Path(out) / "study.yaml")
    except ConfigError:
        return study
    ids = {c.id for c in whole.cases}
    return whole if all(c.id in ids for c in study.cases) else study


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
        record = read_record(folder) or None
        observed = read_rows(folder)
        row = {"case": case.id, "folder": str(folder.relative_to(out))}
        row.update({k: format_value(case.overrides[k]) for k in study.keys if k in case.overrides})
        if record is None:
            row["status"] = MISSING
        else:
            row.update(status=str(record.get("status", "unknown")),
                       reason=" ".join(str(record.get("reason") or "").split()),
                       wall_time=_number(record.get("wall_time")),
                       newton_iterations=str(sum(int(s.get("iterations", 0)) for s in record.get("steps", []))))
            row.update({k: _number(record.get(k)) for k in RECORD_COLUMNS})
        closed = closure_tau(observed)
        row["closure_tau"] = f"{closed:.12g}" if closed == closed else ""  # as observables.csv writes tau
        unstable = unstable_tau(observed)
        row["unstable_tau"] = f"{unstable:.12g}" if unstable == unstable else ""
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


def write_summary(study: Study, out: Path) -> list[str]:
    """Rebuild ``DIR/summary.csv`` from the case folders (rank 0 only); the cases' statuses."""
    out = Path(out)
    with _locked(out):
        columns, rows = summary_rows(study, out)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        write_text(out / SUMMARY, buffer.getvalue())
    return [r["status"] for r in rows]


def _scene_of_record(record: dict[str, Any]) -> dict[str, Any]:
    """The scene as compared for ``--resume``: without its output folder and its name (the study's
    name and the case id, itself made from the scene)."""
    scene = copy.deepcopy(record.get("scene") or {})
    scene.get("output", {}).pop("dir", None)
    scene.pop("name", None)
    return json.loads(json.dumps(scene, default=str))


def _same_scene(record: dict[str, Any], case: Case, out: Path) -> bool:
    expected = {"scene": case_scene(case, out).to_dict()}
    return _scene_of_record(record) == _scene_of_record(json.loads(json.dumps(expected, default=str)))


def adopt_legacy_cases(study: Study, out: Path) -> list[str]:
    """Rename the completed case folders of earlier ids (``003_active.alpha=3``) to the ids of the
    cases with their scene, so that ``--resume`` skips them; the others stay and are left out of
    the summary (a warning names them). The adopted folders' names (rank 0 only)."""
    cases_dir = Path(out) / "cases"
    legacy = sorted(f for f in cases_dir.iterdir() if f.is_dir() and LEGACY_ID.fullmatch(f.name)) \
        if cases_dir.is_dir() else []
    adopted, left = [], []
    for folder in legacy:
        record = read_record(folder) or None
        match = None
        if record is not None and record.get("status") == COMPLETED:
            match = next((c for c in study.cases if _same_scene(record, c, out)), None)
        target = case_folder(out, match) if match is not None else None
        if target is None or target.exists():
            left.append(folder.name)
            continue
        try:
            folder.rename(target)
        except OSError:  # another task of a job array adopted it first
            continue
        adopted.append(folder.name)
        logger.info("case folder %s (an earlier id) is case %s: renamed", folder.name, match.id)
    if left:
        logger.warning("%s: %d case folder(s) of earlier ids not adopted (not completed, or of no case of the "
                       "study): %s; their cases run again", cases_dir, len(left), ", ".join(left))
    return adopted


DONE = (COMPLETED, STOPPED)
"""The statuses ``--resume`` skips (``runs.statuses.STATUSES``): tau_end reached, or a located limit
of the model that the same scene reaches again. A record of an earlier version that says
``failed`` for such a limit runs again: the word is read, never the reason."""


def is_done(case: Case, out: Path) -> str:
    """The status of a finished run of this case's scene in its folder (:data:`DONE`; ``--resume``
    skips it), else ''."""
    record = read_record(case_folder(out, case)) or None
    if record is None or record.get("status") not in DONE:
        return ""
    if not _same_scene(record, case, out):
        logger.warning("case %s: %s with another scene (the study changed); running it again", case.id,
                       record["status"])
        return ""
    return str(record["status"])


STOPPED_FROM_OUTSIDE = ("interrupted", "the case's process exited")  # reasons of a failed run stopped from outside


def is_resumable(case: Case, out: Path) -> bool:
    """Whether the case folder holds an interrupted run of this case's scene with a checkpoint
    (``--resume`` goes on with it): status ``interrupted`` (a signal), ``running`` (killed),
    or failed because its process died (or, in records of earlier versions, was interrupted);
    a run that failed for the model or the solver runs again from the start."""
    folder = case_folder(out, case)
    record = read_record(folder) or None
    if record is None or not (folder / "checkpoint.h5").is_file():
        return False
    status, reason = record.get("status"), str(record.get("reason") or "")
    if not (status in (RUNNING, INTERRUPTED) or (status == FAILED and reason.startswith(STOPPED_FROM_OUTSIDE))):
        return False
    return _same_scene(record, case, out)


