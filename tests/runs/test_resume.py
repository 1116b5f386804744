"""Checkpoints and resuming: a run killed by a real signal, a failed run, contact, a study, and
another rank count each go on to the result of an uninterrupted run; what a resume refuses."""

import csv
import json
import math
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.simulation import Simulation
from vfurrow_fenicsx.results import read_observables, read_solution
from vfurrow_fenicsx.runs import checkpoint
from vfurrow_fenicsx.runs.runner import resume, run
from vfurrow_fenicsx.study.file import load_study

ROOT = Path(__file__).parents[2]
# round-off columns: at 1e-12 of the residual scale they differ between any two rank counts
ROUND_OFF = {"residual": 1e-9, "pin_reaction": 1e-9, "yolk_volume_error": 1e-12}
SMALLER_STEP = ["load.steps=2", "load.tau_end=1.6", "solver.petsc_options.snes_max_it=4"]  # cuts needed


def _rows(folder: Path) -> list[dict[str, str]]:
    with open(folder / "observables.csv", newline="") as f:
        return list(csv.DictReader(f))


def _assert_same_rows(got: list[dict], want: list[dict], rel: float = 1e-9, skip: tuple[str, ...] = ()) -> None:
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert list(g) == list(w)
        for key in w:
            if key in skip:
                continue
            a, b = float(g[key]), float(w[key])
            if math.isnan(b):
                assert math.isnan(a), (w["step"], key)
            else:
                assert a == pytest.approx(b, rel=rel, abs=ROUND_OFF.get(key, 1e-12)), (w["step"], key)


def _times(xdmf: Path) -> list[float]:
    return sorted({float(t) for t in re.findall(r'<Time Value="([^"]+)"', xdmf.read_text())})


