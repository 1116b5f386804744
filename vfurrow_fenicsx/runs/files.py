"""Files: the names of what a run leaves in its folder, and run.json's one writer and reader.

Owns the file names of a run folder (``RUN_RECORD``, ``OBSERVABLES_CSV``, ``RUN_LOG``, ``SENSITIVITIES_CSV``,
``SOLUTION`` and its ``.h5``, ``SOLUTION_STRUCTURE``, ``PLOTS``, the resumed series'
``RESUMED_SERIES``), the structure file that goes with a series (:func:`structure_name`) and
the format of run.json: :func:`write_record` is its one writer (non-finite floats as null,
"inf", "-inf"), :func:`read_record` its one reader (:class:`RecordError` when it is missing
or not a run's record; the keys of earlier versions read under today's names, :data:`RENAMED`).
What is written into them, and when, is ``output``'s.

Standard library only (no dolfinx, MPI or numpy): the readers of a finished run
(``results``, ``study``, ``post``) take these names from here on a machine without the solver.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

RUN_RECORD = "run.json"
OBSERVABLES_CSV = "observables.csv"
RUN_LOG = "run.log"
SENSITIVITIES_CSV = "sensitivities.csv"  # ``sensitivity``'s derivatives of a step's observables
SOLUTION = "solution.xdmf"
SOLUTION_STRUCTURE = "solution_structure.npy"
PLOTS = "plots"  # the run's figures (``post.plots``), drawn from the files above
RESUMED_SERIES = "solution_resumed_*"  # a resumed run's own XDMF series (+ .h5, _structure.npy)


def structure_name(xdmf: str) -> str:
    """The node-structure file that goes with an XDMF series (``solution_structure.npy``)."""
    return xdmf.replace(".xdmf", "_structure.npy")


def write_record(folder: Path, record: dict[str, Any]) -> None:
    """``folder/run.json`` anew (atomically: a reader sees the old record or the new one).
    The one writer of run.json; non-finite floats become null, "inf" and "-inf"."""
    folder = Path(folder)
    tmp = folder / f".{RUN_RECORD}.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(_clean(record), indent=2))
    tmp.replace(folder / RUN_RECORD)


class RecordError(ValueError):
    """A folder without a readable run record."""


RENAMED = {
    (): {"stopped": "ended_before_tau_end"},
    ("closure_bisection",): {"stopped": "ended_early"},
}
"""run.json's keys renamed since they were first written, by where they sit (the keys above them):
earlier version's name -> today's. ``stopped`` was both: the reason a completed run ended before
load.tau_end (load.stop_at_closure), and why a closure bisection ended before its tolerance; the
word is a status's (``runs.statuses.STOPPED``), which neither is."""


def _renamed(record: dict[str, Any]) -> dict[str, Any]:
    """A record of an earlier version with today's key names (a key of today's name wins)."""
    for where, names in RENAMED.items():
        place = record
        for key in where:
            place = place.get(key) if isinstance(place, dict) else None
        if isinstance(place, dict):
            for old, new in names.items():
                if old in place:
                    value = place.pop(old)
                    place.setdefault(new, value)
    return record


def read_record(folder: Path, with_scene: bool = True) -> dict[str, Any]:
    """``folder/run.json``, the run's record, its keys of earlier versions under today's names
    (:data:`RENAMED`); :class:`RecordError` if it is missing, unreadable or not a mapping, or
    (``with_scene``) has no scene. The one reader of run.json."""
    path = Path(folder) / RUN_RECORD
    try:
        record = json.loads(path.read_text())
    except FileNotFoundError:
        raise RecordError(f"{folder}: no {RUN_RECORD}, not a run folder") from None
    except (OSError, ValueError) as err:
        raise RecordError(f"{path}: unreadable ({err})") from None
    if not isinstance(record, dict) or (with_scene and not isinstance(record.get("scene"), dict)):
        raise RecordError(f"{path}: not a run's record (no scene)")
    return _renamed(record) if isinstance(record, dict) else record


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value
