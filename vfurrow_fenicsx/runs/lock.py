"""The output folder's lock: one writer per folder, a run's or a study's.

Owns the lock file (:data:`NAME`, in the folder: the holder's host, pid, what it is and since
when), how it is taken (rank 0 creates it with ``O_CREAT | O_EXCL``, so of two processes
exactly one succeeds, and tells the other ranks), what a second writer is told
(:class:`FolderBusyError`: bad input, exit status 2, one line naming the folder and the
holder, raised before it has touched anything), the stale lock (the same host and its pid
gone: taken over with a warning; on another host it cannot be told and is left to the user),
its release on every way out (:func:`holding`), and the check that takes nothing
(:func:`refuse_if_held`, for a resume that reads the folder before it locks it). A process
that holds the lock already (a study's case resumed by the study, a resume inside a run's own
process) takes it again without waiting for itself.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import logging
import os
import socket
from pathlib import Path

from mpi4py import MPI

from ..config import ConfigError

logger = logging.getLogger(__name__)

NAME = ".lock"


class FolderBusyError(ConfigError):
    """Another process writes into the folder (exit status 2: nothing was run or touched)."""


def _holder(path: Path) -> dict:
    try:
        found = json.loads(path.read_text())
        return found if isinstance(found, dict) else {}
    except (OSError, ValueError):
        return {}  # being written, or garbled: a holder we cannot name


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process
    return True


def _busy(folder: Path, me: dict) -> tuple[str | None, bool]:
    """Rank 0: (why the lock on ``folder`` is another live process's, whether it is this
    process's own); (None, False) when nobody holds it or its holder is gone."""
    path = folder / NAME
    if not path.exists():
        return None, False
    held = _holder(path)
    if held.get("host") == me["host"] and held.get("pid") == me["pid"]:
        return None, True
    pid = held.get("pid")
    if held.get("host") == me["host"] and isinstance(pid, int) and not _alive(pid):
        return None, False
    who = (f"{held.get('what', 'a process')} pid {held['pid']} on {held.get('host', '?')} since {held.get('since', '?')}"
           if held else f"a process (unreadable {NAME})")
    return (f"{folder}: in use by {who}; wait for it, or give another output folder "
            f"(remove {path} only if that process is gone)"), False


def _me(what: str) -> dict:
    return {"host": socket.gethostname(), "pid": os.getpid(), "what": what,
            "since": datetime.datetime.now().astimezone().isoformat(timespec="seconds")}


def _take(folder: Path, what: str) -> tuple[str | None, bool]:
    """Rank 0: (why not, whether this process held it already)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / NAME
    me = _me(what)
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            why, own = _busy(folder, me)
            if why or own:
                return why, own
            held = _holder(path)
            logger.warning("%s: taking over the lock of %s %s, which is gone", folder, held.get("what", "process"),
                           held.get("pid", "?"))
            path.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as f:
            json.dump(me, f)
        return None, False
    return f"{folder}: the lock was taken over by another process at the same time", False


def refuse_if_held(folder: str | Path, comm=None) -> None:
    """:class:`FolderBusyError` on every rank if another live process holds ``folder``'s lock;
    takes nothing and makes nothing (collective). For what must look into a folder before it
    may lock it (a resume reads the run's record first): a busy folder is named as busy, not
    as whatever its half-written files would say."""
    comm = comm or MPI.COMM_WORLD
    why = _busy(Path(folder), _me("check"))[0] if comm.rank == 0 else None
    why = comm.bcast(why, root=0)
    if why:
        raise FolderBusyError(why)


@contextlib.contextmanager
def holding(folder: str | Path, what: str = "run", comm=None):
    """Hold the lock on ``folder`` (created if missing) while the block runs; collective.
    :class:`FolderBusyError` on every rank if another live process holds it."""
    comm = comm or MPI.COMM_WORLD
    folder = Path(folder)
    why, again, error = None, False, FolderBusyError
    if comm.rank == 0:
        try:
            why, again = _take(folder, what)
        except OSError as err:  # a file in its place, no permission
            why, error = f"{folder}: cannot be written ({err.strerror or err})", ConfigError
    why, again, error = comm.bcast((why, again, error), root=0)
    if why:
        raise error(why)
    try:
        yield
    finally:
        if comm.rank == 0 and not again:
            (folder / NAME).unlink(missing_ok=True)
