"""Run statuses that mean one thing each: completed, stopped (a located limit of the model),
failed (the solver or the code), interrupted (a signal); their exit statuses from real runs on
the command line, a study that mixes them, and the user guide's one table (docs/guide/running.md) checked against the code.
A signal's (interrupted, 128 + N) is tests/runs/test_reliability.py's, section 1."""

from __future__ import annotations

import ast
import csv
import json
import re
import signal
from pathlib import Path

import pytest
import yaml
from mpi4py import MPI

import vfurrow_fenicsx as vf
from conftest import COARSE_2D
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.runs import checks
from vfurrow_fenicsx.runs.runner import resume
from vfurrow_fenicsx.runs.statuses import (
    COMPLETED,
    EXIT_INPUT,
    EXIT_STATUS,
    FAILED,
    INTERRUPTED,
    MISSING,
    RUNNING,
    STATUSES,
    STOPPED,
    count_statuses,
    exit_status,
    study_exit_status,
)

ROOT = Path(__file__).resolve().parents[2]
# the paper's alpha study's case alpha = 2 at the default preset: the flanks close (tau 1.67), then a
# cell's apical corner folds (located between 1.720 and 1.727), the paper's wedge's limit
CLOSES_THEN_FOLDS = ["configs/cross_section_2d.yaml", "--set", "active.alpha=2"]
# the coarse ring folds at a node before it closes (tests/runs/test_checks.py), in 8 steps
FOLDS = {"load.tau_end": 2.4, "load.steps": 8, "load.min_step": 0.01, "active.wedge": "paper"}
FAIL = {"solver.petsc_options.snes_max_it": 1, "load.max_cuts": 0}  # Newton cannot converge, no cut allowed
TINY = [*COARSE_2D, "load.tau_end=0.4", "load.steps=2"]


def _record(folder: Path) -> dict:
    return json.loads((folder / "run.json").read_text())


