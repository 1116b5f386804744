"""1 and 2 MPI ranks give the same observables and solution file (run with mpirun -n 2; serial it is a self-check)."""

from pathlib import Path

import h5py
import numpy as np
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
    alone = tmp_path_factory.mktemp(f"self{world.rank}")
    serial = run(sc, alone, MPI.COMM_SELF).rows
    if world.rank == 0:  # one solution file, the serial one: the mesh in the mesh file's order, the fields to round-off
        with h5py.File(Path(folder) / "solution.h5") as p, h5py.File(alone / "solution.h5") as s:
            names = []
            s.visititems(lambda name, item: names.append(name) if isinstance(item, h5py.Dataset) else None)
            assert sorted(names) == sorted(n for n in names if n in p) and len(names) > 2
            for name in names:
                if name.startswith("Mesh/"):
                    assert np.array_equal(p[name][()], s[name][()]), name
                else:
                    assert np.allclose(p[name][()], s[name][()], rtol=1e-7, atol=1e-6, equal_nan=True), name
    assert len(parallel) == len(serial)
    for p, s in zip(parallel, serial):
        for key in KEYS:
            if key == "ap_length" and base is COARSE_2D:
                continue
            assert p[key] == pytest.approx(s[key], rel=1e-8, abs=1e-10), key
