"""Peak memory: the resident high-water mark of a run, per rank and summed (Linux /proc).

Owns resetting this process's peak at the start of a run (a study runs cases one after
another in one process, and each reports its own) and reading it after every step.
"""

from __future__ import annotations

import contextlib
import resource
from pathlib import Path

from mpi4py import MPI

_STATUS, _CLEAR_REFS = Path("/proc/self/status"), Path("/proc/self/clear_refs")


def reset_peak_memory() -> None:
    """Start this process's peak resident memory afresh (Linux), so that a run sharing its
    process with earlier ones (a study's cases one after another) reports its own peak."""
    with contextlib.suppress(OSError):
        _CLEAR_REFS.write_text("5")  # resets VmHWM to the current resident set


def peak_memory(comm) -> dict[str, float]:
    """The peak resident memory (MiB) since :func:`reset_peak_memory` (since the process
    started where /proc is missing): the largest rank's and the sum over the ranks.

    Collective; taken after every converged step, so a run's record has it even when the run
    stops on one rank's exception (a reduction in the ``finally`` could hang)."""
    local = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux
    with contextlib.suppress(OSError, ValueError, StopIteration):
        line = next(li for li in _STATUS.read_text().splitlines() if li.startswith("VmHWM:"))
        local = float(line.split()[1]) / 1024.0
    return {"peak_memory_mb": comm.allreduce(local, op=MPI.MAX), "peak_memory_total_mb": comm.allreduce(local, op=MPI.SUM)}
