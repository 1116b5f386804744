"""The closure maps: run the map studies, time them and print each schedule reading's window.

    .venv/bin/python bench/closure_map.py            # the six 2D maps (two at a time), about 6 min on 2 quiet cores
    .venv/bin/python bench/closure_map.py --3d       # and the 3D maps (today's element, the paper's forms), --jobs 2
    .venv/bin/python bench/closure_map.py --table-only   # the table of folders already run
    .venv/bin/python bench/closure_map.py --rays closure_map_3d_cortex closure_map_3d   # a row per ray run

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
RAY_COLUMNS = ("alpha", "status, ending", "tau reached", "closure tau", "omega_ac, omega_el at the end", "h (um)",
               "g (um)", "h/g", "crossings", "Newton", "failed steps", "dofs", "wall (s)", "memory (GB)")
MAPS_2D = ["closure_map_2d", "closure_map_2d_paper", "closure_map_2d_paper_parent", "closure_map_2d_layers",
           "closure_map_2d_cortex", "closure_map_2d_cortex_one_layer"]
MAPS_3D = ["closure_map_3d", "closure_map_3d_paper"]


def study(name: str, jobs: int | None = None) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "vfurrow_fenicsx", "study", f"configs/studies/{name}.yaml", "--output",
           f"results/{name}", "-q"] + (["--jobs", str(jobs)] if jobs else [])
    return subprocess.Popen(cmd, cwd=ROOT)


def ray_rows(folder: Path) -> list[str]:
    """A Markdown row per ray of a study folder that has run (the 3D continuum's map runs a few of
    its rays, `study --case K`): how and where it ended, the furrow there, and its cost. The
    crossings are the largest basal plus apical self-crossings of any written step; Newton the
    converged steps' iterations (as bench/continuum_3d.py counts them), failed steps the cut ones."""
    rows = []
    # summary.csv lists the rays not run too; a ray still running has no wall time yet
    run = [c for c in load_cases([folder]).cases if c.record.get("wall_time") is not None]
    for ray, case in sorted(((r, c) for c in run for r in rays(load_cases([c.folder]))), key=lambda rc: rc[0].alpha):
        obs, rec = case.obs, case.record
        crossings = max(int(b) + int(a) for b, a in zip(obs.get("basal_crossings", [0] * len(obs["tau"])),
                                                        obs.get("apical_crossings", [0] * len(obs["tau"]))))
        newton = sum(s.get("iterations", 0) for s in rec.get("steps", []))
        memory = rec.get("peak_memory_total_mb", float("nan")) / 1024
        closure = f"{ray.closure_tau:.3f}" if ray.ending == "closed" else "-"
        rows.append(f"| {ray.alpha:g} | {case.status}, {ENDINGS[ray.ending]} | {ray.tau_reached:.3f} | {closure} | "
                    f"{obs['omega_ac'][-1]:.3f}, {obs['omega_el'][-1]:.3f} | {obs['h'][-1]:.2f} | {obs['g'][-1]:.2f} | "
                    f"{obs['h_over_g'][-1]:.3f} | {crossings} | {newton} | {len(rec.get('failed_attempts', []))} | "
                    f"{rec.get('dofs', '')} | {rec.get('wall_time', float('nan')):.0f} | {memory:.2f} |")
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--3d", dest="three", action="store_true", help="also the 3D maps (one after another, --jobs 2)")
    p.add_argument("--table-only", action="store_true", help="only the table of the folders already run")
    p.add_argument("--rays", nargs="+", metavar="STUDY", help="only a row per ray run of these studies (results/STUDY)")
    args = p.parse_args()
    if args.rays:
        for name in args.rays:
            print(f"{name}\n| " + " | ".join(RAY_COLUMNS) + " |\n|" + "---|" * len(RAY_COLUMNS))
            print("\n".join(ray_rows(ROOT / "results" / name)))
        return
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
