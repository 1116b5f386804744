"""1 and 2 MPI ranks give the same observables (run with mpirun -n 2; serial it is a self-check)."""

import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.runs.runner import run

KEYS = ("yolk_volume", "yolk_volume_error", "yolk_pressure", "min_det_F", "min_det_Fe", "h", "g",
        "ap_length", "newton_iterations")


@pytest.mark.mpi
@pytest.mark.parametrize("base, sym", [(COARSE_3D, "half"), (COARSE_3D, "full"), (COARSE_2D, "half")])
def test_ranks_agree(base, sym, tmp_path_factory):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel run with serial ones: run under mpirun -n 2")
    sc = scene(base, f"geometry.symmetry={sym}")
    world = MPI.COMM_WORLD
    folder = tmp_path_factory.mktemp("world") if world.rank == 0 else None
    folder = world.bcast(str(folder) if folder else None, root=0)
    parallel = run(sc, folder, world).rows
    serial = run(sc, tmp_path_factory.mktemp(f"self{world.rank}"), MPI.COMM_SELF).rows
    assert len(parallel) == len(serial)
    for p, s in zip(parallel, serial):
        for key in KEYS:
            if key == "ap_length" and base is COARSE_2D:
                continue
            assert p[key] == pytest.approx(s[key], rel=1e-8, abs=1e-10), key
