"""Reliability with real processes: a signal at any moment (inside a Newton solve too) ends a run
or a study where a failure would, and --resume goes on; one writer per folder (the lock), no
silent overwrite, no stale files; the last converged step's fields kept on failure."""

import contextlib
import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mpi4py import MPI

from conftest import COARSE_2D
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs import checkpoint, lock
from vfurrow_fenicsx.study.file import load_study

ROOT = Path(__file__).parents[2]
PY = [sys.executable, "-m", "vfurrow_fenicsx"]
MPIRUN = Path(sys.executable).parent / "mpirun"
# 3D half body, 12 steps of about 0.3 s: a signal after a step's first Newton iteration lands inside the solve
SLOW_3D = ["geometry.dimension=3", "mesh.size=30", "load.tau_end=1.2", "load.steps=12"]

serial_only = pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="starts its own processes")


def _sets(sets: list[str]) -> list[str]:
    return [a for s in sets for a in ("--set", s)]


def _rows(folder: Path) -> list[dict[str, str]]:
    with open(folder / "observables.csv", newline="") as f:
        return list(csv.DictReader(f))


def _times(xdmf: Path) -> list[float]:
    return sorted({float(t) for t in re.findall(r'<Time Value="([^"]+)"', xdmf.read_text())})


@contextlib.contextmanager
def _held(proc: subprocess.Popen, ready: Path, timeout: float = 120.0):
    """Hold ``proc`` (started with ``start_new_session``: its whole process group) stopped from
    the moment ``ready`` exists until the block ends, then let it go on: a writer that is still
    running for as long as the test needs, however fast the machine (SIGSTOP keeps its pid
    alive and its lock held)."""
    deadline = time.monotonic() + timeout
    while not ready.is_file():
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGSTOP)
    try:
        assert proc.poll() is None, "the writer ended before it could be held"
        yield
    finally:
        os.killpg(proc.pid, signal.SIGCONT)


def _signal_inside_a_solve(cmd: list[str], sig: int, after_steps: int = 2, target=None) -> subprocess.CompletedProcess:
    """Start ``cmd`` (with -v: every Newton iteration is a line), send ``sig`` right after the first
    Newton iteration of the step following ``after_steps`` converged ones (to ``target(proc)``'s pid,
    default the process), and wait for it to end."""
    proc = subprocess.Popen(cmd, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    steps, sent = 0, False
    for line in proc.stdout:
        steps += "  step " in line
        if steps >= after_steps and "newton  1" in line:
            os.kill(target(proc) if target else proc.pid, sig)
            sent = True
            break
    out, err = proc.communicate(timeout=120)
    assert sent, f"the run ended before the signal: {err}"
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def _assert_interrupted(folder: Path, done: subprocess.CompletedProcess, sig: int) -> dict:
    name = signal.Signals(sig).name
    assert done.returncode == 128 + sig, done.stderr
    (line,) = done.stderr.strip().splitlines()
    assert re.fullmatch(rf"error: interrupted by {name} at tau = [0-9.]+; run --resume {re.escape(str(folder))} goes on "
                        "from there", line)
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "interrupted" and record["signal"] == name
    assert record["failed_attempts"] == []  # the attempt the signal cut short is no failed step
    rows = _rows(folder)
    assert record["converged_steps"] == len(rows) == len(record["steps"]) >= 2
    assert record["tau_reached"] == pytest.approx(float(rows[-1]["tau"]))
    assert checkpoint.read(folder / checkpoint.NAME).step == len(rows)  # the last converged step, checkpointed
    assert not (folder / lock.NAME).exists()  # released
    return record


def _assert_resumes(folder: Path, steps: int) -> None:
    assert main(["run", "--resume", str(folder), "-q"]) == 0
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "completed" and record["resumed"][0]["earlier_status"] == "interrupted"
    assert [int(r["step"]) for r in _rows(folder)] == list(range(1, steps + 1))
    assert "signal" not in record


# --------------------------------------------------------------------------- 1. signals
@serial_only
@pytest.mark.parametrize("sig", [signal.SIGTERM,
                                 pytest.param(signal.SIGINT, marks=pytest.mark.slow),
                                 pytest.param(signal.SIGHUP, marks=pytest.mark.slow)])
def test_a_signal_inside_a_newton_solve_interrupts_the_run(tmp_path, sig):
    folder = tmp_path / "run"
    done = _signal_inside_a_solve([*PY, "run", "configs/smoke.yaml", *_sets([*SLOW_3D, "output.every=5"]),
                                   "--output", str(folder), "-v"], sig)
    record = _assert_interrupted(folder, done, sig)
    # output.every = 5 skipped the last converged step; it is written all the same
    assert _times(folder / "solution.xdmf")[-1] == pytest.approx(record["tau_reached"])
    _assert_resumes(folder, 12)


def _rank_pid(proc: subprocess.Popen) -> int:
    """The pid of one MPI rank under ``proc`` (mpirun -> proxy -> ranks): a python process."""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        children = {}
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                pid, rest = stat.read_text().split(" ", 1)
                children.setdefault(int(rest.rsplit(")", 1)[1].split()[1]), []).append(int(pid))
            except (OSError, IndexError, ValueError):
                continue
        todo, found = [proc.pid], []
        while todo:
            pid = todo.pop()
            for child in children.get(pid, []):
                todo.append(child)
                if "python" in Path(f"/proc/{child}/cmdline").read_bytes().decode(errors="replace"):
                    found.append(child)
        if found:
            return max(found)
        time.sleep(0.1)
    raise AssertionError("no rank found")


@serial_only
@pytest.mark.slow
@pytest.mark.parametrize("sig, to", [(signal.SIGINT, "mpirun"), (signal.SIGTERM, "mpirun"), (signal.SIGHUP, "one rank")])
def test_a_signal_on_two_ranks_interrupts_every_rank(tmp_path, sig, to):
    """mpirun forwards SIGINT and SIGTERM to every rank; a signal that reaches one rank only
    (here SIGHUP, which mpirun does not forward) stops both at the same point."""
    folder = tmp_path / "run"
    cmd = [str(MPIRUN), "-n", "2", *PY, "run", "configs/smoke.yaml", *_sets(SLOW_3D), "--output", str(folder), "-v"]
    done = _signal_inside_a_solve(cmd, sig, target=_rank_pid if to == "one rank" else None)
    _assert_interrupted(folder, done, sig)
    _assert_resumes(folder, 12)


@serial_only
@pytest.mark.slow
def test_an_interrupted_study_marks_its_case_and_resume_finishes_it(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"scene": {}, "set": SLOW_3D, "sweep": {"active.alpha": [4, 6]}}))
    out = tmp_path / "out"
    done = _signal_inside_a_solve([*PY, "study", str(path), "--output", str(out), "-v"], signal.SIGTERM)
    assert done.returncode == 143, done.stderr
    first = out / "cases" / load_study(path).cases[0].id
    record = json.loads((first / "run.json").read_text())
    assert record["status"] == "interrupted" and record["failed_attempts"] == []
    at = checkpoint.read(first / checkpoint.NAME).step
    with open(out / "summary.csv", newline="") as f:
        assert [r["status"] for r in csv.DictReader(f)] == ["interrupted", "missing"]
    assert not (out / lock.NAME).exists()
    assert main(["study", str(path), "--output", str(out), "--resume", "-q"]) == 0
    record = json.loads((first / "run.json").read_text())
    assert record["status"] == "completed" and record["resumed"][0]["from_step"] == at  # went on, not rerun
    assert len(_rows(first)) == 12