def _start(argv: list[str], cwd: Path = ROOT) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "vfurrow_fenicsx", *argv], cwd=cwd, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _kill_after(proc: subprocess.Popen, csv_file: Path, rows: int, sig: int, timeout: float = 120.0) -> None:
    """Send ``sig`` once ``csv_file`` has ``rows`` data rows; fail if the process ends first."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it was killed: {proc.stderr.read()}")
        if csv_file.is_file() and len(csv_file.read_text().splitlines()) - 1 >= rows:
            proc.send_signal(sig)
            proc.wait(timeout=30)
            assert proc.returncode in (-sig, 128 + sig)  # killed, or (SIGTERM) interrupted at its last step
            return
        time.sleep(0.005)
    proc.kill()
    pytest.fail("no rows in time")


# --------------------------------------------------------------------------- (a) a real kill
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
@pytest.mark.slow
def test_a_killed_run_resumes_to_the_uninterrupted_result(tmp_path, sig):
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("starts its own serial processes")
    # 3D half body: closure contact on the mirror plane, exact yolk; about 50 ms a step
    sets = [*COARSE_3D, "load.tau_end=1.2", "load.steps=24"]
    argv = [a for s in sets for a in ("--set", s)]
    killed = tmp_path / "killed"
    _kill_after(_start(["run", "configs/smoke.yaml", *argv, "--output", str(killed), "-q"]),
                killed / "observables.csv", 6, sig)
    before = json.loads((killed / "run.json").read_text())
    earlier = "running" if sig == signal.SIGKILL else "interrupted"  # killed: nothing had the time to say otherwise
    assert before["status"] == earlier
    at = checkpoint.read(killed / checkpoint.NAME).step
    assert 5 <= at < 24

    assert main(["run", "--resume", str(killed)]) == 0
    reference = run(load_scene(ROOT / "configs/smoke.yaml", sets), tmp_path / "reference", MPI.COMM_SELF)
    assert reference.ok
    _assert_same_rows(_rows(killed), _rows(tmp_path / "reference"))
    assert [int(r["step"]) for r in _rows(killed)] == list(range(1, 25))  # every step once
    record = json.loads((killed / "run.json").read_text())
    assert record["status"] == "completed" and record["converged_steps"] == 24 and len(record["steps"]) == 24
    (entry,) = record["resumed"]
    assert entry["from_step"] == at and entry["earlier_status"] == earlier
    # the one series goes on in place, each time once (a cut XML is taken from its whole copy);
    # only a .h5 killed in the middle of a write would make the resumed steps a file of their own
    want = _times(tmp_path / "reference" / "solution.xdmf")
    if entry["xdmf"] == "solution.xdmf":
        assert _times(killed / "solution.xdmf") == pytest.approx(want)
    else:
        assert _times(killed / entry["xdmf"]) == pytest.approx([t for t in want if t > entry["from_tau"] + 1e-9])
    assert checkpoint.read(killed / checkpoint.NAME).step == 24
    assert "resuming at step" in (killed / "run.log").read_text()


# --------------------------------------------------------------------------- (b) a failed run
@pytest.mark.slow
def test_a_failed_run_resumes_with_a_smaller_min_step(tmp_path):
    failed = run(scene(COARSE_2D, *SMALLER_STEP, "load.min_step=0.1"), tmp_path / "failed", MPI.COMM_WORLD)
    assert failed.status == "failed" and len(failed.rows) == 1  # tau 0.1, then cut below min_step
    folder = failed.folder
    assert main(["run", "--resume", str(folder), "--set", "load.min_step=0.05"]) == 0
    reference = run(scene(COARSE_2D, *SMALLER_STEP, "load.min_step=0.05"), tmp_path / "reference", MPI.COMM_WORLD)
    _assert_same_rows(_rows(folder), _rows(reference.folder))
    record = json.loads((folder / "run.json").read_text())
    # the attempts that failed the first run are tried again, and recorded once
    assert len(record["failed_attempts"]) == len(reference.record["failed_attempts"]) == 8
    assert record["scene"]["load"]["min_step"] == 0.05
    (entry,) = record["resumed"]
    assert entry["set"] == ["load.min_step=0.05"] and entry["load_before"]["min_step"] == 0.1
    assert entry["earlier_status"] == "failed" and "min_step" in entry["earlier_reason"]


def test_a_folder_written_before_an_observable_existed_resumes_with_it(tmp_path):
    """A run folder an older version wrote (its checkpoint's rows and observables.csv without a
    column this version adds, here negative_directions) resumes: the file is written anew with
    the column, empty in the older rows (NaN to the readers), the new rows' values in it."""
    import h5py

    failed = run(scene(COARSE_2D, *SMALLER_STEP, "load.min_step=0.1"), tmp_path / "failed", MPI.COMM_WORLD)
    folder, gone = failed.folder, "negative_directions"
    with h5py.File(folder / "checkpoint.h5", "r+") as f:
        rows = json.loads(f["rows"].asstr()[()])
        del f["rows"]
        f["rows"] = json.dumps([{k: v for k, v in r.items() if k != gone} for r in rows])
    older = [{k: v for k, v in r.items() if k != gone} for r in _rows(folder)]
    with open(folder / "observables.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(older[0]))
        writer.writeheader()
        writer.writerows(older)
    assert main(["run", "--resume", str(folder), "--set", "load.min_step=0.05", "-q"]) == 0
    got = _rows(folder)
    assert len(got) > len(older) and all(gone in r for r in got)
    assert [r[gone] for r in got[:len(older)]] == [""] * len(older)
    assert all(r[gone] != "" for r in got[len(older):])
    assert math.isnan(read_observables(folder)[gone][0])


@pytest.mark.slow
def test_a_failed_run_resumes_with_more_steps(tmp_path):
    failed = run(scene(COARSE_2D, *SMALLER_STEP, "load.min_step=0.1"), tmp_path / "failed", MPI.COMM_WORLD)
    assert failed.status == "failed"
    result = resume(failed.folder, ["load.steps=16"], MPI.COMM_WORLD)
    assert result.ok
    taus = [r["tau"] for r in result.rows]
    assert taus[0] == pytest.approx(0.1) and taus[-1] == pytest.approx(1.6)
    assert all(b > a for a, b in zip(taus, taus[1:])) and len(taus) == 16  # the new grid of 0.1
    assert [int(r["step"]) for r in _rows(failed.folder)] == list(range(1, 17))
    assert result.record["resumed"][0]["load_before"]["steps"] == 2


# --------------------------------------------------------------------------- (c) what it refuses
@pytest.mark.slow
def test_a_completed_run_resumed_says_there_is_nothing_left_and_touches_nothing(tmp_path, capsys):
    first = run(scene(COARSE_2D), tmp_path / "run", MPI.COMM_WORLD)
    before = (first.folder / "run.json").read_text()
    capsys.readouterr()
    again = resume(first.folder, comm=MPI.COMM_WORLD)
    assert again.status == "completed"
    assert [(r["tau"], r["h"]) for r in again.rows] == [(r["tau"], r["h"]) for r in first.rows]
    assert (first.folder / "run.json").read_text() == before  # no new session recorded
    assert main(["run", "--resume", str(first.folder)]) == 0
    out = capsys.readouterr().out
    if MPI.COMM_WORLD.rank == 0:
        assert "nothing to resume" in out and "resuming at step" not in out
    longer = resume(first.folder, ["load.tau_end=0.8", "load.steps=4"], comm=MPI.COMM_WORLD)  # a later end goes on
    assert longer.ok and longer.rows[-1]["tau"] == pytest.approx(0.8)


def test_resume_refuses_anything_but_load_keys(tmp_path, capsys):
    folder = run(scene(COARSE_2D), tmp_path / "run", MPI.COMM_WORLD).folder
    before = (folder / "run.json").read_text()
    capsys.readouterr()
    assert main(["run", "--resume", str(folder), "--set", "active.alpha=6"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    if MPI.COMM_WORLD.rank == 0:
        assert err == ["error: active.alpha: only load.* keys may change on resume"]
    assert (folder / "run.json").read_text() == before  # nothing touched
    for argv, message in (
        (["--set", "load.steps=0"], "load.steps"),
        (["--set", "load.tau_end=0.3"], "already reached tau = 0.6"),
        (["--output", str(tmp_path / "x")], "--output does not apply"),
    ):
        assert main(["run", "--resume", str(folder), *argv]) == 2
        assert message in capsys.readouterr().err
    (folder / checkpoint.NAME).unlink()
    assert main(["run", "--resume", str(folder)]) == 2
    assert "no checkpoint.h5" in capsys.readouterr().err
    assert main(["run", "--resume", str(tmp_path / "nowhere")]) == 2
    assert main(["run", "configs/smoke.yaml", "--resume", str(folder)]) == 2


# --------------------------------------------------------------------------- (d) contact
class _Interrupt:
    """Ctrl-C in the ``at``-th load step, with the checkpoint of the step before it not written:
    run.json, observables.csv and the XDMF are then a step ahead of checkpoint.h5, as after a
    kill between the two."""

    def __init__(self, monkeypatch, at: int):
        self.solves, self.at = 0, at
        solve, save = Simulation.solve_step, checkpoint.save

        def solve_step(sim):
            self.solves += 1
            if self.solves == at:
                raise KeyboardInterrupt
            return solve(sim)

        def save_but_the_last(folder, sim, stepper, rows, *args):
            if len(rows) < at - 1:
                save(folder, sim, stepper, rows, *args)

        monkeypatch.setattr(Simulation, "solve_step", solve_step)
        monkeypatch.setattr(checkpoint, "save", save_but_the_last)


MEMBRANE_2D = ["vitelline.enabled=true", "mesh.size=8", "load.tau_end=1.8", "load.steps=6"]  # nodes caught and released


@pytest.mark.parametrize("base, extra", [
    (COARSE_2D, MEMBRANE_2D),
    (COARSE_2D, [*MEMBRANE_2D, "vitelline.method=penalty"]),
    (COARSE_3D, ["vitelline.enabled=true", "geometry.symmetry=quarter", "load.tau_end=1.2", "load.steps=6"]),
])
@pytest.mark.slow
def test_the_contact_active_set_is_restored(tmp_path, monkeypatch, base, extra):
    sc = scene(base, *extra)
    with monkeypatch.context() as patch:
        _Interrupt(patch, at=4)
        with pytest.raises(KeyboardInterrupt):
            run(sc, tmp_path / "run", MPI.COMM_WORLD)
    folder = tmp_path / "run"
    record = json.loads((folder / "run.json").read_text())
    assert record["status"] == "interrupted" and record["reason"] == "interrupted (KeyboardInterrupt)"
    assert len(_rows(folder)) == 3 and checkpoint.read(folder / checkpoint.NAME).step == 2  # a step ahead
    result = resume(folder, (), MPI.COMM_WORLD)
    reference = run(sc, tmp_path / "reference", MPI.COMM_WORLD)
    assert result.ok
    _assert_same_rows(_rows(folder), _rows(reference.folder))
    held = [r["contact_held"] for r in reference.rows]
    assert [r["contact_held"] for r in result.rows] == held and held[1] != held[-1]  # the set moved after the resume
    if sc.output.xdmf:
        assert _times(folder / "solution.xdmf") == pytest.approx(_times(reference.folder / "solution.xdmf"))


@pytest.mark.mpi
@pytest.mark.slow
def test_a_checkpoint_restores_the_state_exactly(shared_path):
    """Displacement, multiplier, active set and reactions: bit for bit on the same ranks."""
    sc = scene(COARSE_3D, "vitelline.enabled=true", "geometry.symmetry=quarter", "load.tau_end=0.6", "load.steps=3")
    world = MPI.COMM_WORLD
    sim = Simulation(sc, world)
    stepper = sim.stepper()
    stepper.run()
    rows = [{"step": 1, "tau": 0.6}]
    checkpoint.save(shared_path, sim, stepper, rows, {}, 0, 1.0)
    fresh = Simulation(sc, world)
    checkpoint.restore(checkpoint.load(shared_path, world), fresh)
    assert (fresh.u.x.array == sim.u.x.array).all()
    assert float(fresh.yolk.multiplier.value) == float(sim.yolk.multiplier.value)
    assert (fresh.contact.status == sim.contact.status).all() and (fresh.contact.reaction == sim.contact.reaction).all()
    assert world.allreduce(int((sim.contact.status != sim.contact.FREE).sum())) > 0
    point = checkpoint.load(shared_path, world)
    assert (point.step, point.tau, point.cuts, point.rows) == (1, stepper.tau, 0, rows)
    # another mesh is refused
    other = Simulation(scene(COARSE_3D, "vitelline.enabled=true", "geometry.symmetry=quarter", "mesh.size=40"), world)
    with pytest.raises(checkpoint.CheckpointError, match="another mesh"):
        checkpoint.restore(point, other)
    for s in (sim, fresh, other):
        s.destroy()


# --------------------------------------------------------------------------- another rank count
@pytest.mark.mpi
def test_resume_on_another_rank_count(tmp_path_factory):
    world = MPI.COMM_WORLD
    if world.size == 1:
        pytest.skip("resumes a 2-rank run serially and a serial run on 2 ranks: run under mpirun -n 2")
    root = world.bcast(str(tmp_path_factory.mktemp("ranks")) if world.rank == 0 else None, root=0)
    root = Path(root)
    short = scene(COARSE_3D, "vitelline.enabled=true", "load.tau_end=0.4", "load.steps=4")
    longer = ["load.tau_end=0.8", "load.steps=8"]  # the same grid of 0.1, twice as far
    reference = None
    run(short, root / "parallel", world)  # 2 ranks, then 1
    if world.rank == 0:
        run(short, root / "serial", MPI.COMM_SELF)  # 1 rank, then 2
        reference = run(scene(COARSE_3D, "vitelline.enabled=true", *longer), root / "reference", MPI.COMM_SELF).rows
        assert resume(root / "parallel", longer, MPI.COMM_SELF).ok
    world.barrier()
    assert resume(root / "serial", longer, world).ok
    if world.rank == 0:
        skip = ("residual", "pin_reaction", "yolk_volume_error", "newton_iterations")
        for folder in ("parallel", "serial"):
            _assert_same_rows(_rows(root / folder), [{k: str(v) for k, v in r.items()} for r in reference], 1e-7, skip)
            record = json.loads((root / folder / "run.json").read_text())
            # the file's mesh is in the mesh file's order, whatever the rank count: one series
            assert record["resumed"][0]["xdmf"] == "solution.xdmf"
            assert _times(root / folder / "solution.xdmf") == pytest.approx([0.1 * k for k in range(1, 9)])
            assert not list((root / folder).glob("solution_resumed_*"))
            sol = read_solution(root / folder)
            assert len(sol.times("region")) == 8 and sol.values("displacement", 7).shape == (len(sol.X), 3)
    world.barrier()


# --------------------------------------------------------------------------- (e) a study
@pytest.mark.slow
def test_study_resume_goes_on_with_an_interrupted_case(tmp_path):
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("starts its own serial processes")
    sets = [*COARSE_3D, "load.tau_end=1.2", "load.steps=24"]
    path = tmp_path / "killed.yaml"
    path.write_text(yaml.safe_dump({"scene": {}, "set": sets, "sweep": {"active.alpha": [4, 6]}}))
    out = tmp_path / "out"
    cases = load_study(path).cases
    first = out / "cases" / cases[0].id
    _kill_after(_start(["study", str(path), "--output", str(out), "-q"]), first / "observables.csv", 5, signal.SIGTERM)
    assert json.loads((first / "run.json").read_text())["status"] == "interrupted"  # SIGTERM: at its last step
    at = checkpoint.read(first / checkpoint.NAME).step

    # as processes: the interrupted case goes on (study --case K --resume), the missing one starts
    assert main(["study", str(path), "--output", str(out), "--resume", "--jobs", "2", "-q"]) == 0
    record = json.loads((first / "run.json").read_text())
    assert record["status"] == "completed" and record["resumed"][0]["from_step"] == at
    assert not json.loads((out / "cases" / cases[1].id / "run.json").read_text()).get("resumed")  # missing: afresh
    reference = run(load_scene(None, [*sets, "active.alpha=4"]), tmp_path / "reference", MPI.COMM_SELF)
    _assert_same_rows(_rows(first), _rows(reference.folder))
    with open(out / "summary.csv", newline="") as f:
        assert [r["status"] for r in csv.DictReader(f)] == ["completed", "completed"]


@pytest.mark.slow
def test_study_resume_reruns_a_case_that_failed_on_its_own(tmp_path):
    """Only interrupted cases go on from their checkpoints; a solver failure runs again from the start."""
    path = tmp_path / "s.yaml"
    if MPI.COMM_WORLD.rank == 0:
        path.write_text(yaml.safe_dump({"scene": {}, "set": [*COARSE_2D, *SMALLER_STEP, "load.min_step=0.1"]}))
    MPI.COMM_WORLD.barrier()
    out = tmp_path / "out"
    assert main(["study", str(path), "--output", str(out)]) == 1
    assert main(["study", str(path), "--output", str(out), "--resume"]) == 1
    record = json.loads((out / "cases" / load_study(path).cases[0].id / "run.json").read_text())
    assert record["status"] == "failed" and "resumed" not in record
