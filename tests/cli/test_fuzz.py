"""Fuzzed scenes (bench/fuzz_scenes.py): a seeded subset of mangled scene files through ``check``
and ``run`` in this process. Bad input exits 2 with one error line; a scene still valid may run
(exit 0, or 1 with one error line); never a traceback, never a write outside the output folder.
Where the mangling touched a known key or file, the error line names it."""

import importlib.util
import sys
from collections import Counter
from pathlib import Path

import pytest
from mpi4py import MPI

_spec = importlib.util.spec_from_file_location("fuzz_scenes", Path(__file__).parents[2] / "bench" / "fuzz_scenes.py")
fuzz = sys.modules.setdefault("fuzz_scenes", importlib.util.module_from_spec(_spec))  # dataclasses look it up
_spec.loader.exec_module(fuzz)

CASES = fuzz.make_cases(seed=15, n=24)  # two of each kind of mangling


def test_the_cases_are_seeded_and_cover_every_kind():
    again = fuzz.make_cases(seed=15, n=24)
    assert [(c.what, c.content) for c in again] == [(c.what, c.content) for c in CASES]
    assert Counter(c.kind for c in CASES) == {k: 2 for k in {c.kind for c in CASES}} and len({c.kind for c in CASES}) == 12
    assert [c.what for c in fuzz.make_cases(seed=16, n=24)] != [c.what for c in CASES]


@pytest.mark.parametrize("case", CASES, ids=[f"{c.index}-{c.kind}" for c in CASES])
@pytest.mark.parametrize("command", ["check", "run"])
def test_a_mangled_scene_ends_cleanly(case, command, monkeypatch):
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("each case has a working folder of its own (rank-local)")
    monkeypatch.setenv("VFURROW_MESH_CACHE", fuzz.MESH_CACHE)
    outcome = fuzz.run_one(case, command, fuzz.inprocess_call)
    assert outcome.problems() == [], f"{case.what}: {outcome.stderr[-2000:]}"
