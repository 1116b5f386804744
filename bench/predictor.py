"""The predictors (``load.predictor``, issue 25 part 3): Newton iterations, step cuts and wall
time of each scene started from the last converged state (``none``), from the secant
extrapolation of the last two (``secant``) and from the last moved along the path's tangent
with the last factorisation (``tangent``), with the answers they give.

Each scene runs ``--repeats`` times per predictor, the three alternating (A, B, C, A, B, C ...), on one
rank; the iterations and cuts are the same every time, the wall time is quoted as the median and
the ratio of the medians (the machine is shared: compare within one run).

    .venv/bin/python bench/predictor.py                # about 2 min on 1 core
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
            walls: dict[str, list[float]] = {"none": [], "secant": [], "tangent": []}
            last = {}
            for k in range(args.repeats):
                for predictor in walls:
                    scene = load_scene(CONFIGS / config, [*keys, f"load.predictor={predictor}", "output.xdmf=false"])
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
            for predictor in ("secant", "tangent"):
                ratio = statistics.median(walls[predictor]) / statistics.median(walls["none"])
                print(f"| {label} | {predictor} / none | | | | {ratio:.2f} | | | |")


if __name__ == "__main__":
    main()
