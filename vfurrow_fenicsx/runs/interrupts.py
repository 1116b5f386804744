"""Interrupts: SIGTERM, SIGINT and SIGHUP end a run where a failure would, never inside a solve.

Owns the signals a run stops on (:data:`SIGNALS`), their handlers and the rule that decides.
A handler only notes the signal (:func:`catching`): Python runs it between two bytecodes,
which inside a Newton solve is one of the SNES callbacks, and an exception raised there would
leave PETSc's vectors locked and the attempt counted as a failed step. The run asks
(:func:`pending`) at points where every rank is: before each load step, after a failed attempt
and at every Newton iteration; the ranks agree by an allreduce, so a signal that reached one
rank only (``kill`` of one pid; mpirun forwards SIGINT and SIGTERM to every rank) stops them
all at the same point. The exit status of an interrupted command is 128 + the signal's number
(``statuses.signal_exit_status``).
"""

from __future__ import annotations

import contextlib
import signal
import threading

from mpi4py import MPI

SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)

_received = 0   # the first signal noted since the outermost catching() began (0: none)
_depth = 0      # nested catching() (a study's cases run inside the study's)


def _note(signum, frame) -> None:
    global _received
    _received = _received or signum


@contextlib.contextmanager
def catching():
    """While it lasts, :data:`SIGNALS` are noted, not acted on (in the main thread; elsewhere
    Python delivers no signals). Nested uses share one note; the outermost restores the
    handlers it found and forgets the note."""
    global _depth, _received
    installed = {}
    if _depth == 0 and threading.current_thread() is threading.main_thread():
        installed = {sig: signal.signal(sig, _note) for sig in SIGNALS}
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if _depth == 0:
            for sig, handler in installed.items():
                signal.signal(sig, handler)
            _received = 0


def received() -> int:
    """The signal this process noted (0: none); not collective."""
    return _received


def pending(comm=None) -> int:
    """The signal any rank of ``comm`` noted, the same on every rank (0: none); collective."""
    comm = comm or MPI.COMM_WORLD
    return comm.allreduce(_received, op=MPI.MAX) if comm.size > 1 else _received


def name(signum: int) -> str:
    """'SIGTERM' for 15."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"
