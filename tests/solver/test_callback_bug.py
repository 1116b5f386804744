"""A bug inside a SNES callback on one rank of a parallel run ends the job (it used to leave the
other ranks waiting for ever inside PETSc's solve), saying where; serially the run fails at once
with a reason that says where."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from mpi4py import MPI

from conftest import COARSE_2D
from vfurrow_fenicsx.runs.statuses import FAILED
from vfurrow_fenicsx.solver.errors import ABORTED

MPIRUN = Path(sys.executable).parent / "mpirun"

# the residual of one rank raises on its fourth call: a rank-local bug inside the solve
SCRIPT = textwrap.dedent("""
    import sys
    from mpi4py import MPI
    from vfurrow_fenicsx.config import load_scene
    from vfurrow_fenicsx.runs.runner import run
    from vfurrow_fenicsx.solver import bordered

    original, calls = bordered.EquilibriumProblem.assemble_residual, []

    def assemble_residual(self):
        calls.append(1)
        if MPI.COMM_WORLD.rank == RANK and len(calls) == 4:
            raise ZeroDivisionError("a bug of one rank")
        original(self)

    bordered.EquilibriumProblem.assemble_residual = assemble_residual
    res = run(load_scene("configs/cross_section_2d.yaml", OVERRIDES), sys.argv[1], MPI.COMM_WORLD)
    print(res.status, res.reason)
""")


def _script(rank: int) -> str:
    return SCRIPT.replace("RANK", str(rank)).replace("OVERRIDES", repr(COARSE_2D))


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="starts its own processes")
@pytest.mark.slow
def test_a_bug_on_one_rank_inside_the_solve_ends_the_job_and_says_where(tmp_path):
    proc = subprocess.run([str(MPIRUN), "-n", "2", sys.executable, "-c", _script(1), str(tmp_path / "run")],
                          capture_output=True, text=True, timeout=120, cwd=Path(__file__).parents[2])
    assert proc.returncode == ABORTED, proc.stderr[-2000:]
    assert "rank 1: ZeroDivisionError in the residual callback" in proc.stderr
    assert "a bug of one rank" in proc.stderr and "the job is aborted" in proc.stderr


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="serial")
def test_a_bug_inside_the_solve_of_a_serial_run_fails_it_and_says_where(tmp_path):
    proc = subprocess.run([sys.executable, "-c", _script(0), str(tmp_path / "run")], capture_output=True, text=True,
                          timeout=120, cwd=Path(__file__).parents[2])
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith(f"{FAILED} internal error: ZeroDivisionError in the residual callback"), proc.stdout
