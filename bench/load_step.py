"""Benchmark: wall time per load step of a whole run, two versions of the code (or of a scene).

Variant A and B are each a source tree (a folder holding ``vfurrow_fenicsx/``, or
``git:REV`` exported to a temporary folder) plus optional scene overrides; both run the
same scene as separate processes (``python -m vfurrow_fenicsx run``, started in the tree,
so ``-m`` imports that tree's package), in alternating order (AB, BA, AB, ...) after one
discarded warm-up run of each (FFCx JIT, page cache). The per-step wall is ``steps[].wall``
of run.json (Newton and the contact sweeps of that step); the run wall is the process's.
The run's CPU time (user + system of all its processes) is also shown: on a busy machine
it moves less than the wall. The ratios are B/A per repeat, paired, since the shared
machine drifts. See bench/README.md.

    .venv/bin/python bench/load_step.py [--a git:HEAD] [--b .] [--repeats 5] [--np 1]
    .venv/bin/python bench/load_step.py --a . --b . --set-b yolk.method=penalty
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, load, source_tree


def one_run(src: Path, overrides: list[str], out: Path, nproc: int, config: Path) -> dict:
    """Run the scene once; the process wall, run.json's steps and the last observables row."""
    python = str(ROOT / ".venv" / "bin" / "python")
    cmd = [python, "-m", "vfurrow_fenicsx", "run", str(config), "-q", "--output", str(out)]
    for kv in overrides:
        cmd += ["--set", kv]
    if nproc > 1:
        cmd = [str(ROOT / ".venv" / "bin" / "mpirun"), "-n", str(nproc)] + cmd
    # the mesh cache of this checkout, whichever tree runs (the same mesh for both)
    env = dict(os.environ, VFURROW_MESH_CACHE=str(ROOT / "meshes" / "cache"))
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=src, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # all ranks: mpirun reaps them
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    record = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else {}
    if proc.returncode != 0 or record.get("status") != "completed":
        sys.exit(f"run failed ({src}, {overrides}): exit {proc.returncode}, {record.get('reason', proc.stderr[-2000:])}")
    with open(out / "observables.csv") as f:
        last = list(csv.DictReader(f))[-1]
    steps = record["steps"]
    return {"wall": wall, "cpu": cpu, "run_wall": record["wall_time"], "steps": [s["wall"] for s in steps],
            "its": sum(s["iterations"] for s in steps), "solves": sum(s["linear_solves"] for s in steps),
            "h": float(last["h"]), "g": float(last["g"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/alpha4.yaml")
    ap.add_argument("--a", default="git:HEAD", help="variant A's source tree: a folder or git:REV (default git:HEAD)")
    ap.add_argument("--b", default=".", help="variant B's source tree (default the working tree)")
    ap.add_argument("--set-a", action="append", default=[], metavar="KEY=VALUE", help="scene override for A only")
    ap.add_argument("--set-b", action="append", default=[], metavar="KEY=VALUE", help="scene override for B only")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help="for both")
    ap.add_argument("--repeats", type=int, default=5, help="paired repeats after the warm-up (default 5)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run (default 1)")
    args = ap.parse_args()

    config = (ROOT / args.config).resolve() if not Path(args.config).is_absolute() else Path(args.config)
    scratch = Path(tempfile.mkdtemp(prefix="load_step_"))
    try:
        trees = {"A": source_tree(args.a, scratch, "A"), "B": source_tree(args.b, scratch, "B")}
        sets = {"A": args.overrides + args.set_a, "B": args.overrides + args.set_b}
        cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
        print(f"load_step  {datetime.datetime.now(datetime.UTC).isoformat(timespec='seconds')}  "
              f"{platform.node()}")
        print(f"machine: nproc {os.cpu_count()}, CPU {cpu}, MPI ranks per run {args.np}, load at start {load()}")
        print(f"scene {args.config}; repeats {args.repeats} (+1 warm-up), alternating AB / BA")
        for v in "AB":
            print(f"  {v}: {args.a if v == 'A' else args.b} ({trees[v]}) {' '.join(sets[v])}")
        runs: dict[str, list[dict]] = {"A": [], "B": []}
        for r in range(args.repeats + 1):
            for v in ("AB" if r % 2 == 0 else "BA"):
                res = one_run(trees[v], sets[v], scratch / f"run_{v}_{r}", args.np, config)
                shutil.rmtree(scratch / f"run_{v}_{r}")
                tag = "warm-up" if r == 0 else f"repeat {r}"
                print(f"  {tag:9s} {v}: run {res['wall']:6.2f} s (CPU {res['cpu']:6.2f} s), steps {sum(res['steps']):6.2f} s, "
                      f"{res['its']} Newton its, load {load()}", flush=True)
                if r:
                    runs[v].append(res)
        print(f"load at end {load()}\n")

        med = statistics.median
        n_steps = len(runs["A"][0]["steps"])
        if any(len(x["steps"]) != n_steps for v in "AB" for x in runs[v]):
            print("the variants took different numbers of steps: per-step rows skipped")
        rows = [("run wall (process), s", lambda x: x["wall"]),
                ("run CPU (user+sys), s", lambda x: x["cpu"]),
                ("run wall (run.json), s", lambda x: x["run_wall"]),
                ("sum of step walls, s", lambda x: sum(x["steps"])),
                ("wall per load step, s", lambda x: sum(x["steps"]) / len(x["steps"])),
                ("Newton iterations", lambda x: x["its"]),
                ("wall per Newton it, ms", lambda x: 1e3 * sum(x["steps"]) / x["its"])]
        print(f"  {'medians over ' + str(args.repeats) + ' repeats':28s}{'A':>10s}{'B':>10s}{'B/A':>7s}"
              f"   paired B/A per repeat: median (min, max)")
        for name, f in rows:
            a, b = [f(x) for x in runs["A"]], [f(x) for x in runs["B"]]
            paired = [y / x for x, y in zip(a, b)]
            print(f"  {name:28s}{med(a):10.3f}{med(b):10.3f}{med(b) / med(a):7.3f}"
                  f"   {med(paired):.3f} ({min(paired):.3f}, {max(paired):.3f})")
        if all(len(x["steps"]) == n_steps for v in "AB" for x in runs[v]):
            print("\n  per load step, median wall over the repeats (s) and the median paired ratio:")
            print(f"  {'step':>6s}{'A':>9s}{'B':>9s}{'B/A':>7s}")
            for k in range(n_steps):
                a, b = [x["steps"][k] for x in runs["A"]], [x["steps"][k] for x in runs["B"]]
                print(f"  {k + 1:6d}{med(a):9.3f}{med(b):9.3f}{med([y / x for x, y in zip(a, b)]):7.3f}")
        print("\n  final observables (last row of observables.csv):")
        for key in ("h", "g"):
            a, b = [x[key] for x in runs["A"]], [x[key] for x in runs["B"]]
            spread = max(abs(y - a[0]) for y in a + b) / abs(a[0])
            print(f"  {key}: A {a[0]:.10g}  B {b[0]:.10g}  largest relative difference over all runs {spread:.1e}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
