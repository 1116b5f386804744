"""Collective reads: a file read on rank 0 and its value, or its error, given to every rank.

Owns :func:`read_on_rank0`, so that every rank raises the same error for a file one rank read
(a checkpoint, a run's record) and none waits on a broadcast that another skipped.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def read_on_rank0(comm, read: Callable[[], Any], catch: type[Exception], error: type[Exception]) -> Any:
    """``read()`` on rank 0, its value on every rank; a ``catch`` raised there becomes ``error``
    (with the same message) on every rank (collective)."""
    value, message = None, None
    if comm.rank == 0:
        try:
            value = read()
        except catch as err:
            message = str(err)
    message = comm.bcast(message, root=0)
    if message:
        raise error(message)
    return comm.bcast(value, root=0)