def _summary(folder: Path) -> list[dict[str, str]]:
    with open(folder / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------------------- the one table
def _table() -> dict[str, list[str]]:
    """docs/guide/running.md's "Statuses and exit codes" table: status -> its cells (without the backticks)."""
    text = (ROOT / "docs" / "guide" / "running.md").read_text()
    section = text.split("\n## Statuses and exit codes\n", 1)[1].split("\n#", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")][1:]  # the head left out
    cells = [[c.strip() for c in row.strip("|").split("|")] for row in rows]
    return {c[0].strip("`"): c[1:] for c in cells}


def _leading_number(cell: str) -> str:
    return re.match(r"(128 \+ N|\d+)", cell)[1]


def test_the_guide_table_is_the_codes():
    table = _table()
    assert set(table) == {*STATUSES, "(bad input)"}  # every status, once, and nothing else
    for status in (COMPLETED, STOPPED, FAILED):
        assert _leading_number(table[status][1]) == str(EXIT_STATUS[status]) == str(exit_status(status)), status
    assert _leading_number(table[INTERRUPTED][1]) == "128 + N" and exit_status(INTERRUPTED, signal.SIGTERM) == 143
    assert _leading_number(table["(bad input)"][1]) == str(EXIT_INPUT)
    # a study's column: its exit status with every case of that status (the rest completed)
    for status in (COMPLETED, STOPPED, FAILED):
        assert _leading_number(table[status][2]) == str(study_exit_status([COMPLETED, status])), status
    assert _leading_number(table[INTERRUPTED][2]) == "128 + N"
    assert len(set(EXIT_STATUS.values()) | {EXIT_INPUT}) == 4 and all(v < 128 for v in EXIT_STATUS.values())


def _status_literals(path: Path) -> list[str]:
    """``status == "completed"``, ``.get("status", "missing")``: a status word spelt out where a
    status is compared or defaulted, not taken from runs.statuses."""
    words = {*STATUSES, RUNNING, MISSING}
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get" \
                and node.args and isinstance(node.args[0], ast.Constant) and node.args[0].value == "status":
            operands = node.args[1:]
        elif isinstance(node, ast.keyword) and node.arg == "status":
            operands = [node.value]
        else:
            continue
        for operand in operands:
            items = operand.elts if isinstance(operand, (ast.Tuple, ast.List, ast.Set)) else [operand]
            found += [f"{path.relative_to(ROOT)}:{node.lineno} {item.value!r}" for item in items
                      if isinstance(item, ast.Constant) and item.value in words]
    return found


def test_the_status_words_have_one_owner():
    """Every module but runs/statuses.py (and the scripts that use the package) names a status by
    its constant: a word spelt differently in one place would be a status of its own."""
    owner = ROOT / "vfurrow_fenicsx" / "runs" / "statuses.py"
    # load_step.py compares two trees' packages and imports neither
    paths = [p for folder in ("vfurrow_fenicsx", "scripts", "bench", "demos") for p in sorted((ROOT / folder).rglob("*.py"))
             if p != owner and p.name != "load_step.py"]
    assert [hit for p in paths for hit in _status_literals(p)] == []
    assert _status_literals(Path(__file__)) != []  # the check finds them: this file spells them out


def test_a_study_counts_its_cases_apart_and_exits_by_the_worst():
    paper = [COMPLETED] * 11 + [STOPPED] * 3
    assert count_statuses(paper) == "11 completed, 3 stopped at the model's limit"
    assert count_statuses([FAILED, COMPLETED, "missing", INTERRUPTED, STOPPED]) == \
        "1 completed, 1 stopped at the model's limit, 1 failed, 1 interrupted, 1 missing"
    assert study_exit_status([COMPLETED] * 3) == 0
    assert study_exit_status(paper) == 3 and study_exit_status([STOPPED]) == 3
    assert study_exit_status([*paper, FAILED]) == 1
    assert study_exit_status([COMPLETED, INTERRUPTED]) == 1 and study_exit_status([COMPLETED, "missing"]) == 1
    assert study_exit_status([COMPLETED, INTERRUPTED], signal.SIGINT) == 130


# --------------------------------------------------------------------------- single runs
@pytest.mark.mpi
@pytest.mark.slow
def test_a_run_that_folds_after_closing_is_stopped_and_exits_3(shared_path, capsys):
    """The case of the issue: the flanks close, then a node folds at the paper's wedge's limit."""
    out = shared_path / "a2"
    capsys.readouterr()
    assert main(["run", *CLOSES_THEN_FOLDS, "--output", str(out), "-q"]) == 3
    record = _record(out)
    assert record["status"] == "stopped" and record["limit"] == checks.NODE_FOLD
    assert record["reason"].startswith("check min_det_F_nodes failed at tau = ")
    assert "model's limit" in record["reason"] and "Located between tau = " in record["reason"]
    closure = re.search(r"The run stopped after the flanks closed \(closure_tau ([0-9.]+)\)\.$", record["reason"])
    assert closure and 1.6 < float(closure[1]) < record["tau_reached"]
    if MPI.COMM_WORLD.rank == 0:
        said = [line for line in capsys.readouterr().err.splitlines() if "stopped" in line]
        assert said == [f"warning: stopped: {record['reason']}"]  # a warning, not an error line
    # nothing to resume: the same scene stops there again (the record is left as it is)
    before = (out / "run.json").read_text()
    again = resume(out, comm=MPI.COMM_WORLD)
    assert again.stopped and again.exit_status == 3 and again.reason == record["reason"]
    assert (out / "run.json").read_text() == before
    assert main(["run", "--resume", str(out), "-q"]) == 3
    # a load.* override goes on: without the node check the same run completes from its last step
    on = resume(out, ["load.check_node_det_F=false"], MPI.COMM_WORLD)
    assert on.ok and on.exit_status == 0 and "limit" not in on.record
    assert on.record["resumed"][-1]["earlier_status"] == "stopped"


@pytest.mark.slow
def test_completed_and_failed_runs_exit_0_and_1(tmp_path):
    assert main(["run", "configs/smoke.yaml", "--output", str(tmp_path / "ok"), "-q"]) == 0
    assert _record(tmp_path / "ok")["status"] == "completed"
    sets = [a for k, v in FAIL.items() for a in ("--set", f"{k}={v}")]
    assert main(["run", "configs/smoke.yaml", *sets, "--output", str(tmp_path / "bad"), "-q"]) == 1
    record = _record(tmp_path / "bad")
    assert record["status"] == "failed" and "Newton failed" in record["reason"] and "limit" not in record


def test_a_folder_of_an_earlier_version_reads_as_it_says(tmp_path):
    """Before ``stopped`` existed a located fold ended ``failed``: read as failed (never reclassified by
    its reason), so the report says failed and ``study --resume`` runs it again."""
    from vfurrow_fenicsx.post.report import load_cases, summary_table

    (tmp_path / "run.json").write_text(json.dumps({
        "status": "failed", "reason": "check min_det_F_nodes failed at tau = 1.72707 (step 11): ... This is the "
        "model's limit for this wedge and mesh (docs/stability.md), not a solver failure ... Located between tau = "
        "1.72039 (the last step kept) and 1.72707.", "scene": {}, "steps": []}))
    (tmp_path / "observables.csv").write_text("step,tau,h,furrow_closed,closure_tau\n1,1.7,30,1,1.67\n")
    case = load_cases([tmp_path]).cases[0]
    assert case.status == "failed" and case.status_text == "failed"
    table = summary_table(load_cases([tmp_path]), tmp_path)
    assert "| failed |" in table and "Cases that did not complete:" in table and "stopped" not in table


# --------------------------------------------------------------------------- a study that mixes them
def _study(folder: Path, cases: list[dict]) -> Path:
    path = folder / "mixed.yaml"
    if MPI.COMM_WORLD.rank == 0:
        path.write_text(yaml.safe_dump({"scene": {}, "set": TINY, "sweep": {"cases": cases}}, sort_keys=False))
    MPI.COMM_WORLD.barrier()
    return path


@pytest.mark.mpi
@pytest.mark.slow
def test_a_study_counts_completed_stopped_and_failed_apart(shared_path, capsys):
    from vfurrow_fenicsx.post.report import load_cases, summary_table
    from vfurrow_fenicsx.study.file import load_study

    path = _study(shared_path, [{"active.alpha": 4}, FOLDS, FAIL])
    out = shared_path / "out"
    capsys.readouterr()
    assert main(["study", str(path), "--output", str(out)]) == 1  # one failed
    rows = _summary(out)
    assert [r["status"] for r in rows] == ["completed", "stopped", "failed"]
    assert "Located between" in rows[1]["reason"] and "Newton failed" in rows[2]["reason"]
    if MPI.COMM_WORLD.rank == 0:
        lines = capsys.readouterr().out.splitlines()
        assert any(re.fullmatch(r"study mixed: 3 cases: 1 completed, 1 stopped at the model's limit, 1 failed, "
                                r"in [0-9.]+ s -> .*summary\.csv", line) for line in lines), lines
    # the report tells the stopped case from the failed one
    table = summary_table(load_cases([out]), out)
    assert f"| stopped: {checks.NODE_FOLD} |" in table and "| failed |" in table
    assert "Cases stopped at the model's limit (not a failure):" in table
    # --resume skips the completed and the stopped case and reruns the failed one
    cases = load_study(path).cases
    stamps = [(out / "cases" / c.id / "run.json").stat().st_mtime_ns for c in cases]
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 1
    again = [(out / "cases" / c.id / "run.json").stat().st_mtime_ns for c in cases]
    assert [a == b for a, b in zip(stamps, again)] == [True, True, False]
    # --case (a job array's task) exits as its case ended
    assert main(["study", str(path), "--case", "1", "--output", str(out)]) == 3
    # none failed: every case completed or stopped at the model's limit, exit status 3
    path = _study(shared_path, [{"active.alpha": 4}, FOLDS])
    result = vf.run_study(path, shared_path / "out2")
    assert result.status == 3 and result.finished and not result.ok
    assert list(result.statuses().values()) == ["completed", "stopped"]
