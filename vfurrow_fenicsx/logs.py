"""Console logging: rank 0 speaks for all, progress on stdout, problems on stderr.

Owns the console handlers of the package's logger (``vfurrow_fenicsx``; every module logs
to ``vfurrow_fenicsx.*``): one handler pair with a rank-0 filter, progress on stdout,
warnings and errors on stderr as ``error: ...`` lines. ``-v`` adds per-Newton-iteration
detail, ``-q`` keeps only warnings and errors. Records marked ``file_only`` (tracebacks) go to
the run's ``run.log`` and never to the console. The command line sets it up; a Python user
may call :func:`setup_logging` too. While a study runs a case (:func:`naming_case`), every
warning and error names the case. It also owns which rank this process is for whoever speaks
or draws once (:func:`world_rank`: 0 where mpi4py is not installed, a reading-only install).
"""

from __future__ import annotations

import contextlib
import logging
import sys

logger = logging.getLogger("vfurrow_fenicsx")


def world_rank() -> int:
    """This process's rank in MPI's COMM_WORLD; 0 without mpi4py (an install for reading and
    drawing results only: one process)."""
    try:
        from mpi4py import MPI
    except ImportError:
        return 0
    return MPI.COMM_WORLD.rank


class _RankZeroConsole(logging.Filter):
    """Rank 0 speaks for all (they log the same); tracebacks stay in run.log."""

    def __init__(self, rank: int, below: int | None = None, only: str | None = None):
        super().__init__()
        self.rank, self.below, self.only = rank, below, only

    def filter(self, record: logging.LogRecord) -> bool:
        if self.rank != 0 or getattr(record, "file_only", False):
            return False
        if self.only is not None and not record.name.startswith(self.only):
            return False
        return self.below is None or record.levelno < self.below


class _Console(logging.StreamHandler):
    """A handler on whatever sys.stdout or sys.stderr is when it writes (callers and tests
    swap the streams; a handler bound to an old one writes to a closed file)."""

    def __init__(self, name: str):
        self._stream_name = name
        super().__init__()

    @property
    def stream(self):
        return getattr(sys, self._stream_name)

    @stream.setter
    def stream(self, value) -> None:  # StreamHandler sets it; the current stream is always used
        pass


class _LevelPrefix(logging.Formatter):
    """``error: ...`` on every line: a message of several errors is several one-line errors."""

    def format(self, record: logging.LogRecord) -> str:
        level = record.levelname.lower()
        return "\n".join(f"{level}: {line}" for line in record.getMessage().splitlines() or [""])


def setup_logging(verbosity: int = 0, progress_from: str | None = None) -> None:
    """Console logging of the package: -1 quiet (warnings and errors), 0 progress, 1 Newton detail.

    With ``progress_from`` (a logger name) the log is kept at INFO even when quiet (for the
    runs' run.log) and the console's progress shows only that logger's messages (none when
    quiet, everything at verbosity 1).
    """
    rank = world_rank()
    for handler in [h for h in logger.handlers if getattr(h, "vfurrow_console", False)]:
        logger.removeHandler(handler)
    progress = _Console("stdout")
    only = progress_from if progress_from and verbosity == 0 else None
    progress.addFilter(_RankZeroConsole(rank, below=logging.WARNING, only=only))
    if progress_from and verbosity < 0:
        progress.setLevel(logging.WARNING)  # and below WARNING: nothing
    problems = _Console("stderr")
    problems.setLevel(logging.WARNING)
    problems.addFilter(_RankZeroConsole(rank))
    problems.setFormatter(_LevelPrefix())
    for handler in (progress, problems):
        handler.vfurrow_console = True
        logger.addHandler(handler)
    quiet = logging.INFO if progress_from else logging.WARNING
    logger.setLevel(quiet if verbosity < 0 else logging.DEBUG if verbosity > 0 else logging.INFO)
    logger.propagate = False


@contextlib.contextmanager
def naming_case(case_id: str):
    """Meanwhile every warning and error of the package names the case (``case ID: ...``), on the
    console and in any log file (the case's run.log), whichever module logs it."""
    previous = logging.getLogRecordFactory()
    prefix = f"case {case_id}"

    def factory(*args, **kwargs):
        record = previous(*args, **kwargs)
        if record.levelno >= logging.WARNING and record.name.startswith(logger.name):
            message = record.getMessage()
            if not message.startswith(prefix):  # the study's own lines name the case already
                record.msg, record.args = f"{prefix}: {message.lstrip()}", ()
        return record

    logging.setLogRecordFactory(factory)
    try:
        yield
    finally:
        logging.setLogRecordFactory(previous)