# --------------------------------------------------------------------------- 2. one writer per folder
@serial_only
@pytest.mark.slow
def test_a_second_writer_stops_at_once_and_the_first_loses_nothing(tmp_path):
    folder = tmp_path / "run"
    first = subprocess.Popen([*PY, "run", "configs/smoke.yaml", *_sets(SLOW_3D), "--output", str(folder), "-q"], cwd=ROOT,
                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
    with _held(first, folder / "observables.csv"):
        for argv in (["run", "configs/smoke.yaml", "--output", str(folder)], ["run", "--resume", str(folder)]):
            second = subprocess.run([*PY, *argv], cwd=ROOT, capture_output=True, text=True, timeout=60)
            assert second.returncode == 2, second.stderr
            (line,) = second.stderr.strip().splitlines()
            assert line.startswith(f"error: {folder}: in use by run pid {first.pid} on ") and "Traceback" not in second.stderr
    assert first.wait(timeout=120) == 0, first.stderr.read()
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "completed" and len(_rows(folder)) == 12 and "resumed" not in record
    assert not (folder / lock.NAME).exists()


@serial_only
@pytest.mark.slow
def test_a_second_study_into_the_same_folder_stops(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"scene": {}, "set": SLOW_3D, "sweep": {"active.alpha": [4]}}))
    out = tmp_path / "out"
    first = subprocess.Popen([*PY, "study", str(path), "--output", str(out), "-q"], cwd=ROOT, stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    with _held(first, out / "cases" / load_study(path).cases[0].id / "observables.csv"):
        second = subprocess.run([*PY, "study", str(path), "--output", str(out)], cwd=ROOT, capture_output=True, text=True,
                                timeout=60)
        assert second.returncode == 2 and f"in use by study pid {first.pid}" in second.stderr, second.stderr
        assert len(second.stderr.strip().splitlines()) == 1
    assert first.wait(timeout=120) == 0, first.stderr.read()


def test_a_stale_lock_is_taken_over_with_a_warning(tmp_path, caplog):
    folder = tmp_path / "run"
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    if MPI.COMM_WORLD.rank == 0:
        folder.mkdir()
        (folder / lock.NAME).write_text(json.dumps({"host": os.uname().nodename, "pid": int(gone.stdout), "what": "run"}))
    with lock.holding(folder, "run", MPI.COMM_SELF):
        assert json.loads((folder / lock.NAME).read_text())["pid"] == os.getpid()
        with lock.holding(folder, "run", MPI.COMM_SELF):  # this process again: no wait on itself
            pass
        assert (folder / lock.NAME).exists()
    assert not (folder / lock.NAME).exists()
    assert "taking over the lock of run" in caplog.text


def test_a_base_scene_does_not_lend_its_output_folder(tmp_path):
    (tmp_path / "child.yaml").write_text(f"base: {ROOT / 'configs/alpha4.yaml'}\nactive: {{alpha: 6}}\n")
    assert load_scene(tmp_path / "child.yaml").output.dir == "results/child"
    assert load_scene(ROOT / "configs/alpha4.yaml").output.dir == "results/alpha4"  # a scene's own dir stays
    (tmp_path / "plain.yaml").write_text("active: {alpha: 6}\n")
    assert load_scene(tmp_path / "plain.yaml").output.dir == "results/plain"


@serial_only
def test_another_scenes_completed_run_is_not_overwritten_silently(tmp_path, capsys):
    folder = tmp_path / "run"
    sets = _sets([*COARSE_2D, "load.steps=1", "load.tau_end=0.2"])
    assert main(["run", "configs/smoke.yaml", *sets, "--output", str(folder), "-q"]) == 0
    (folder / "plots").mkdir()
    (folder / "plots" / "observables.png").write_bytes(b"stale")
    (folder / "notes.txt").write_text("mine")
    other = tmp_path / "other.yaml"
    other.write_text((ROOT / "configs/smoke.yaml").read_text())
    capsys.readouterr()
    assert main(["run", str(other), *sets, "--output", str(folder), "-q"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "holds a completed run of another scene (name: 'smoke' -> 'other')" in line and "--overwrite" in line
    assert json.loads((folder / "run.json").read_text())["scene"]["name"] == "smoke"  # untouched
    assert main(["run", str(other), *sets, "--set", "output.xdmf=false", "--output", str(folder), "-q", "--overwrite"]) == 0
    assert json.loads((folder / "run.json").read_text())["scene"]["name"] == "other"
    # what the new run does not write again is gone; a file the layout does not name stays
    assert not (folder / "plots").exists() and not (folder / "solution.xdmf").exists()
    assert (folder / "notes.txt").read_text() == "mine"
    assert main(["run", str(other), *sets, "--output", str(folder), "-q"]) == 0  # the same scene again: no question


@serial_only
def test_another_resolved_scene_of_the_same_name_needs_overwrite(tmp_path, capsys):
    """Not only another name: any key that changes results (active.alpha, a preset's mesh) is another
    scene; the keys that say only where and how much is written (output.dir, output.xdmf) are not."""
    folder = tmp_path / "run"
    sets = _sets([*COARSE_2D, "load.steps=1", "load.tau_end=0.2"])
    assert main(["run", "configs/smoke.yaml", *sets, "--output", str(folder), "-q"]) == 0
    first = json.loads((folder / "run.json").read_text())["scene"]
    capsys.readouterr()
    assert main(["run", "configs/smoke.yaml", *sets, "--set", "active.alpha=8", "--output", str(folder), "-q"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert f"holds a completed run of another scene (active.alpha: {first['active']['alpha']!r} -> 8.0)" in line
    assert "pass --overwrite to replace it, or another --output folder" in line
    assert json.loads((folder / "run.json").read_text())["scene"] == first  # untouched
    assert main(["run", "configs/smoke.yaml", *sets, "--set", "preset=fast", "--set", "mesh.size=16",
                 "--output", str(folder), "-q"]) == 2
    line = capsys.readouterr().err
    assert "preset: 'paper' -> 'fast'" in line and "mesh.size: 12.0 -> 16.0" in line
    # the same scene again, written elsewhere-named and without the series: no question, as before
    assert main(["run", "configs/smoke.yaml", *sets, "--set", "output.dir=results/elsewhere", "--set",
                 "output.xdmf=false", "--output", str(folder), "-q"]) == 0
    assert main(["run", "configs/smoke.yaml", *sets, "--set", "active.alpha=8", "--output", str(folder), "-q",
                 "--overwrite"]) == 0
    assert json.loads((folder / "run.json").read_text())["scene"]["active"]["alpha"] == 8.0


# --------------------------------------------------------------------------- 5. fields kept on failure
@pytest.mark.mpi
def test_a_failed_run_writes_its_last_converged_fields(shared_path):
    from vfurrow_fenicsx.runs.runner import run

    sc = load_scene(None, [*COARSE_2D, "load.steps=2", "load.tau_end=1.6", "solver.petsc_options.snes_max_it=4",
                           "load.min_step=0.1", "output.every=5"])
    result = run(sc, shared_path / "run", MPI.COMM_WORLD)
    assert result.status == "failed" and 1 <= len(result.rows) < 5  # then cut below min_step
    assert _times(result.folder / "solution.xdmf") == pytest.approx([result.rows[-1]["tau"]])
