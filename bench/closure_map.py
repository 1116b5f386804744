"""The closure maps: run the map studies, time them and print each schedule reading's window.

    .venv/bin/python bench/closure_map.py            # the six 2D maps (two at a time), about 6 min on 2 quiet cores
    .venv/bin/python bench/closure_map.py --3d       # and the 3D maps (today's element, the paper's forms), --jobs 2
    .venv/bin/python bench/closure_map.py --table-only   # the table of folders already run

Prints, per study: wall time (whole study, and the sum of its cases' run.json wall times), how
many rays completed and how the others ended; then report's table of windows (the alphas whose
ray has closed where it crosses each reading's line). Results go to results/closure_map_*;
recorded in bench/README.md, section 10.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from vfurrow_fenicsx.post.report.cases import load_cases
from vfurrow_fenicsx.post.report.closure_map import ENDINGS, map_table, rays

ROOT = Path(__file__).resolve().parents[1]
MAPS_2D = ["closure_map_2d", "closure_map_2d_paper", "closure_map_2d_paper_parent", "closure_map_2d_layers",
           "closure_map_2d_cortex", "closure_map_2d_cortex_one_layer"]
MAPS_3D = ["closure_map_3d", "closure_map_3d_paper"]


def study(name: str, jobs: int | None = None) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", f"configs/studies/{name}.yaml", "--output",
           f"results/{name}", "-q"] + (["--jobs", str(jobs)] if jobs else [])
    return subprocess.Popen(cmd, cwd=ROOT)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--3d", dest="three", action="store_true", help="also the 3D maps (one after another, --jobs 2)")
    p.add_argument("--table-only", action="store_true", help="only the table of the folders already run")
    args = p.parse_args()
    names = MAPS_2D + (MAPS_3D if args.three else [])
    if not args.table_only:
        t0 = time.perf_counter()
        pending, running = list(MAPS_2D), []
        while pending or running:  # the 2D maps two at a time, one core each
            while pending and len(running) < 2:
                running.append(study(pending.pop(0)))
            running[0].wait()
            running.pop(0)
        print(f"2D maps ({len(MAPS_2D)}, two at a time): {time.perf_counter() - t0:.0f} s")
        for name in MAPS_3D if args.three else []:
            t0 = time.perf_counter()
            study(name, jobs=2).wait()
            print(f"{name} (--jobs 2): {time.perf_counter() - t0:.0f} s")
    folders = [ROOT / "results" / n for n in names if (ROOT / "results" / n / "summary.csv").is_file()]
    cases = load_cases(folders)
    for folder in folders:
        own = [c for c in cases.cases if c.folder.is_relative_to(folder)]
        walls = sum(c.final("wall_time") for c in own if c.final("wall_time") == c.final("wall_time"))
        ends = Counter(r.ending for r in rays(load_cases([folder])))
        print(f"{folder.name}: {len(own)} rays, cases' wall {walls:.0f} s; "
              + ", ".join(f"{ENDINGS[k]} {v}" for k, v in ends.most_common()))
    print(map_table(cases))


if __name__ == "__main__":
    main()
