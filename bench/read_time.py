"""Benchmark: a run folder read back in a fresh process, the package's import included (issue 23).

    .venv/bin/python bench/read_time.py results/continuum_3d            # 7 fresh processes
    .venv/bin/python bench/read_time.py results/continuum_3d --repeats 11

Each repeat is a new ``python -c`` process that does what a notebook or ``vfurrow plot`` does
first: ``import vfurrow_fenicsx as vf``, ``vf.read_run(FOLDER)``, its observables and record,
and the apical section at the last written time (solution.xdmf + .h5 and
solution_structure.npy read). The wall time is the process's, from its start to its exit
(the interpreter's own start-up included), measured by this script; the process also prints
the time of each stage from its first line and whether dolfinx, petsc4py, mpi4py, gmsh or
scipy ended up imported. Printed: the median and range of the wall times, and the median of
each stage. Results: bench/README.md, section 14.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from common import header

CHILD = """
import json, sys, time
t0 = time.perf_counter()
import vfurrow_fenicsx as vf
t1 = time.perf_counter()
run = vf.read_run(sys.argv[1])
rows = len(run.observables["tau"]); status = run.status; tau = run.closure_tau
t2 = time.perf_counter()
section = run.section("apical")
t3 = time.perf_counter()
heavy = [m for m in ("dolfinx", "petsc4py", "mpi4py", "gmsh", "scipy") if m in sys.modules]
print(json.dumps({"import": t1 - t0, "observables": t2 - t1, "section": t3 - t2, "rows": rows,
                  "points": len(section.x), "loaded": heavy, "package": vf.__file__}))
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="a run folder (3D, with solution.xdmf)")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    print(header("bench/read_time.py", "1 process at a time"))
    walls, stages = [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        # -P: the working folder is not put first on the path, so PYTHONPATH picks the code timed
        out = subprocess.run([sys.executable, "-P", "-c", CHILD, str(args.folder)], capture_output=True, text=True,
                             check=True)
        walls.append(time.perf_counter() - start)
        stages.append(json.loads(out.stdout.strip().splitlines()[-1]))
    walls.sort()
    last = stages[-1]
    print(f"package {Path(last['package']).parent}")
    print(f"folder {args.folder}: {last['rows']} rows, apical section of {last['points']} points")
    print(f"loaded besides the reading set: {', '.join(last['loaded']) or 'none'}")
    for stage in ("import", "observables", "section"):
        print(f"  {stage:<12} median {statistics.median(s[stage] for s in stages):.3f} s")
    print(f"  process wall median {statistics.median(walls):.3f} s (min {walls[0]:.3f}, max {walls[-1]:.3f}) "
          f"over {args.repeats} fresh processes; target <= 0.5 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
