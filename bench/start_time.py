"""Benchmark: a run's start, from the process's start to its first load step (issue 23, part 9).

    python bench/start_time.py --a git:3a14350 --b .                  # 7 alternating pairs
    python bench/start_time.py --a git:3a14350 --b . --repeats 11 --config configs/cross_section_2d.yaml

Variant A and B are each a source tree (a folder holding ``vfurrow_fenicsx/``, or ``git:REV``
exported to a temporary folder). Each repeat starts ``python -P -m vfurrow_fenicsx run CONFIG``
with ``PYTHONPATH`` the variant's tree, as a new process, A and B alternating (AB, BA, ...)
after one discarded warm-up of each (FFCx's JIT, the mesh cache, the page cache; both use
one mesh cache). Timed by this script from just before the process starts: its first line
(the scene's summary: imports, mesh and set-up done) and its first ``step   1`` line (the
first load step converged). The imports alone are timed in a second process per repeat, from
before to after importing what a run imports at module level (``vfurrow_fenicsx.cli`` and
``vfurrow_fenicsx.runs.runner``); the interpreter alone is the wall of ``python -P -c pass``.
Printed: the medians of each and the paired B / A. Nothing is added to the code timed.
Results: bench/README.md, section 12.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, header, load, paired, source_tree

# the module-level imports of a run, timed inside the process (its exit, MPI's finalisation, left out)
IMPORTS = """import time
t0 = time.perf_counter()
import vfurrow_fenicsx.cli, vfurrow_fenicsx.runs.runner
print(time.perf_counter() - t0)"""


def environment(tree: Path, cache: Path) -> dict[str, str]:
    # -P and PYTHONPATH: the variant's package, whichever is installed; one mesh cache for both
    return dict(os.environ, PYTHONPATH=str(tree), VFURROW_MESH_CACHE=str(cache), PYTHONUNBUFFERED="1")


def one_run(tree: Path, config: Path, out: Path, cache: Path) -> dict[str, float]:
    """The seconds from the process's start to its first line and to its first step, and to its end."""
    cmd = [sys.executable, "-P", "-m", "vfurrow_fenicsx", "run", str(config), "--output", str(out)]
    t0 = time.perf_counter()
    found: dict[str, float] = {}
    with subprocess.Popen(cmd, cwd=out.parent, env=environment(tree, cache), stdout=subprocess.PIPE,
                          stderr=subprocess.DEVNULL, text=True) as proc:
        for line in proc.stdout:
            now = time.perf_counter() - t0
            found.setdefault("first line", now)
            if "step   1" in line:
                found.setdefault("first step", now)
        code = proc.wait()
    found["end"] = time.perf_counter() - t0
    if code != 0 or "first step" not in found:
        sys.exit(f"run failed ({tree}): exit {code}, lines timed {found}")
    return found


def imports(tree: Path, cache: Path) -> float:
    """The seconds a new process takes to import what a run imports at module level."""
    out = subprocess.run([sys.executable, "-P", "-c", IMPORTS], env=environment(tree, cache), check=True,
                         capture_output=True, text=True).stdout
    return float(out.split()[-1])


def interpreter(cache: Path) -> float:
    """The seconds of a new process that does nothing (the interpreter's start and exit)."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-P", "-c", "pass"], env=environment(ROOT, cache), check=True)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/cross_section_2d.yaml")
    ap.add_argument("--a", default="git:HEAD", help="variant A's source tree: a folder or git:REV (default git:HEAD)")
    ap.add_argument("--b", default=".", help="variant B's source tree (default the working tree)")
    ap.add_argument("--repeats", type=int, default=7, help="alternating pairs after the warm-up (default 7)")
    args = ap.parse_args()
    config = Path(args.config) if Path(args.config).is_absolute() else (ROOT / args.config).resolve()
    scratch = Path(tempfile.mkdtemp(prefix="start_time_"))
    try:
        trees = {"A": source_tree(args.a, scratch, "A"), "B": source_tree(args.b, scratch, "B")}
        cache = scratch / "mesh_cache"
        print(header("bench/start_time.py", "1 process at a time"))
        print(f"scene {args.config}; {args.repeats} pairs (+1 warm-up each), alternating AB / BA")
        for v in "AB":
            print(f"  {v}: {args.a if v == 'A' else args.b} ({trees[v]})")
        times: dict[str, list[dict[str, float]]] = {"A": [], "B": []}
        for r in range(args.repeats + 1):
            for v in ("AB" if r % 2 == 0 else "BA"):
                out = scratch / f"run_{v}_{r}"
                found = one_run(trees[v], config, out, cache)
                shutil.rmtree(out, ignore_errors=True)
                found["imports"] = imports(trees[v], cache)
                found["interpreter"] = interpreter(cache)
                tag = "warm-up" if r == 0 else f"repeat {r}"
                print(f"  {tag:9s} {v}: " + ", ".join(f"{k} {s:.2f} s" for k, s in found.items()), flush=True)
                if r:
                    times[v].append(found)
        print(f"load at end {load()}")
        med = statistics.median
        print(f"\n  {'median over ' + str(args.repeats) + ' pairs, s':36s}{'A':>8s}{'B':>8s}   paired B/A: median (min-max)")
        for key in ("interpreter", "imports", "first line", "first step", "end"):
            a, b = [x[key] for x in times["A"]], [x[key] for x in times["B"]]
            print(f"  {key:36s}{med(a):8.2f}{med(b):8.2f}   {paired(b, a)}")
        for v in "AB":
            share = med((x["interpreter"] + x["imports"]) / x["first step"] for x in times[v])
            print(f"  {v}: the interpreter and the imports are {share:.0%} of the time to the first step")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
