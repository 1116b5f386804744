"""The predictors (``load.predictor``, issue 25 part 3) and the penalty springs' set of the
linearised step (``vitelline.penalty_step_solves``): Newton iterations, step cuts and wall time
of each scene started from the last converged state (``none``), from the secant extrapolation of
the last two (``secant``) and from the last moved along the path's tangent with the last
factorisation (``tangent``), each with the springs' set corrected in every Newton step (the
default), and ``none`` without it (``plain``: the code before the correction), with the
answers they give.

Each scene runs ``--repeats`` times per variant, the four alternating (A, B, C, D, A, B ...), on one
rank; the iterations and cuts are the same every time, the wall time (the run's, without the
interpreter's start) is quoted as the median and the ratio of the medians against ``plain``
(the machine is shared: compare within one run).

    .venv/bin/python bench/predictor.py                # about 4 min on 1 core
    .venv/bin/python bench/predictor.py --repeats 1
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import CONFIGS, header  # noqa: E402

from vfurrow_fenicsx.config import load_scene  # noqa: E402
from vfurrow_fenicsx.runs.runner import run  # noqa: E402

SCENES = {
    "2D reference (default preset, 5 steps)": ("cross_section_2d.yaml", []),
    "2D, the paper's discretisation (19 steps)": ("cross_section_2d.yaml", ["preset=paper"]),
    "2D alpha 2 (closes, then stops at a fold)": ("cross_section_2d.yaml", ["active.alpha=2"]),
    "3D reference, mesh.size 20 (5 steps)": ("alpha4.yaml", ["mesh.size=20"]),
    "3D reference (default preset, 5 steps)": ("alpha4.yaml", []),
}
VARIANTS = {
    "plain": ["load.predictor=none", "vitelline.penalty_step_solves=0"],
    "none": ["load.predictor=none"],
    "secant": ["load.predictor=secant"],
    "tangent": ["load.predictor=tangent"],
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    print(header("bench/predictor.py", "1 rank"))
    print("| scene | predictor | status | Newton iterations | failed attempts | wall (s, median) | h (um) | g (um) "
          "| closure tau |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, (config, keys)) in enumerate(SCENES.items()):
            walls: dict[str, list[float]] = {variant: [] for variant in VARIANTS}
            last = {}
            for k in range(args.repeats):
                for predictor in walls:
                    scene = load_scene(CONFIGS / config, [*keys, *VARIANTS[predictor], "output.xdmf=false"])
                    res = run(scene, Path(tmp) / f"{i}-{predictor}{k}", MPI.COMM_SELF)
                    walls[predictor].append(float(res.record["wall_time"]))
                    last[predictor] = res
            for predictor, res in last.items():
                rows = res.rows
                its = sum(int(r["newton_iterations"]) for r in rows)
                cuts = len(res.record["failed_attempts"])
                end = rows[-1]
                print(f"| {label} | {predictor} | {res.status} | {its} | {cuts} | {statistics.median(walls[predictor]):.2f} "
                      f"| {end['h']:.4f} | {end['g']:.4f} | {end['closure_tau']:.4f} |")
            for predictor in ("none", "secant", "tangent"):
                ratio = statistics.median(walls[predictor]) / statistics.median(walls["plain"])
                print(f"| {label} | {predictor} / plain | | | | {ratio:.2f} | | | |")


if __name__ == "__main__":
    main()
